// Semi-transparent rendering with a SmurfSet: two nested iso-surfaces of one volume (they
// share the volume) and an analytic clipping sphere, composited front to back with
// curvature-modulated opacity on the outer layer.
//
//   transparent_layers output.png VOLUME OUTER_ISO INNER_ISO [RAWSPEC]
//   e.g. transparent_layers brain.png data/volumes/colin27_brain.nii.gz 45 100     (cortex, white matter)
//        transparent_layers tooth.png tooth_103x94x161_uint8.raw 120 215 103x94x161:uint8   (dentin, enamel)
// VOLUME is any file readVolume takes; a raw file needs RAWSPEC, the layout `smurf render --raw` takes.

#include <smurf/smurf.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) try {
  using namespace smurf;
  if (argc != 5 && argc != 6) {
    std::cerr << "usage: transparent_layers output.png VOLUME OUTER_ISO INNER_ISO [RAWSPEC]\n";
    return 2;
  }
  auto volume = argc == 6 ? readRaw(argv[2], parseRawFormat(argv[5])) : readVolume(argv[2]);
  IsoOptions smooth;
  smooth.kernel = Kernel::BSpline;
  const Vec3 c = volume->bounds().center(), e = volume->bounds().extent();
  // The probe sits off the centre, a third of the smallest side wide (30, -20, 40 voxels from
  // the tooth's centre, radius 35).
  const double radius = 0.37 * std::min({e.x, e.y, e.z});
  const auto scene = SmurfSet::create({{IsoSmurf::create(volume, std::atof(argv[3]), smooth), "outer"},
                                       {IsoSmurf::create(volume, std::atof(argv[4]), smooth), "inner"},
                                       {AnaSmurf::sphere(c + e * Vec3(0.29, -0.21, 0.25), radius), "probe"}});
  RenderOptions o;
  o.mode = RenderMode::Transparent;
  o.materials = {Material{Vec3(0.9, 0.85, 0.7), 0.6, OpacityModulation::MaxAbsCurvature, 0.15},
                 Material{Vec3(0.95, 0.95, 1.0), 0.9},
                 Material{Vec3(0.3, 0.5, 0.9), 0.25}};
  const Camera cam = Camera::framing(Bounds{c - 0.45 * e, c + 0.45 * e}, Vec3(1, 0.4, -0.3), Vec3(0, 0, 1), 30, 560, 640);
  writeImage(render(*scene, cam, o), argv[1]);
} catch (const smurf::Error& e) {
  std::cerr << "transparent_layers: " << e.what() << '\n';
  return 1;
}
