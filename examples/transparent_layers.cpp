// Semi-transparent rendering with a SmurfSet: two stacked iso-surfaces of one CT volume
// (they share the volume) and an analytic clipping sphere, composited front to back with
// curvature-modulated opacity on the outer layer.
//
//   transparent_layers output.png tooth_103x94x161_uint8.raw

#include <smurf/smurf.h>

#include <iostream>

int main(int argc, char** argv) try {
  using namespace smurf;
  if (argc != 3) {
    std::cerr << "usage: transparent_layers output.png tooth_103x94x161_uint8.raw\n";
    return 2;
  }
  auto tooth = readRaw(argv[2], parseRawFormat("103x94x161:uint8"));
  IsoOptions smooth;
  smooth.kernel = Kernel::BSpline;
  const Vec3 c = tooth->bounds().center();
  const auto scene = SmurfSet::create({{IsoSmurf::create(tooth, 120.0, smooth), "dentin"},
                                       {IsoSmurf::create(tooth, 215.0, smooth), "enamel"},
                                       {AnaSmurf::sphere(c + Vec3(30, -20, 40), 35.0), "probe"}});
  RenderOptions o;
  o.mode = RenderMode::Transparent;
  o.materials = {Material{Vec3(0.9, 0.85, 0.7), 0.6, OpacityModulation::MaxAbsCurvature, 0.15},
                 Material{Vec3(0.95, 0.95, 1.0), 0.9},
                 Material{Vec3(0.3, 0.5, 0.9), 0.25}};
  const Camera cam = Camera::framing(Bounds{c - 0.45 * tooth->bounds().extent(), c + 0.45 * tooth->bounds().extent()},
                                     Vec3(1, 0.4, -0.3), Vec3(0, 0, 1), 30, 560, 640);
  writeImage(render(*scene, cam, o), argv[1]);
} catch (const smurf::Error& e) {
  std::cerr << "transparent_layers: " << e.what() << '\n';
  return 1;
}
