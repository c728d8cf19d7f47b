// Compiled against the installed package: the public contract's names must all be there.
#include <smurf/smurf.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

int main(int argc, char** argv) {
  std::shared_ptr<smurf::Smurf> s = smurf::AnaSmurf::torus(1.0, 0.4);
  const smurf::Ray ray{smurf::Vec3(-3, 0, 0), smurf::Vec3(1, 0, 0)};
  const smurf::HitList hits = s->hitList(ray);
  const std::optional<smurf::SmurfPoint> first = s->firstHit(ray);
  if (hits.size() != 4 || !first) return 1;
  const smurf::SmurfPoint p = s->point(hits, 0);
  const smurf::Curvature k = p.curvature();
  if (std::fabs(k.k1 - 2.5) > 1e-9 || std::fabs(p.normal().x + 1.0) > 1e-12) return 2;
  if (!s->step(p, smurf::Vec3(0, 0, 1), 0.1)) return 3;
  // Image files: the installed codec module is found next to the installed library.
  const smurf::Image image(4, 3, smurf::Vec3(0.25, 0.5, 1.0));
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "smurf_package_check.png";
  smurf::writeImage(image, file);
  const smurf::Image back = smurf::readImage(file);
  std::filesystem::remove(file);
  if (back.width() != 4 || back.height() != 3 || std::fabs(back.at(2, 1).y - 0.5) > 0.01) return 4;
  // OpenVDB grids, where smurf has them: the installed OpenVDB module (shared build) is found
  // next to the installed library, and the grid comes back sparse with its values.
  if (smurf::vdbSupported()) {
    smurf::Grid grid;
    grid.size = {9, 9, 9};
    std::vector<float> samples(grid.sampleCount(), 0.0f);
    samples[grid.index(4, 5, 6)] = 2.0f;
    const smurf::SampledScalVolData dense(grid, samples, "spike");
    const std::filesystem::path vdb = std::filesystem::temp_directory_path() / "smurf_package_check.vdb";
    smurf::writeVdb(dense, vdb);
    const std::shared_ptr<smurf::SparseScalVolData> sparse = smurf::readVdb(vdb);
    std::filesystem::remove(vdb);
    if (sparse->voxel(4, 5, 6) != 2.0f || sparse->voxel(4, 5, 5) != 0.0f || sparse->leafCount() != 1) return 5;
  }
  // DICOM series, where smurf has GDCM: the installed DICOM module (shared build) is found next
  // to the installed library; the CT fixture's rescaled pixels come back as int16.
  if (argc > 1 && smurf::dicomSupported()) {
    const std::shared_ptr<smurf::SampledScalVolData> ct = smurf::readDicomSeries(argv[1]);
    if (ct->grid().size != std::array<int, 3>{6, 4, 5} || ct->samples().type() != smurf::VoxelType::Int16 ||
        ct->samples()[0] != -1104.0f) {
      return 6;
    }
  }
  std::printf("package ok: %zu hits, k1 = %.12f, K = %.6f\n", hits.size(), k.k1, k.gaussian());
  return 0;
}
