// SparseScalVolData (scal_vol_data.h) over its grid's Impl (vdb_tree.h), and readVdb and
// writeVdb (readers.h), which hand the file to the OpenVDB side: in the shared build the module
// libsmurf_vdb.so next to this library, loaded on the first .vdb file read or written; in a
// static build linked in. Without OpenVDB at build time, readVdb says how to get it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <glm/matrix.hpp>

#include "../core/module_loader.h"
#include "../core/reader_util.h"
#include "kernel_sums.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"
#include "vdb_tree.h"

namespace smurf {
namespace fs = std::filesystem;

bool vdbSupported() {
#ifdef SMURF_HAVE_OPENVDB
  return true;
#else
  return false;
#endif
}

namespace {

#ifdef SMURF_HAVE_OPENVDB
// The OpenVDB side's entry points, loaded once: from the module next to this library in the
// shared build (a FileError naming the module and `path` when it cannot be loaded), linked in
// otherwise.
struct VdbSide {
  decltype(&smurf_vdb_read) read = nullptr;
  decltype(&smurf_vdb_write) write = nullptr;
};

const VdbSide& vdbSide(const fs::path& path) {
#ifdef SMURF_VDB_MODULE
  static const detail::ModuleEntries module = detail::loadModuleBeside(
      reinterpret_cast<const void*>(&vdbSupported), SMURF_VDB_MODULE, "the OpenVDB module", {"smurf_vdb_read", "smurf_vdb_write"});
  if (!module.loaded()) detail::fail(path, "", module.error);
  static const VdbSide loaded{reinterpret_cast<decltype(&smurf_vdb_read)>(module.entry[0]),
                              reinterpret_cast<decltype(&smurf_vdb_write)>(module.entry[1])};
  return loaded;
#else
  (void)path;
  static const VdbSide linked{&smurf_vdb_read, &smurf_vdb_write};
  return linked;
#endif
}
#else
[[noreturn]] void noOpenVdb(const fs::path& path) {
  detail::fail(path, "", "smurf was built without OpenVDB, so it cannot read or write .vdb grids (Debian: apt-get "
                         "install libopenvdb-dev, then configure and build smurf again)");
}
#endif

// The cell holding continuous index `idx` and the position inside it; false when the index
// lies beyond any voxel the tree can hold (the field is the background there) or is NaN.
bool locate(const Vec3& idx, int (&base)[3], double (&frac)[3]) {
  for (int a = 0; a < 3; ++a) {
    if (!(std::fabs(idx[a]) < double(detail::kMaxVoxel))) return false;
    base[a] = int(std::floor(idx[a]));
    frac[a] = idx[a] - base[a];
  }
  return true;
}

}  // namespace

std::shared_ptr<SparseScalVolData> readVdb(const fs::path& path, const std::string& grid) {
#ifdef SMURF_HAVE_OPENVDB
  std::unique_ptr<SparseScalVolData::Impl> impl(vdbSide(path).read(path, grid));
  return std::make_shared<SparseScalVolData>(std::move(impl), path.string());
#else
  (void)grid;
  noOpenVdb(path);
#endif
}

void writeVdb(const SampledScalVolData& volume, const fs::path& path, const VdbWriteOptions& options) {
#ifdef SMURF_HAVE_OPENVDB
  // OpenVDB grids of this kind hold float: other stored types are widened (exactly) first.
  const SampleView samples = volume.samples();
  std::vector<float> widened;
  if (samples.type() != VoxelType::Float32) widened = samples.toFloats();
  vdbSide(path).write(volume.grid(), widened.empty() ? samples.as<float>().data() : widened.data(), path, options);
#else
  (void)volume, (void)options;
  noOpenVdb(path);
#endif
}

SparseScalVolData::SparseScalVolData(std::unique_ptr<Impl> impl, std::string name)
    : ScalVolData(std::move(name)), impl_(std::move(impl)), id_(detail::nextVolumeId()) {
  if (!impl_) throw InvalidArgument("SparseScalVolData: no grid");
  axes_ = impl_->axes;
  origin_ = impl_->origin;
  toIndex_ = glm::inverse(axes_);
  if (impl_->empty) return;  // the background everywhere: an empty box
  // Cells up to kernelRadius (2) voxels beyond the nodes read them.
  const auto &lo = impl_->nodesLo, &hi = impl_->nodesHi;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 index((corner & 1 ? hi[0] + 2 : lo[0] - 2), (corner & 2 ? hi[1] + 2 : lo[1] - 2), (corner & 4 ? hi[2] + 2 : lo[2] - 2));
    const Vec3 p = origin_ + axes_ * index;
    bounds_.lo = glm::min(bounds_.lo, p);
    bounds_.hi = glm::max(bounds_.hi, p);
  }
}

SparseScalVolData::~SparseScalVolData() = default;

Bounds SparseScalVolData::bounds() const { return bounds_; }
const std::string& SparseScalVolData::gridName() const { return impl_->gridName; }
bool SparseScalVolData::levelSet() const { return impl_->levelSet; }
float SparseScalVolData::background() const { return impl_->background; }
std::size_t SparseScalVolData::leafCount() const { return impl_->leafCount(); }
std::size_t SparseScalVolData::activeVoxelCount() const { return impl_->activeVoxelCount(); }
std::size_t SparseScalVolData::memoryBytes() const { return impl_->memoryBytes(); }
float SparseScalVolData::voxel(int i, int j, int k) const { return impl_->voxel(i, j, k, id_); }
void SparseScalVolData::cellCorners(const int (&c)[3], float (&out)[8]) const { impl_->cellCorners(c, out, id_); }

const double* SparseScalVolData::neighbourhood(const int (&base)[3], Kernel kernel, VoxelCache& cache) const {
  if (kernel == Kernel::BSplineInterpolating) {
    throw InvalidArgument("volume '" + name_ + "': the interpolating B-spline needs a dense grid's prefilter; a sparse "
                          "(OpenVDB) grid takes trilinear, catmull-rom or bspline");
  }
  const int r = kernelRadius(kernel);
  const int array = r - 1;
  if (cache.volume_ == id_ && cache.array_ == array && cache.base_[0] == base[0] && cache.base_[1] == base[1] &&
      cache.base_[2] == base[2]) {
    ++cache.hits_;
    return cache.c_;
  }
  ++cache.misses_;
  impl_->gather(base, r, cache.c_, id_);
  cache.volume_ = id_;
  cache.array_ = array;
  cache.haveRange_ = false;
  for (int a = 0; a < 3; ++a) cache.base_[a] = base[a];
  return cache.c_;
}

std::pair<double, double> SparseScalVolData::cellRange(const int (&cell)[3], Kernel kernel, VoxelCache& cache) const {
  neighbourhood(cell, kernel, cache);
  return cache.range(kernelRadius(kernel));
}

double SparseScalVolData::value(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  int base[3];
  double frac[3];
  if (!locate(toIndex_ * (world - origin_), base, frac)) return impl_->background;
  if (kernel == Kernel::Trilinear) {  // as SampledScalVolData's, term for term
    float s[8];
    cellCorners(base, s);
    const double c[8] = {s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]};
    return detail::trilinearValue(c, frac);
  }
  return detail::kernelValue(neighbourhood(base, kernel, cache), kernel, frac);
}

FieldSample SparseScalVolData::evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  return sample(world, kernel, cache, true);
}

FieldSample SparseScalVolData::evaluateGradient(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  return sample(world, kernel, cache, false);
}

FieldSample SparseScalVolData::sample(const Vec3& world, Kernel kernel, VoxelCache& cache, bool hessian) const {
  int base[3];
  double frac[3];
  if (!locate(toIndex_ * (world - origin_), base, frac)) {
    FieldSample far;
    far.value = impl_->background;
    return far;
  }
  const bool inside[3] = {true, true, true};  // no border: nothing is clamped
  const double* n = neighbourhood(base, kernel, cache);
  return detail::worldSample(hessian ? detail::kernelSample(n, kernel, frac) : detail::kernelGradient(n, kernel, frac), inside,
                             toIndex_);
}

const std::vector<SparseScalVolData::BlockRange>& SparseScalVolData::blockRanges(Kernel kernel) const {
  // The cells of block b read voxels [8b - (r - 1), 8b + 7 + r]: blocks b - below .. b + 1.
  const int below = kernelRadius(kernel) - 1;
  std::lock_guard<std::mutex> lock(rangesMutex_);
  auto& slot = ranges_[below];
  if (!slot) slot = std::make_unique<std::vector<BlockRange>>(impl_->blockRanges(below));
  return *slot;
}

}  // namespace smurf
