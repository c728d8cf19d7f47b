#pragma once
/// @file
/// ScalVolData: a scalar field, sampled on a grid (SampledScalVolData), sampled sparsely in an
/// OpenVDB tree (SparseScalVolData) or analytic (AnalyticScalVolData).

#include <cstddef>
#include <array>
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
#include "smurf/volume/samples.h"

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
class SampledScalVolData;
class SparseScalVolData;
class AnalyticScalVolData;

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
  friend class SampledScalVolData;
  friend class SparseScalVolData;
  // The smallest and largest of the neighbourhood's taps for a kernel of `radius` (the range
  // cellRange answers), kept until the next gather.
  std::pair<double, double> range(int radius);
  std::uint64_t volume_ = 0;  // SampledScalVolData identity, 0 = empty
  int array_ = -1;            // 0 samples, 1 prefiltered coefficients
  int base_[3] = {0, 0, 0};
  std::size_t hits_ = 0, misses_ = 0;
  bool haveRange_ = false;
  double min_ = 0.0, max_ = 0.0;
  double c_[64];  // [k][j][i], taps -1..2 about the cell's lower corner
};

/// A scalar field f(x): the common interface of sampled data (SampledScalVolData, SMURF
/// case 1) and analytic functions (AnalyticScalVolData, case 2). Every call here is defined
/// for both: value, gradient and Hessian anywhere in world space, and the box the data
/// covers. What only a grid has (samples, cells, block ranges, the paper's central
/// differences) is on SampledScalVolData; the function of analytic data on
/// AnalyticScalVolData.
///
/// Immutable after construction and safe for concurrent readers.
class ScalVolData {
 public:
  virtual ~ScalVolData();
  ScalVolData(const ScalVolData&) = delete;
  ScalVolData& operator=(const ScalVolData&) = delete;

  /// Used in messages (the file name for data read from a file).
  const std::string& name() const { return name_; }
  /// The box the data covers: the samples' box, or the analytic domain.
  virtual Bounds bounds() const = 0;
  /// f at a world position: sampled data reconstructed with `kernel`; analytic data exact
  /// (the kernel does not apply).
  double value(const Vec3& world, Kernel kernel = Kernel::Trilinear) const;
  /// Value, gradient and Hessian (world units) at a world position.
  FieldSample evaluate(const Vec3& world, Kernel kernel = Kernel::Trilinear) const;
  /// The same, reusing `cache` when the point lies in the cell it holds (cubic kernels of
  /// sampled data; trilinear values read their 8 samples directly, analytic data needs no
  /// cache). Results are bit-identical to the uncached calls.
  virtual double value(const Vec3& world, Kernel kernel, VoxelCache& cache) const = 0;
  virtual FieldSample evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const = 0;
  /// Value and gradient alone (the Hessian left zero), bit-identical to evaluate()'s: what
  /// following a level set needs, at about half the arithmetic for sampled data. By default
  /// evaluate() without its Hessian.
  virtual FieldSample evaluateGradient(const Vec3& world, Kernel kernel, VoxelCache& cache) const;
  /// The field sampled at the points of `grid` (trilinear reconstruction for sampled data),
  /// e.g. to compare reconstructions with the exact field.
  std::shared_ptr<SampledScalVolData> sampledOn(const Grid& grid, std::string name) const;

  /// The sampled data behind this field, or null for analytic data.
  virtual const SampledScalVolData* asSampled() const { return nullptr; }
  /// The analytic data behind this field, or null for sampled data.
  virtual const AnalyticScalVolData* asAnalytic() const { return nullptr; }
  /// The sparse data (an OpenVDB grid) behind this field, or null.
  virtual const SparseScalVolData* asSparse() const { return nullptr; }

 protected:
  explicit ScalVolData(std::string name) : name_(std::move(name)) {}
  std::string name_;
};

/// A scalar field sampled on a regular grid and reconstructed with a kernel (SMURF case 1).
/// Samples are stored in the type they come in when that is an 8- or 16-bit integer or
/// float32 (a 1 GiB uint8 CT volume takes 1 GiB, not 4); readers convert the wider types to
/// float (32- and 64-bit integers beyond 2^24 and float64 rounded), and so do readers whose
/// file scales its values (NIfTI's scl_slope, DICOM's rescale). Every stored type is exact in
/// float and the kernels sum in double, so a field reconstructs to the same values bit for
/// bit whichever type holds its samples. Outside the grid the nearest border sample is used (clamp to edge), so reconstruction is
/// defined everywhere.
///
/// Immutable after construction and safe for concurrent readers; the prefiltered B-spline
/// coefficients and the block ranges are built once, on first use, under a lock.
class SampledScalVolData final : public ScalVolData {
 public:
  /// Takes `samples` (grid.sampleCount() of them, x fastest): a std::vector of float,
  /// std::uint8_t, std::int8_t, std::uint16_t or std::int16_t, kept as it is. Throws
  /// InvalidArgument for a bad grid, a sample count that does not match, or non-finite samples.
  SampledScalVolData(const Grid& grid, SampleVector samples, std::string name);
  ~SampledScalVolData() override;

  Bounds bounds() const override { return grid_.bounds(); }
  using ScalVolData::evaluate;
  using ScalVolData::value;
  double value(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  FieldSample evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  FieldSample evaluateGradient(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  const SampledScalVolData* asSampled() const override { return this; }

  const Grid& grid() const { return grid_; }
  /// The samples as stored (their type, and each one as a float); x fastest.
  SampleView samples() const { return view_; }
  float sample(int i, int j, int k) const;  ///< clamped to the grid
  /// The 8 samples at the corners of cell `cell` (index of its lower corner, inside the grid),
  /// [k][j][i] with x fastest.
  void cellCorners(const int (&cell)[3], float (&corners)[8]) const;
  float minValue() const { return min_; }
  float maxValue() const { return max_; }

  /// The smallest and largest coefficient `kernel` reads anywhere in cell `cell` (index of
  /// its lower corner, clamped like the kernel's taps), from the neighbourhood in `cache`:
  /// the reconstruction inside the cell is a weighted sum of exactly these coefficients.
  std::pair<double, double> cellRange(const int (&cell)[3], Kernel kernel, VoxelCache& cache) const;
  /// The SMURF paper's normal scheme: central differences at the grid points, interpolated
  /// trilinearly (world units).
  Vec3 centralDifferenceGradient(const Vec3& world) const;
  /// The samples blurred by a Gaussian of standard deviation `sigma` (world length) along each
  /// index axis (separable, truncated at 3 sigma and renormalised, the border clamped as the
  /// reconstruction clamps it): a field for derivatives at a coarser scale (IsoSmurf's
  /// curvatureAtScale), as a new volume, on the same grid by default. Throws InvalidArgument
  /// for a sigma that is not finite and positive. With `step`, the blurred samples are kept every step[a] samples along index axis a only:
  /// a grid of step[a] times the spacing with the same origin and directions, whose last sample
  /// along each axis is the first at or beyond the original's last (the border clamped as
  /// above). A field blurred by several samples needs no more than that: a Gaussian of sigma
  /// three coarse steps keeps exp(-4.5 pi^2), 5e-20, of its amplitude at the coarse grid's
  /// Nyquist frequency. Throws InvalidArgument for a step outside [1, max(size - 1, 1)].
  std::shared_ptr<SampledScalVolData> blurred(double sigma, std::array<int, 3> step = {1, 1, 1}) const;
  /// blurred with a standard deviation of its own along each index axis (world length).
  std::shared_ptr<SampledScalVolData> blurred(const Vec3& sigma, std::array<int, 3> step) const;
  /// The coefficients the kernel weights: the samples, or the prefiltered B-spline
  /// coefficients (float) for Kernel::BSplineInterpolating.
  SampleView coefficients(Kernel kernel) const;
  /// Value ranges of blocks of blockSize^3 cells, block (bx, by, bz) at
  /// (bz * ny + by) * nx + bx with n = (size - 2) / blockSize + 1 per axis: the min and max of
  /// the coefficients `kernel` reads for any point of the block (its support reaches
  /// kernelRadius - 1 samples beyond the cells). Built on first use per (kernel's
  /// coefficients, blockSize) and shared by every surface of this volume (stacked
  /// iso-surfaces skip empty space with one table).
  const std::vector<std::pair<float, float>>& blockRanges(Kernel kernel, int blockSize) const;

 private:
  // The neighbourhood of cell `base` in `cache` (gathered unless it is already there).
  const double* neighbourhood(const int (&base)[3], Kernel kernel, VoxelCache& cache) const;
  // evaluate() (with the Hessian) and evaluateGradient() (without).
  FieldSample sample(const Vec3& world, Kernel kernel, VoxelCache& cache, bool hessian) const;

  // The continuous index of a world position (the grid's transform, its inverse kept).
  Vec3 indexOf(const Vec3& world) const {
    return aligned_ ? (world - grid_.origin) / grid_.spacing : toIndex_ * (world - grid_.origin);
  }
  // Index-space derivatives (per index unit) to world space: g -> M^T g, H -> M^T H M for the
  // world-to-index matrix M (a division by the spacing on an axis-aligned grid).
  Vec3 worldGradient(const Vec3& g) const;

  std::uint64_t id_;  // identity for VoxelCache keys, unique over the process
  Grid grid_;
  bool aligned_ = true;        // grid_.axisAligned()
  glm::dmat3 toIndex_{1.0};    // grid_.indexFromWorld()
  SampleVector samples_;
  SampleView view_;  // of samples_
  float min_ = 0.0f, max_ = 0.0f;
  mutable std::once_flag prefilterOnce_;
  mutable std::vector<float> prefiltered_;
  mutable std::mutex rangesMutex_;
  mutable std::map<std::pair<int, int>, std::unique_ptr<std::vector<std::pair<float, float>>>> ranges_;
};

/// A scalar field sampled sparsely: an OpenVDB float grid (readVdb), kept as its tree (leaf
/// nodes of 8^3 voxels, tiles of one value, the background value everywhere else), so that a
/// narrow-band level set costs its band whatever its extent; nothing is made dense. Voxel
/// (i, j, k) sits at origin() + axes() * (i, j, k) (the grid's linear transform: OpenVDB's voxel
/// centres, any rotation, scale or shear). Reconstructed with the kernels of sampled data
/// (trilinear, Catmull-Rom, B-spline, with the same arithmetic as SampledScalVolData, so the
/// same samples give the same values bit for bit); Kernel::BSplineInterpolating needs a dense
/// prefilter and is an InvalidArgument. There is no border: past the tree's nodes the field is
/// the background.
///
/// Immutable and safe for concurrent readers (each thread reads the tree through its own
/// accessor); the block ranges are built once per kernel reach, on first use, under a lock.
class SparseScalVolData final : public ScalVolData {
 public:
  struct Impl;  // the OpenVDB grid, behind src/volume/vdb_tree.h (only vdb_openvdb.cpp sees OpenVDB)
  SparseScalVolData(std::unique_ptr<Impl> impl, std::string name);
  ~SparseScalVolData() override;

  /// The world box of the cells whose reconstruction may differ from the background.
  Bounds bounds() const override;
  using ScalVolData::evaluate;
  using ScalVolData::value;
  double value(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  FieldSample evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  FieldSample evaluateGradient(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  const SparseScalVolData* asSparse() const override { return this; }

  /// The grid's name in its file.
  const std::string& gridName() const;
  /// True for a grid of class level set (negative inside: its iso-surfaces are oriented as
  /// IsoOrientation::LevelSet by default, see naturalOrientation in iso_smurf.h).
  bool levelSet() const;
  float background() const;
  std::size_t leafCount() const;
  std::size_t activeVoxelCount() const;
  /// Bytes the tree holds.
  std::size_t memoryBytes() const;
  /// The index-to-world map: world = origin() + axes() * index.
  const Vec3& origin() const { return origin_; }
  const glm::dmat3& axes() const { return axes_; }
  const glm::dmat3& indexFromWorld() const { return toIndex_; }
  float voxel(int i, int j, int k) const;  ///< the tree's value at voxel (i, j, k)

  /// For iso-surfaces (IsoSmurf): the values at the 8 corners of the cell whose lower corner is
  /// voxel `cell`, x fastest.
  void cellCorners(const int (&cell)[3], float (&corners)[8]) const;
  /// The smallest and largest coefficient `kernel` reads in cell `cell`, from the neighbourhood
  /// in `cache` (as SampledScalVolData::cellRange).
  std::pair<double, double> cellRange(const int (&cell)[3], Kernel kernel, VoxelCache& cache) const;
  /// A block of kBlock^3 cells (cell (i, j, k) lies in block (i, j, k) / kBlock, rounded down:
  /// the tree's leaf nodes) and a range that holds every coefficient its cells read.
  static constexpr int kBlock = 8;
  struct BlockRange {
    std::array<int, 3> block;
    float min, max;
  };
  /// The blocks whose cells may read more than one value (those touching a leaf node or a
  /// boundary between tiles or the background), with their ranges (a superset: the union of
  /// the ranges of the nodes the cells touch); the cells of every other block read a single
  /// tile or the background, a constant. Built on first use per kernel reach.
  const std::vector<BlockRange>& blockRanges(Kernel kernel) const;

 private:
  const double* neighbourhood(const int (&base)[3], Kernel kernel, VoxelCache& cache) const;
  // evaluate() (with the Hessian) and evaluateGradient() (without).
  FieldSample sample(const Vec3& world, Kernel kernel, VoxelCache& cache, bool hessian) const;

  std::unique_ptr<Impl> impl_;
  std::uint64_t id_;
  Vec3 origin_{0.0};
  glm::dmat3 axes_{1.0}, toIndex_{1.0};
  Bounds bounds_;
  mutable std::mutex rangesMutex_;
  mutable std::map<int, std::unique_ptr<std::vector<BlockRange>>> ranges_;  // by kernel reach
};

/// An analytic scalar field f(x) on a box (SMURF case 2; the box is where iso-surfaces are
/// sought). Template callables (create()) get exact derivatives by automatic
/// differentiation; opaque ones (ScalarFunction::fromOpaque) central differences.
class AnalyticScalVolData final : public ScalVolData {
 public:
  /// Throws InvalidArgument for an empty or infinite domain, a missing function or a
  /// function that is NaN at the domain's corners.
  AnalyticScalVolData(ScalarFunction f, const Bounds& domain, std::string name);
  ~AnalyticScalVolData() override;
  /// From a template callable `f(const Vec3T<T>&) -> T`.
  template <class F>
  static std::shared_ptr<AnalyticScalVolData> create(F f, const Bounds& domain, std::string name) {
    return std::make_shared<AnalyticScalVolData>(ScalarFunction::fromTemplate(std::move(f)), domain,
                                                 std::move(name));
  }

  Bounds bounds() const override;
  using ScalVolData::evaluate;
  using ScalVolData::value;
  double value(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  FieldSample evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const override;
  const AnalyticScalVolData* asAnalytic() const override { return this; }
  /// The function.
  const ScalarFunction& function() const;

 private:
  std::unique_ptr<detail::ImplicitSolver> solver_;  // f and its derivatives
};

}  // namespace smurf
