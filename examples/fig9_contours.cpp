// The SMURF paper's Fig. 9 in today's C++: contour display of a surface. As in the paper,
// any other surface type renders with the same code by changing the first line; here the
// first line picks the lobster CT of Fig. 8 when its file is given, else an analytic surface.
//
//   fig9_contours [output.png [lobster_301x324x56_uint8.raw]]

#include <smurf/smurf.h>

#include <iostream>

int main(int argc, char** argv) try {
  std::shared_ptr<smurf::Smurf> surface =
      argc > 2 ? smurf::IsoSmurf::create(smurf::readRaw(argv[2], smurf::parseRawFormat(
                                                                     "301x324x56:uint8:little:1,1,1.4")),
                                         50.0)
               : std::shared_ptr<smurf::Smurf>(smurf::AnaSmurf::tangleCube());

  const int w = 640, h = 640;
  const bool lobster = argc > 2;  // seen from above, as in the paper
  const auto camera = smurf::Camera::framing(surface->bounds(), lobster ? smurf::Vec3(0, 0, 1) : smurf::Vec3(-1, -1.3, -0.8),
                                             lobster ? smurf::Vec3(0, -1, 0) : smurf::Vec3(0, 0, 1), 30.0, w, h);
  smurf::Image image(w, h);
  smurf::parallelForPixels(w, h, [&](int x, int y) {
    const smurf::Ray ray = camera.ray(x + 0.5, y + 0.5);
    const smurf::HitList hits = surface->hitList(ray);
    if (hits.empty()) return;
    const smurf::Vec3 normal = surface->point(hits, 0).normal();
    const double c = -glm::dot(ray.direction, normal);
    image.set(x, y, smurf::Vec3(c < 0.6 ? 1.0 - c : 0.0));
  });
  smurf::writeImage(image, argc > 1 ? argv[1] : "fig9_contours.png");
} catch (const smurf::Error& e) {
  std::cerr << "fig9_contours: " << e.what() << '\n';
  return 1;
}
