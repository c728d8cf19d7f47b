#pragma once
/// @file
/// IsoSmurf: the iso-surface f = isoValue of a sampled scalar volume (SMURF case 1).

#include <memory>
#include <string_view>
#include <vector>

#include "smurf/core/smurf.h"
#include "smurf/volume/scal_vol_data.h"

namespace smurf {

namespace detail {
struct SparseBlocks;
}

/// How hits are found along a ray.
enum class IsoMethod {
  /// Trilinear kernel: the exact cubic along the ray in every cell (Marmitt et al. 2004),
  /// split at the roots of its derivative so that every crossing inside a cell is found.
  /// Cubic kernels: sign search at IsoOptions::sampleStep inside every cell whose
  /// coefficients can reconstruct the iso-value (the others are skipped whole), each bracket
  /// refined to full precision on the reconstructed field.
  Exact,
  /// The SMURF paper's double reconstruction, as a baseline: samples of the trilinear field
  /// at sampleStep, the crossing interpolated linearly between two samples.
  DoubleReconstruction,
};

/// Where normals come from.
enum class NormalScheme {
  Kernel,             ///< the analytic gradient of the reconstruction kernel
  CentralDifference,  ///< the paper's scheme: central differences at the grid points,
                      ///< interpolated trilinearly (curvature still uses the kernel Hessian);
                      ///< analytic and sparse volumes use the kernel's gradient instead
};

/// Which side of an iso-surface is inside, and so where its normal points and how its
/// curvature is signed. The one name for it everywhere (IsoOptions::orientation, the scene
/// files' "orientation", the tool's --orientation: "density" or "level-set").
enum class IsoOrientation {
  /// Density data (CT, MRI, any "more is inside" field): inside where f > isoValue; the
  /// outward normal is -grad f / |grad f|. The default.
  Density,
  /// A level set or signed distance field: inside where f < isoValue; the outward normal is
  /// grad f / |grad f| (the convention of implicit surfaces and of levelSetGeometry).
  LevelSet,
};

/// The orientation a field's own description gives: LevelSet for an OpenVDB grid of class
/// level set (SparseScalVolData::levelSet), Density for everything else. The tool and scene
/// files use it when no orientation is given.
IsoOrientation naturalOrientation(const ScalVolData& volume);

/// "density" or "level-set".
std::string_view isoOrientationName(IsoOrientation orientation);
/// The orientation named by isoOrientationName; InvalidArgument listing the names otherwise.
IsoOrientation parseIsoOrientation(std::string_view name);

struct IsoOptions {
  /// Which side is inside (see IsoOrientation).
  IsoOrientation orientation = IsoOrientation::Density;
  Kernel kernel = Kernel::Trilinear;
  IsoMethod method = IsoMethod::Exact;
  NormalScheme normals = NormalScheme::Kernel;
  /// Sample spacing along the ray, in cells of the dominant axis, for the sign search of
  /// cubic kernels and for double reconstruction. Crossings closer together than this can
  /// be missed there (never with the exact trilinear method).
  double sampleStep = 0.25;
  /// Cells per side of the min/max blocks used to skip empty space (a sparse volume's blocks
  /// are its tree's leaves, 8^3 cells, whatever this says).
  int blockSize = 8;
  /// Skip blocks whose value range cannot hold the iso-value (3D DDA over the blocks).
  bool emptySpaceSkipping = true;
  /// Keep the last reconstructed voxel neighbourhood per thread (a VoxelCache) for cubic
  /// kernels: the cell's range test, the sign search and root refinement inside it, the
  /// hit's normal and curvature, and the next pixel's ray through the same cell reuse one
  /// gather. Off, every evaluation gathers its 4^3 coefficients afresh; results are
  /// identical either way (off exists to measure what the cache saves: iso_bench).
  bool voxelCache = true;
};

/// The iso-surface {x : f(x) = isoValue} of a scalar field: a sampled volume reconstructed
/// with a kernel (case 1), or an analytic field (case 2), whose hits are found with the
/// same guaranteed interval root isolation as implicit AnaSmurfs (for template callables,
/// polynomial fields in Bernstein form; sign sampling for opaque ones) on g = isoValue - f
/// inside the field's domain.
///
/// Orientation (IsoOptions::orientation): density data by default, inside where f > isoValue
/// and the outward normal -grad f / |grad f|, so a bright ball in a dark volume has positive
/// curvature; a level set or distance field (IsoOrientation::LevelSet) the other way round,
/// so a signed distance field of a ball (negative inside) has positive curvature too.
/// Lengths are world units (the grid's spacing and origin apply).
///
/// Hit records carry t only. Per-point record: grad f and the Hessian of f (world units),
/// filled on first request of a normal or curvature. Where grad f = 0 the normal and
/// curvature are undefined (SmurfPoint::normalDefined, Curvature::defined).
///
/// Immutable after construction; the min/max blocks are built in the constructor.
class IsoSmurf : public Smurf {
 public:
  /// Throws InvalidArgument for a null volume, a non-finite iso-value, a block size below 1
  /// or a sample step outside (0, 4].
  static std::shared_ptr<IsoSmurf> create(std::shared_ptr<const ScalVolData> volume,
                                          double isoValue, const IsoOptions& options = {});

  /// Use create(); the Key keeps every IsoSmurf in a shared_ptr.
  IsoSmurf(Key, std::shared_ptr<const ScalVolData> volume, double isoValue, const IsoOptions& options);
  ~IsoSmurf() override;

  /// The box of the min/max blocks that may hold the surface (sampled data; all of them
  /// without empty-space skipping), within the volume's: a brain inside a head's MRI box is
  /// framed by the brain. The volume's box for analytic data and where no block holds it.
  Bounds bounds() const override { return bounds_; }
  const ScalVolData& volume() const { return *volume_; }
  double isoValue() const { return iso_; }
  const IsoOptions& options() const { return options_; }
  /// Fraction of min/max blocks that may hold the surface (1 - the empty space skipped).
  double activeBlockFraction() const;

  /// f at x, reconstructed with the surface's kernel (world units).
  double value(const Vec3& x) const;
  /// grad f at x (world units).
  Vec3 gradient(const Vec3& x) const;
  /// True once the kernel's gradient and Hessian are in the point (for tests: what a
  /// normal or curvature request computed). Throws for a point of another surface.
  bool hasKernelDerivatives(const SmurfPoint& p) const;
  std::string describe() const override;

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override;
  std::optional<Hit> intersectFirst(const Ray& ray) const override;
  void evaluate(const SmurfPoint& p, Quantities wanted) const override;
  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                      double distance, double tolerance) const override;
  /// Sampled data: the level set through the point of the volume blurred by `scale`
  /// (SampledScalVolData::blurred), oriented as this surface, its derivatives taken with the
  /// surface's kernel (Catmull-Rom for a trilinear surface, whose Hessian has no pure second
  /// derivatives). Analytic and sparse data: empty.
  CurvatureField scaledCurvature(double scale) const override;

 private:
  void cast(const Ray& ray, bool firstOnly, std::vector<Hit>& out) const;
  bool blockActive(int bx, int by, int bz) const;
  void buildCellMasks(Kernel kernel);
  double outward() const;  // the sign that turns grad f into the outward normal

  std::shared_ptr<const ScalVolData> volume_;
  const SampledScalVolData* sampled_;  // volume_'s grid, null for analytic data
  // The grid's map as cast() needs it, kept: axis-aligned or not, world to index, the box
  // rays are clipped to (in world space when aligned, in index space otherwise).
  bool aligned_ = true;
  glm::dmat3 indexFromWorld_{1.0};
  Bounds clipBox_;
  double iso_;
  IsoOptions options_;
  std::array<int, 3> blocks_{};
  std::vector<std::uint8_t> active_;  // per block: may hold the iso-surface
  // A coarser level for the traversal: groups of 8^3 blocks, active when any of theirs is, so
  // that a ray crosses empty space a group at a time.
  std::array<int, 3> macros_{};
  std::vector<std::uint8_t> macroActive_;
  // Cubic kernels: per cell of each active block, one bit: may its 4^3 coefficients hold the
  // iso-value? (The sign search then skips the others without gathering them.) cellMasks_
  // holds maskWords_ words per active block, in the order of maskIndex_ (per block; the
  // largest uint32 for the inactive ones); empty for trilinear data and without empty-space
  // skipping.
  std::size_t maskWords_ = 0;
  std::vector<std::uint32_t> maskIndex_;
  std::vector<std::uint64_t> cellMasks_;
  std::unique_ptr<detail::ImplicitSolver> analytic_;  // case 2: roots of iso - f
  std::unique_ptr<detail::SparseBlocks> sparseBlocks_;  // a sparse volume's active blocks and groups
  Bounds bounds_;  // see bounds()
};

}  // namespace smurf
