#pragma once
/// @file
/// ScalVolData: a scalar field sampled on a regular grid, reconstructed with a kernel.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <string>
#include <vector>

#include "smurf/math/scalar_function.h"
#include "smurf/volume/grid.h"
#include "smurf/volume/kernel.h"

namespace smurf {

namespace detail {
class ImplicitSolver;
}

/// Value, gradient and Hessian of a reconstructed field at a point (world units).
struct FieldSample {
  double value = 0.0;
  Vec3 gradient{0.0};
  Vec3 hessian[3] = {Vec3(0.0), Vec3(0.0), Vec3(0.0)};  ///< rows of the symmetric Hessian
};

class ScalVolData;

/// A reconstructed voxel neighbourhood: the coefficients a kernel reads for one cell (4^3 for
/// the cubic kernels), clamped at the grid's border and converted to double, kept by the
/// caller between evaluations. A ray's sign search and root refinement probe the same cell
/// several times, and the hit's normal and curvature are evaluated there once more; with a
/// cache these reuse one gather instead of repeating it. Keep one per thread (it is written
/// by every evaluation); it may be shared by any number of volumes (entries are keyed by the
/// volume's identity, which is never reused, and its coefficient array).
class VoxelCache {
 public:
  /// Evaluations served from the cached neighbourhood / that had to gather it.
  std::size_t hits() const { return hits_; }
  std::size_t misses() const { return misses_; }
  /// Forgets the neighbourhood (the counters stay).
  void clear() { volume_ = 0; }

 private:
  friend class ScalVolData;
  std::uint64_t volume_ = 0;  // ScalVolData identity, 0 = empty
  int array_ = -1;            // 0 samples, 1 prefiltered coefficients
  int base_[3] = {0, 0, 0};
  std::size_t hits_ = 0, misses_ = 0;
  bool haveRange_ = false;
  double min_ = 0.0, max_ = 0.0;
  double c_[64];  // [k][j][i], taps -1..2 about the cell's lower corner
};

/// A scalar field: sampled on a regular grid (SMURF case 1) or an analytic function f(x)
/// (case 2), behind one interface (value, gradient, Hessian anywhere).
///
/// Sampled data: samples are stored as float; readers
/// convert every voxel type to it exactly (uint8, int16, uint16 and float32 are exact in
/// float; float64 is rounded). Outside the grid the nearest border sample is used
/// (clamp to edge), so reconstruction is defined everywhere.
///
/// Immutable after construction and safe for concurrent readers; the prefiltered B-spline
/// coefficients are built once, on first use, under std::call_once.
class ScalVolData {
 public:
  /// Takes `samples` (grid.sampleCount() of them, x fastest). `name` is used in messages
  /// (the file name for data read from a file). Throws InvalidArgument for a bad grid, a
  /// sample count that does not match, or non-finite samples.
  ScalVolData(const Grid& grid, std::vector<float> samples, std::string name);
  /// Analytic data: f on a box (the domain iso-surfaces are sought in). Template callables
  /// (see analytic()) get exact derivatives by automatic differentiation; opaque ones
  /// (ScalarFunction::fromOpaque) central differences. Throws InvalidArgument for an empty
  /// or infinite domain or a function that is NaN at the domain's corners.
  ScalVolData(ScalarFunction f, const Bounds& domain, std::string name);
  /// Analytic data from a template callable `f(const Vec3T<T>&) -> T`.
  template <class F>
  static std::shared_ptr<ScalVolData> analytic(F f, const Bounds& domain, std::string name) {
    return std::make_shared<ScalVolData>(ScalarFunction::fromTemplate(std::move(f)), domain,
                                         std::move(name));
  }
  ~ScalVolData();
  ScalVolData(const ScalVolData&) = delete;
  ScalVolData& operator=(const ScalVolData&) = delete;

  bool isAnalytic() const { return solver_ != nullptr; }
  /// The analytic function (nullptr for sampled data).
  const ScalarFunction* function() const;
  /// The box the data covers: the samples' box, or the analytic domain.
  Bounds bounds() const;
  /// The samples of this field at the points of `grid` (for analytic data: the function
  /// sampled there, e.g. to compare reconstructions with the exact field).
  std::shared_ptr<ScalVolData> sampledOn(const Grid& grid, std::string name) const;

  /// The sample grid (empty, size 0, for analytic data).
  const Grid& grid() const { return grid_; }
  const std::string& name() const { return name_; }
  const std::vector<float>& samples() const { return samples_; }
  float sample(int i, int j, int k) const;  ///< clamped to the grid
  float minValue() const { return min_; }
  float maxValue() const { return max_; }

  /// The reconstructed value at a world position (analytic data: f itself; the kernel is
  /// ignored).
  double value(const Vec3& world, Kernel kernel) const;
  /// Value, gradient and Hessian (world units) at a world position.
  FieldSample evaluate(const Vec3& world, Kernel kernel) const;
  /// The same, reusing `cache` when the point lies in the cell it holds (cubic kernels;
  /// trilinear values read their 8 samples directly). Results are bit-identical to the
  /// uncached calls.
  double value(const Vec3& world, Kernel kernel, VoxelCache& cache) const;
  FieldSample evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const;
  /// The smallest and largest coefficient `kernel` reads anywhere in cell `cell` (index of
  /// its lower corner, clamped like the kernel's taps), from the neighbourhood in `cache`:
  /// the reconstruction inside the cell is a weighted sum of exactly these coefficients.
  std::pair<double, double> cellRange(const int (&cell)[3], Kernel kernel, VoxelCache& cache) const;
  /// The SMURF paper's normal scheme: central differences at the grid points, interpolated
  /// trilinearly (world units).
  Vec3 centralDifferenceGradient(const Vec3& world) const;

  /// The coefficients the kernel weights: the samples, or the prefiltered B-spline
  /// coefficients for Kernel::BSplineInterpolating.
  const std::vector<float>& coefficients(Kernel kernel) const;

  /// Value ranges of blocks of blockSize^3 cells, block (bx, by, bz) at
  /// (bz * ny + by) * nx + bx with n = (size - 2) / blockSize + 1 per axis: the min and max of
  /// the coefficients `kernel` reads for any point of the block (its support reaches
  /// kernelRadius - 1 samples beyond the cells). Built on first use per (kernel's
  /// coefficients, blockSize) and shared by every surface of this volume (stacked
  /// iso-surfaces skip empty space with one table). Sampled data only.
  const std::vector<std::pair<float, float>>& blockRanges(Kernel kernel, int blockSize) const;

 private:
  // The neighbourhood of cell `base` in `cache` (gathered unless it is already there).
  const double* neighbourhood(const int (&base)[3], Kernel kernel, VoxelCache& cache) const;

  std::uint64_t id_;  // identity for VoxelCache keys, unique over the process
  Grid grid_;
  std::vector<float> samples_;
  std::string name_;
  float min_ = 0.0f, max_ = 0.0f;
  mutable std::once_flag prefilterOnce_;
  mutable std::vector<float> prefiltered_;
  mutable std::mutex rangesMutex_;
  mutable std::map<std::pair<int, int>, std::unique_ptr<std::vector<std::pair<float, float>>>> ranges_;
  std::unique_ptr<detail::ImplicitSolver> solver_;  // analytic data: f and its derivatives
};

}  // namespace smurf
