// The SMURF paper's Fig. 9 in today's C++: contour display of a surface. As in the paper,
// any other surface type renders with the same code by changing the first line; here the
// first line picks a volume's iso-surface when a volume is given (Fig. 8 is the lobster CT,
// seen from above as in the paper), else an analytic surface.
//
//   fig9_contours [output.png [VOLUME ISO [RAWSPEC]]]
//   e.g. fig9_contours fig8.png lobster_301x324x56_uint8.raw 50 301x324x56:uint8:little:1,1,1.4
//        fig9_contours skull.png data/volumes/skull_64.nii.gz 2.9
// VOLUME is any file readVolume takes; a raw file needs RAWSPEC, the layout `smurf render --raw` takes.

#include <smurf/smurf.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) try {
  if (argc == 3 || argc > 5) {
    std::cerr << "usage: fig9_contours [output.png [VOLUME ISO [RAWSPEC]]]\n";
    return 2;
  }
  const bool volume = argc > 3;
  std::shared_ptr<smurf::Smurf> surface =
      volume ? smurf::IsoSmurf::create(argc == 5 ? smurf::readRaw(argv[2], smurf::parseRawFormat(argv[4]))
                                                 : smurf::readVolume(argv[2]),
                                       std::atof(argv[3]))
             : std::shared_ptr<smurf::Smurf>(smurf::AnaSmurf::tangleCube());

  const int w = 640, h = 640;
  // A volume is seen along +z, from above for the lobster.
  const auto camera = smurf::Camera::framing(surface->bounds(), volume ? smurf::Vec3(0, 0, 1) : smurf::Vec3(-1, -1.3, -0.8),
                                             volume ? smurf::Vec3(0, -1, 0) : smurf::Vec3(0, 0, 1), 30.0, w, h);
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
