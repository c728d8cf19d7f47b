// The SMURF paper's Fig. 7: an iso-surface of a CT scan with crosses aligned to the
// principal directions (after Beck et al.). Each cross has arms along dir1 (red: the
// direction of maximum curvature) and dir2 (blue), drawn on the shaded surface.
//
//   fig7_curvature_crosses output.png VOLUME ISO [RAWSPEC]
//   e.g. fig7_curvature_crosses fig7.png data/volumes/skull_64.nii.gz 2.9
//        fig7_curvature_crosses fig7.png cthead_256x256x113_uint16be.raw 1150 256x256x113:uint16:big:1,1,2
// VOLUME is any file readVolume takes (NRRD, NIfTI, MetaImage, VTK, a DICOM folder); a raw
// file needs RAWSPEC, the layout `smurf render --raw` takes.

#include <smurf/smurf.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) try {
  using namespace smurf;
  if (argc != 4 && argc != 5) {
    std::cerr << "usage: fig7_curvature_crosses output.png VOLUME ISO [RAWSPEC]\n";
    return 2;
  }
  auto volume = argc == 5 ? readRaw(argv[2], parseRawFormat(argv[4])) : readVolume(argv[2]);
  IsoOptions options;
  options.kernel = Kernel::BSpline;  // smoothing: CT noise would dominate the curvature
  auto surface = IsoSmurf::create(volume, std::atof(argv[3]), options);

  const int w = 640, h = 640;
  // Framed on the middle 80% of the surface's box (its bounds: the blocks of the volume that may
  // hold it, not the air around the object), so that the head fills the picture.
  const Bounds b = surface->bounds();
  const Camera camera = Camera::framing(Bounds{b.center() - 0.4 * b.extent(), b.center() + 0.4 * b.extent()},
                                        Vec3(0.2, 1.0, -0.35), Vec3(0, 0, -1), 20, w, h);
  RenderOptions shaded;
  shaded.mode = RenderMode::Shaded;
  Image image = render(*surface, camera, shaded);
  const double arm = volume->bounds().diagonal() / 170;  // world units: 2.5 voxels on the CT head
  for (int y = 7; y < h; y += 14) {
    for (int x = 7; x < w; x += 14) {
      const auto p = surface->firstHit(camera.ray(x + 0.5, y + 0.5));
      if (!p) continue;
      const Curvature k = p->curvature();
      for (const auto& [dir, color] : {std::pair{k.dir1, Vec3(0.8, 0.05, 0.05)}, std::pair{k.dir2, Vec3(0.05, 0.1, 0.8)}}) {
        const auto a = camera.project(p->position() - arm * dir), b = camera.project(p->position() + arm * dir);
        if (a && b) image.drawLine(a->first, a->second, b->first, b->second, color, 1.2);
      }
    }
  }
  writeImage(image, argv[1]);
} catch (const smurf::Error& e) {
  std::cerr << "fig7_curvature_crosses: " << e.what() << '\n';
  return 1;
}
