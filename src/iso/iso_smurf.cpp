// Case 1: iso-surfaces of sampled volumes (see iso_smurf.h).

#include "smurf/iso/iso_smurf.h"

#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <array>
#include <limits>
#include <string>
#include <unordered_set>

#include "../core/parallel_chunks.h"
#include "../core/plane_curve.h"
#include "../math/implicit_solver.h"
#include "../math/root_finding.h"
#include "../volume/typed_samples.h"
#include "smurf/core/error.h"

namespace smurf {

namespace detail {

// A set of integer triples inside a box [lo, hi]: one bit per triple of the box where that
// takes at most 16 MiB (a ray's traversal asks it for every block it crosses), a hash set
// otherwise.
class BoxSet {
 public:
  BoxSet() = default;
  BoxSet(const std::array<int, 3>& lo, const std::array<int, 3>& hi) : lo_(lo) {
    for (int a = 0; a < 3; ++a) dims_[a] = hi[a] >= lo[a] ? std::uint64_t(std::int64_t(hi[a]) - lo[a] + 1) : 0;
    dense_ = double(dims_[0]) * double(dims_[1]) * double(dims_[2]) <= double(std::uint64_t(1) << 27);
    if (dense_) bits_.assign(std::size_t((dims_[0] * dims_[1] * dims_[2] + 63) / 64), 0);
  }
  void insert(const std::array<int, 3>& c) {
    if (!dense_) {
      count_ += set_.insert(c).second;
      return;
    }
    const std::uint64_t i = index(c.data());
    const std::uint64_t bit = std::uint64_t(1) << (i & 63);
    if (!(bits_[i >> 6] & bit)) ++count_;
    bits_[i >> 6] |= bit;
  }
  // c must lie in the box (the traversal clamps its cells to it).
  bool contains(const int (&c)[3]) const {
    if (!dense_) return set_.count({c[0], c[1], c[2]}) != 0;
    const std::uint64_t i = index(c);
    return (bits_[i >> 6] >> (i & 63)) & 1;
  }
  std::size_t size() const { return count_; }

 private:
  std::uint64_t index(const int* c) const {
    return (std::uint64_t(c[2] - lo_[2]) * dims_[1] + std::uint64_t(c[1] - lo_[1])) * dims_[0] + std::uint64_t(c[0] - lo_[0]);
  }
  struct Hash {
    std::size_t operator()(const std::array<int, 3>& b) const {
      return std::size_t(b[0]) * 73856093u ^ std::size_t(b[1]) * 19349663u ^ std::size_t(b[2]) * 83492791u;
    }
  };
  std::array<int, 3> lo_{};
  std::uint64_t dims_[3] = {0, 0, 0};
  bool dense_ = true;
  std::vector<std::uint64_t> bits_;
  std::unordered_set<std::array<int, 3>, Hash> set_;
  std::size_t count_ = 0;
};

// IsoSmurf's blocks of a sparse volume: those whose cells may reconstruct the iso-value, and
// groups of kMacro^3 of them (any active).
struct SparseBlocks {
  BoxSet blocks, groups;
  std::size_t candidates = 0;     // blocks that read more than one value
  std::array<int, 3> lo{}, hi{};  // the candidates' box, in blocks
};

}  // namespace detail

namespace {

// The world box of the index box [lo, hi] (lo > hi along an axis: empty) under `toWorld`, the
// box of its 8 corners, within `volume`; `volume` itself for an empty one.
template <class ToWorld>
Bounds worldBox(const Vec3& lo, const Vec3& hi, ToWorld toWorld, const Bounds& volume) {
  if (lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) return volume;
  Bounds box;
  for (int k = 0; k < 8; ++k) {
    const Vec3 w = toWorld(Vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
    box.lo = glm::min(box.lo, w);
    box.hi = glm::max(box.hi, w);
  }
  box.lo = glm::max(box.lo, volume.lo);
  box.hi = glm::min(box.hi, volume.hi);
  return box.empty() ? volume : box;
}

constexpr double kInf = std::numeric_limits<double>::infinity();
// Blocks per side of a group, the traversal's coarsest level: a ray crosses empty space a
// group at a time.
constexpr int kMacro = 8;

// Amanatides-Woo traversal of cells of size `cellSize` (index units) along an index-space
// ray, with the cell index clamped to [lo, hi] per axis.
struct Dda {
  int cell[3], step[3], lo[3], hi[3];
  double tNext[3], tDelta[3];

  Dda(const Vec3& o, const Vec3& d, double t0, double cellSize, const int (&lo_)[3], const int (&hi_)[3]) {
    const Vec3 p = o + t0 * d;
    for (int a = 0; a < 3; ++a) {
      lo[a] = lo_[a];
      hi[a] = hi_[a];
      cell[a] = std::clamp(int(std::floor(p[a] / cellSize)), lo[a], hi[a]);
      if (d[a] > 0.0) {
        step[a] = 1;
        tNext[a] = t0 + ((cell[a] + 1) * cellSize - p[a]) / d[a];
        tDelta[a] = cellSize / d[a];
      } else if (d[a] < 0.0) {
        step[a] = -1;
        tNext[a] = t0 + (cell[a] * cellSize - p[a]) / d[a];
        tDelta[a] = -cellSize / d[a];
      } else {
        step[a] = 0;
        tNext[a] = kInf;
        tDelta[a] = kInf;
      }
    }
  }
  double exit() const { return std::min({tNext[0], tNext[1], tNext[2]}); }
  // Moves to the next cell; false when it leaves [lo, hi].
  bool advance() {
    const int a = tNext[0] < tNext[1] ? (tNext[0] < tNext[2] ? 0 : 2) : (tNext[1] < tNext[2] ? 1 : 2);
    cell[a] += step[a];
    tNext[a] += tDelta[a];
    return cell[a] >= lo[a] && cell[a] <= hi[a];
  }
};

// Newton's method safeguarded by bisection for a cubic on a bracket with a sign change.
double cubicRoot(const double c[4], double a, double b, bool positiveAtA) {
  auto f = [c](double s) { return ((c[3] * s + c[2]) * s + c[1]) * s + c[0]; };
  double x = 0.5 * (a + b);
  for (int i = 0; i < 100; ++i) {
    const double v = f(x);
    if (v == 0.0) return x;
    if ((v > 0.0) == positiveAtA) a = x; else b = x;
    const double dv = (3.0 * c[3] * x + 2.0 * c[2]) * x + c[1];
    double next = dv != 0.0 ? x - v / dv : 0.5 * (a + b);
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    if (next == x || b - a <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(x))) {
      return next;
    }
    x = next;
  }
  return x;
}

// How far a kernel's value can leave the range of the coefficients it weights, as a factor
// on the half-range about the mid-range: Catmull-Rom weights can overshoot (|w| sums to at
// most 1.25 per axis); B-spline and trilinear weights are convex.
double overshoot(Kernel k) { return k == Kernel::CatmullRom ? 1.25 * 1.25 * 1.25 : 1.0; }

// maskIndex_'s entry for a block without cell bits.
constexpr std::uint32_t kNoMask = std::numeric_limits<std::uint32_t>::max();

// May a weighted sum of values in [mn, mx] (with the kernel's overshoot) equal iso?
bool rangeHolds(double mn, double mx, double iso, Kernel k) {
  const double mid = 0.5 * (mn + mx), half = 0.5 * (mx - mn) * overshoot(k);
  return std::fabs(iso - mid) <= half;
}

// The cache for one evaluation: this thread's reconstructed voxel neighbourhood (shared by
// every IsoSmurf the thread casts: entries are keyed by volume, so stacked iso-surfaces of
// one volume reuse each other's), or with IsoOptions::voxelCache off `local` emptied, so
// that every evaluation gathers its neighbourhood afresh.
VoxelCache& voxelCache(bool perThread, VoxelCache& local) {
  thread_local VoxelCache cache;
  if (perThread) return cache;
  local.clear();
  return local;
}

}  // namespace

IsoOrientation naturalOrientation(const ScalVolData& volume) {
  const SparseScalVolData* sparse = volume.asSparse();
  return sparse && sparse->levelSet() ? IsoOrientation::LevelSet : IsoOrientation::Density;
}

std::string_view isoOrientationName(IsoOrientation orientation) {
  return orientation == IsoOrientation::LevelSet ? "level-set" : "density";
}

IsoOrientation parseIsoOrientation(std::string_view name) {
  if (name == "density") return IsoOrientation::Density;
  if (name == "level-set") return IsoOrientation::LevelSet;
  throw InvalidArgument("unknown iso-surface orientation '" + std::string(name) + "'; known: density, level-set");
}

std::shared_ptr<IsoSmurf> IsoSmurf::create(std::shared_ptr<const ScalVolData> volume,
                                           double isoValue, const IsoOptions& options) {
  return std::make_shared<IsoSmurf>(Key{}, std::move(volume), isoValue, options);
}

IsoSmurf::IsoSmurf(Key, std::shared_ptr<const ScalVolData> volume, double isoValue,
                   const IsoOptions& options)
    : volume_(std::move(volume)), sampled_(volume_ ? volume_->asSampled() : nullptr), iso_(isoValue),
      options_(options) {
  if (!volume_) throw InvalidArgument("IsoSmurf: no volume given");
  const std::string who = "IsoSmurf on '" + volume_->name() + "'";
  if (!std::isfinite(iso_)) throw InvalidArgument(who + ": the iso-value must be finite");
  if (options_.blockSize < 1) throw InvalidArgument(who + ": blockSize must be at least 1");
  if (!(options_.sampleStep > 0.0 && options_.sampleStep <= 4.0)) {
    throw InvalidArgument(who + ": sampleStep must lie in (0, 4] cells");
  }
  if (options_.orientation != IsoOrientation::Density && options_.orientation != IsoOrientation::LevelSet) {
    throw InvalidArgument(who + ": orientation must be IsoOrientation::Density or LevelSet");
  }
  if (const AnalyticScalVolData* f = volume_->asAnalytic()) {  // case 2: no grid, no blocks
    analytic_ = std::make_unique<detail::ImplicitSolver>(f->function().affine(-1.0, iso_),
                                                         volume_->bounds(), ImplicitOptions{},
                                                         who);
    bounds_ = volume_->bounds();
    return;
  }
  const Kernel kernel = options_.method == IsoMethod::DoubleReconstruction ? Kernel::Trilinear
                                                                             : options_.kernel;
  if (const SparseScalVolData* sparse = volume_->asSparse()) {
    if (kernel == Kernel::BSplineInterpolating) {
      throw InvalidArgument(who + ": the interpolating B-spline needs a dense grid's prefilter; a sparse (OpenVDB) grid "
                                  "takes trilinear, catmull-rom or bspline");
    }
    // The blocks that read more than one value, flagged by their ranges; every other block
    // reads one tile's value or the background: no crossing.
    auto b = std::make_unique<detail::SparseBlocks>();
    const auto& ranges = sparse->blockRanges(kernel);
    b->candidates = ranges.size();
    b->lo = {std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::max()};
    b->hi = {std::numeric_limits<int>::min(), std::numeric_limits<int>::min(), std::numeric_limits<int>::min()};
    for (const auto& r : ranges) {
      for (int a = 0; a < 3; ++a) {
        b->lo[a] = std::min(b->lo[a], r.block[a]);
        b->hi[a] = std::max(b->hi[a], r.block[a]);
      }
    }
    b->blocks = detail::BoxSet(b->lo, b->hi);
    b->groups = detail::BoxSet({b->lo[0] >> 3, b->lo[1] >> 3, b->lo[2] >> 3}, {b->hi[0] >> 3, b->hi[1] >> 3, b->hi[2] >> 3});
    // The box of the blocks rays visit: those holding the iso-value (every candidate without
    // skipping).
    std::array<int, 3> lo = b->lo, hi = b->hi;
    if (options_.emptySpaceSkipping) {
      lo.fill(std::numeric_limits<int>::max());
      hi.fill(std::numeric_limits<int>::min());
    }
    for (const auto& r : ranges) {
      if (!rangeHolds(r.min, r.max, iso_, kernel)) continue;
      b->blocks.insert(r.block);
      b->groups.insert({r.block[0] >> 3, r.block[1] >> 3, r.block[2] >> 3});
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], r.block[a]);
        hi[a] = std::max(hi[a], r.block[a]);
      }
    }
    const int B = SparseScalVolData::kBlock;
    bounds_ = worldBox(Vec3(lo[0], lo[1], lo[2]) * double(B), Vec3(hi[0] + 1, hi[1] + 1, hi[2] + 1) * double(B),
                       [&](const Vec3& i) { return sparse->origin() + sparse->axes() * i; }, volume_->bounds());
    sparseBlocks_ = std::move(b);
    return;
  }
  // Min/max of the coefficients each block of cells reads (the kernel's support reaches
  // radius - 1 samples beyond the cells), turned into a flag: may the block hold the surface?
  const Grid& g = sampled_->grid();
  aligned_ = g.axisAligned();
  indexFromWorld_ = g.indexFromWorld();
  clipBox_ = aligned_ ? g.bounds() : Bounds{Vec3(0.0), Vec3(g.size[0] - 1, g.size[1] - 1, g.size[2] - 1)};
  const int B = options_.blockSize;
  for (int a = 0; a < 3; ++a) blocks_[a] = (g.size[a] - 2) / B + 1;
  // The volume's shared min/max table (one for all iso-values of this volume and kernel).
  const auto& ranges = sampled_->blockRanges(kernel, B);
  active_.assign(ranges.size(), 0);
  for (std::size_t b = 0; b < ranges.size(); ++b) {
    const auto [mn, mx] = ranges[b];
    active_[b] = rangeHolds(mn, mx, iso_, kernel) || !options_.emptySpaceSkipping;
  }
  for (int a = 0; a < 3; ++a) macros_[a] = (blocks_[a] + kMacro - 1) / kMacro;
  macroActive_.assign(std::size_t(macros_[0]) * macros_[1] * macros_[2], 0);
  int lo[3] = {blocks_[0], blocks_[1], blocks_[2]}, hi[3] = {-1, -1, -1};  // the active blocks' box
  for (int bz = 0; bz < blocks_[2]; ++bz) {
    for (int by = 0; by < blocks_[1]; ++by) {
      for (int bx = 0; bx < blocks_[0]; ++bx) {
        if (!blockActive(bx, by, bz)) continue;
        macroActive_[(std::size_t(bz / kMacro) * macros_[1] + by / kMacro) * macros_[0] + bx / kMacro] = 1;
        const int c[3] = {bx, by, bz};
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], c[a]);
          hi[a] = std::max(hi[a], c[a]);
        }
      }
    }
  }
  // Block b holds the cells b B to (b + 1) B - 1, the last block fewer.
  auto corner = [&](int a, int block) { return double(std::min(block * B, g.size[a] - 1)); };
  bounds_ = worldBox(Vec3(corner(0, lo[0]), corner(1, lo[1]), corner(2, lo[2])),
                     Vec3(corner(0, hi[0] + 1), corner(1, hi[1] + 1), corner(2, hi[2] + 1)),
                     [&](const Vec3& i) { return g.toWorld(i); }, volume_->bounds());
  const bool sampledSearch = !(options_.method == IsoMethod::Exact && kernel == Kernel::Trilinear);
  if (options_.emptySpaceSkipping && sampledSearch && kernelRadius(kernel) == 2) buildCellMasks(kernel);
}

namespace {

// Minima and maxima over 4 consecutive entries along `axis` of a d[0] x d[1] x d[2] array (x
// fastest) given as its minima `lo` and maxima `hi`: arrays with d[axis] - 3 entries there.
void rangeOf4(const std::vector<float>& lo, const std::vector<float>& hi, const int (&d)[3], int axis,
              std::vector<float>& outLo, std::vector<float>& outHi) {
  int e[3] = {d[0], d[1], d[2]};
  e[axis] -= 3;
  const std::size_t stride = axis == 0 ? 1 : axis == 1 ? std::size_t(d[0]) : std::size_t(d[0]) * d[1];
  outLo.resize(std::size_t(e[0]) * e[1] * e[2]);
  outHi.resize(outLo.size());
  for (int z = 0; z < e[2]; ++z) {
    for (int y = 0; y < e[1]; ++y) {
      for (int x = 0; x < e[0]; ++x) {
        const std::size_t in = (std::size_t(z) * d[1] + y) * d[0] + x;
        float mn = lo[in], mx = hi[in];
        for (int k = 1; k < 4; ++k) {
          mn = std::min(mn, lo[in + k * stride]);
          mx = std::max(mx, hi[in + k * stride]);
        }
        const std::size_t out = (std::size_t(z) * e[1] + y) * e[0] + x;
        outLo[out] = mn;
        outHi[out] = mx;
      }
    }
  }
}

}  // namespace

// For every cell of every active block: rangeHolds over the 4^3 coefficients the cell reads,
// as castCells's sign search would find them one cell at a time (SampledScalVolData::cellRange),
// but for a block's inner cells by separable running minima and maxima over its (B + 3)^3
// coefficients (cells at the grid's border, where taps are clamped or extended, one by one).
void IsoSmurf::buildCellMasks(Kernel kernel) {
  const Grid& g = sampled_->grid();
  const int B = options_.blockSize;
  maskWords_ = (std::size_t(B) * B * B + 63) / 64;
  maskIndex_.assign(active_.size(), kNoMask);
  std::vector<std::size_t> list;
  for (std::size_t b = 0; b < active_.size(); ++b) {
    if (!active_[b]) continue;
    maskIndex_[b] = std::uint32_t(list.size());
    list.push_back(b);
  }
  cellMasks_.assign(list.size() * maskWords_, 0);
  const SampleView coefficient = sampled_->coefficients(kernel);
  const std::size_t sy = std::size_t(g.size[0]), sz = sy * std::size_t(g.size[1]);
  detail::parallelChunks(list.size(), 16, 0, [&](std::size_t begin, std::size_t end) {
    VoxelCache cache;
    std::vector<float> window, lo1, hi1, lo2, hi2;
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t b = list[i];
      const int block[3] = {int(b % std::size_t(blocks_[0])), int(b / std::size_t(blocks_[0]) % std::size_t(blocks_[1])),
                            int(b / (std::size_t(blocks_[0]) * std::size_t(blocks_[1])))};
      int o[3], n[3];
      bool inner = true;
      for (int a = 0; a < 3; ++a) {
        o[a] = block[a] * B;
        n[a] = std::min(B, g.size[a] - 1 - o[a]);  // the block's cells (the last block may be short)
        inner = inner && o[a] >= 1 && o[a] + n[a] + 1 < g.size[a];  // taps o - 1 .. o + n + 1
      }
      std::uint64_t* mask = &cellMasks_[i * maskWords_];
      auto set = [&](int x, int y, int z) {
        const std::size_t bit = (std::size_t(z) * B + y) * B + x;
        mask[bit >> 6] |= std::uint64_t(1) << (bit & 63);
      };
      if (!inner) {
        for (int z = 0; z < n[2]; ++z) {
          for (int y = 0; y < n[1]; ++y) {
            for (int x = 0; x < n[0]; ++x) {
              const int c[3] = {o[0] + x, o[1] + y, o[2] + z};
              const auto [mn, mx] = sampled_->cellRange(c, kernel, cache);
              if (rangeHolds(mn, mx, iso_, kernel)) set(x, y, z);
            }
          }
        }
        continue;
      }
      // The window of coefficients o - 1 .. o + n + 1 per axis, then minima and maxima over 4
      // along x, y and z in turn.
      const int w0 = n[0] + 3, w1 = n[1] + 3, w2 = n[2] + 3;
      window.resize(std::size_t(w0) * w1 * w2);
      for (int z = 0; z < w2; ++z) {
        for (int y = 0; y < w1; ++y) {
          const std::size_t row = std::size_t(o[2] - 1 + z) * sz + std::size_t(o[1] - 1 + y) * sy + std::size_t(o[0] - 1);
          coefficient.copyTo(row, std::size_t(w0), &window[(std::size_t(z) * w1 + y) * w0]);
        }
      }
      const int inX[3] = {w0, w1, w2}, inY[3] = {n[0], w1, w2}, inZ[3] = {n[0], n[1], w2};
      rangeOf4(window, window, inX, 0, lo1, hi1);
      rangeOf4(lo1, hi1, inY, 1, lo2, hi2);
      rangeOf4(lo2, hi2, inZ, 2, lo1, hi1);
      for (int z = 0; z < n[2]; ++z) {
        for (int y = 0; y < n[1]; ++y) {
          for (int x = 0; x < n[0]; ++x) {
            const std::size_t c = (std::size_t(z) * n[1] + y) * n[0] + x;
            const float mn = lo1[c], mx = hi1[c];
            if (rangeHolds(mn, mx, iso_, kernel)) set(x, y, z);
          }
        }
      }
    }
  });
}

IsoSmurf::~IsoSmurf() = default;

double IsoSmurf::activeBlockFraction() const {
  if (sparseBlocks_) {  // of the blocks that read more than one value (the others are skipped too)
    return sparseBlocks_->candidates ? double(sparseBlocks_->blocks.size()) / double(sparseBlocks_->candidates) : 0.0;
  }
  if (active_.empty()) return 1.0;  // analytic data: nothing is skipped
  return double(std::count(active_.begin(), active_.end(), 1)) / double(active_.size());
}

bool IsoSmurf::blockActive(int bx, int by, int bz) const {
  return active_[(std::size_t(bz) * blocks_[1] + by) * blocks_[0] + bx] != 0;
}

void IsoSmurf::intersectAll(const Ray& ray, std::vector<Hit>& out) const { cast(ray, false, out); }

std::optional<Hit> IsoSmurf::intersectFirst(const Ray& ray) const {
  thread_local std::vector<Hit> hits;  // reused: no allocation per ray
  hits.clear();
  cast(ray, true, hits);
  if (hits.empty()) return std::nullopt;
  return hits.front();
}

namespace {

// A sampled field as the traversal reads it (castCells): the ray in index space, clipped;
// blocks of `block` cells per side and groups of kMacro^3 blocks, each with a flag; the 8
// corners of a cell, a cell's coefficient range and the reconstructed value.
struct DenseCells {
  const SampledScalVolData& v;
  const Grid& g;
  bool aligned;
  const glm::dmat3& toIndex;
  const Bounds& clipBox;
  int block;
  std::array<int, 3> blocks, macros;
  const std::vector<std::uint8_t>& active;
  const std::vector<std::uint8_t>& macroActive;
  const std::vector<std::uint32_t>& maskIndex;  // IsoSmurf::buildCellMasks's
  const std::vector<std::uint64_t>& cellMasks;
  std::size_t maskWords;
  SampleView samples = v.samples();

  std::optional<std::pair<double, double>> clip(const Ray& ray, Vec3& o, Vec3& d) const {
    o = aligned ? (ray.origin - g.origin) / g.spacing : toIndex * (ray.origin - g.origin);
    d = aligned ? ray.direction / g.spacing : toIndex * ray.direction;
    return clipBox.clip(aligned ? ray : Ray{o, d, ray.tMin, ray.tMax});
  }
  int blockMin(int) const { return 0; }
  int blockMax(int a) const { return blocks[a] - 1; }
  int cellMax(int a) const { return g.size[a] - 2; }
  bool macroOn(const int (&m)[3]) const { return macroActive[(std::size_t(m[2]) * macros[1] + m[1]) * macros[0] + m[0]] != 0; }
  bool blockOn(const int (&b)[3]) const { return active[(std::size_t(b[2]) * blocks[1] + b[1]) * blocks[0] + b[0]] != 0; }
  // The active block's cell bits (bit (z B + y) B + x for the cell at (x, y, z) in it), or
  // null where there are none (the range is then found cell by cell).
  const std::uint64_t* cellMask(const int (&b)[3]) const {
    if (maskIndex.empty()) return nullptr;
    const std::uint32_t m = maskIndex[(std::size_t(b[2]) * blocks[1] + b[1]) * blocks[0] + b[0]];
    return m == kNoMask ? nullptr : &cellMasks[std::size_t(m) * maskWords];
  }
  void corners(const int (&c)[3], float (&c8)[8]) const { detail::cellCorners(samples, g, c, c8); }
  std::pair<double, double> cellRange(const int (&c)[3], Kernel k, VoxelCache& cache) const { return v.cellRange(c, k, cache); }
  double value(const Vec3& p, Kernel k, VoxelCache& cache) const { return v.value(p, k, cache); }
};

struct SparseCells {
  static constexpr int block = SparseScalVolData::kBlock;
  const SparseScalVolData& v;
  const detail::SparseBlocks& b;
  bool skipping;  // IsoOptions::emptySpaceSkipping

  std::optional<std::pair<double, double>> clip(const Ray& ray, Vec3& o, Vec3& d) const {
    if (b.candidates == 0) return std::nullopt;  // one value everywhere: no surface
    o = v.indexFromWorld() * (ray.origin - v.origin());
    d = v.indexFromWorld() * ray.direction;
    const int B = SparseScalVolData::kBlock;
    const Bounds box{Vec3(b.lo[0] * B, b.lo[1] * B, b.lo[2] * B), Vec3((b.hi[0] + 1) * B, (b.hi[1] + 1) * B, (b.hi[2] + 1) * B)};
    return box.clip(Ray{o, d, ray.tMin, ray.tMax});
  }
  int blockMin(int a) const { return b.lo[a]; }
  int blockMax(int a) const { return b.hi[a]; }
  int cellMax(int) const { return std::numeric_limits<int>::max(); }
  bool macroOn(const int (&m)[3]) const { return !skipping || b.groups.contains(m); }
  bool blockOn(const int (&c)[3]) const { return !skipping || b.blocks.contains(c); }
  const std::uint64_t* cellMask(const int (&)[3]) const { return nullptr; }
  void corners(const int (&c)[3], float (&c8)[8]) const { v.cellCorners(c, c8); }
  std::pair<double, double> cellRange(const int (&c)[3], Kernel k, VoxelCache& cache) const { return v.cellRange(c, k, cache); }
  double value(const Vec3& p, Kernel k, VoxelCache& cache) const { return v.value(p, k, cache); }
};

// Every crossing of `iso` along the ray through the cells (the first only with `firstOnly`),
// in order: three levels of traversal (groups of blocks, skipped whole where none of their
// blocks is active; the blocks of an active group; the cells of an active block), then
// IsoOptions::method inside each cell.
template <class Cells>
void castCells(const Cells& cells, const Ray& ray, bool firstOnly, std::vector<Hit>& out, double iso_,
               const IsoOptions& options_) {
  Vec3 o, d;
  const auto range = cells.clip(ray, o, d);
  if (!range) return;
  const double t0 = range->first, t1 = range->second;
  const int B = cells.block;
  const bool exactTrilinear = options_.method == IsoMethod::Exact && options_.kernel == Kernel::Trilinear;
  const Kernel kernel = options_.method == IsoMethod::DoubleReconstruction ? Kernel::Trilinear
                                                                             : options_.kernel;
  // Returns true when the search may stop (a first-hit query found its hit).
  auto emit = [&](double t) {
    if (!(t > ray.tMin && t < ray.tMax)) return false;
    out.push_back(Hit{t});
    return firstOnly;
  };

  VoxelCache local;
  // Sign search state for the sampled methods, carried across contiguous active blocks.
  const double dtSample = options_.sampleStep / std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  double tPrev = 0.0, vPrev = 0.0;
  bool havePrev = false;
  auto sampleSegment = [&](double ta, double tb) {
    auto f = [&](double t) {
      return cells.value(ray.at(t), kernel, voxelCache(options_.voxelCache, local)) - iso_;
    };
    if (!havePrev || tPrev != ta) {
      tPrev = ta;
      vPrev = f(ta);
      havePrev = true;
    }
    const int n = std::max(1, int(std::ceil((tb - ta) / dtSample)));
    for (int i = 1; i <= n; ++i) {
      const double t = i == n ? tb : ta + (tb - ta) * i / n;
      const double v = f(t);
      if ((v > 0.0) != (vPrev > 0.0)) {
        double root;
        if (options_.method == IsoMethod::DoubleReconstruction) {
          root = tPrev + (tPrev - t) * vPrev / (v - vPrev);  // linear between the samples
        } else {  // refined on the reconstructed field
          root = detail::illinoisRoot(f, tPrev, t, vPrev, v);
        }
        if (emit(root)) return true;
      }
      tPrev = t;
      vPrev = v;
    }
    return false;
  };
  // One cell of the sign search: skipped when the coefficients it reads (from the voxel
  // cache, which the samples inside the cell then reuse) cannot reconstruct the iso-value.
  // `mask`: the cell bits of the block whose first cell is `first` (cells.cellMask), or null.
  auto sampleCell = [&](const int (&c)[3], double tc0, double tc1, const std::uint64_t* mask, const int (&first)[3]) {
    if (tc1 <= tc0) return false;
    if (options_.emptySpaceSkipping) {
      bool holds;
      if (mask) {
        const std::size_t bit = (std::size_t(c[2] - first[2]) * B + (c[1] - first[1])) * B + (c[0] - first[0]);
        holds = (mask[bit >> 6] >> (bit & 63)) & 1;
      } else {
        const auto [mn, mx] = cells.cellRange(c, kernel, voxelCache(options_.voxelCache, local));
        holds = rangeHolds(mn, mx, iso_, kernel);
      }
      if (!holds) {
        havePrev = false;  // no crossing in here; the next cell evaluates its entry afresh
        return false;
      }
    }
    return sampleSegment(tc0, tc1);
  };

  // Exact trilinear crossings in one cell: the cubic f(t0 + s) - iso on [0, tc1 - tc0]
  // (Marmitt et al. 2004), split at the roots of its derivative. `positive` carries the
  // sign at the cell entry from the previous cell so that a crossing on a shared face is
  // found exactly once.
  std::optional<bool> positive;
  double tCarry = -kInf;
  auto cellRoots = [&](const int (&c)[3], double tc0, double tc1) {
    if (tc1 <= tc0) return false;
    float s[8];  // the corners, x fastest
    cells.corners(c, s);
    {  // A trilinear cell stays within its corner values: most cells need no cubic at all.
      const float mn = *std::min_element(s, s + 8), mx = *std::max_element(s, s + 8);
      if (mn > iso_ || mx < iso_) {
        positive = mn > iso_;
        tCarry = tc1;
        return false;
      }
    }
    const double u0 = o.x + tc0 * d.x - c[0], v0 = o.y + tc0 * d.y - c[1], w0 = o.z + tc0 * d.z - c[2];
    // Along x: four lines l0 + l1 s.
    double l0[4], l1[4];
    for (int q = 0; q < 4; ++q) {
      const double a = s[2 * q], b = s[2 * q + 1];
      l0[q] = a + (b - a) * u0;
      l1[q] = (b - a) * d.x;
    }
    // Along y: two quadratics.
    double m[2][3];
    for (int q = 0; q < 2; ++q) {
      const double a0 = l0[2 * q], a1 = l1[2 * q];
      const double e0 = l0[2 * q + 1] - a0, e1 = l1[2 * q + 1] - a1;  // L1 - L0
      m[q][0] = a0 + e0 * v0;
      m[q][1] = a1 + e0 * d.y + e1 * v0;
      m[q][2] = e1 * d.y;
    }
    // Along z: the cubic.
    const double e0 = m[1][0] - m[0][0], e1 = m[1][1] - m[0][1], e2 = m[1][2] - m[0][2];
    const double cub[4] = {m[0][0] + e0 * w0 - iso_, m[0][1] + e0 * d.z + e1 * w0,
                           m[0][2] + e1 * d.z + e2 * w0, e2 * d.z};
    auto f = [&cub](double x) { return ((cub[3] * x + cub[2]) * x + cub[1]) * x + cub[0]; };
    const double sl = tc1 - tc0;
    double split[4];
    int ns = 0;
    split[ns++] = 0.0;
    {  // roots of 3 c3 s^2 + 2 c2 s + c1 inside (0, sl)
      const double A = 3 * cub[3], Bq = 2 * cub[2], C = cub[1];
      double r[2];
      int nr = 0;
      if (A == 0.0) {
        if (Bq != 0.0) r[nr++] = -C / Bq;
      } else {
        const double disc = Bq * Bq - 4 * A * C;
        if (disc >= 0.0) {
          const double q = -0.5 * (Bq + std::copysign(std::sqrt(disc), Bq));
          if (q != 0.0) r[nr++] = C / q;
          r[nr++] = q / A;
        }
      }
      if (nr == 2 && r[0] > r[1]) std::swap(r[0], r[1]);
      for (int i = 0; i < nr; ++i) {
        if (r[i] > 0.0 && r[i] < sl) split[ns++] = r[i];
      }
    }
    split[ns++] = sl;
    bool prev = (positive && tCarry == tc0) ? *positive : f(0.0) > 0.0;
    for (int i = 1; i < ns; ++i) {
      const bool cur = f(split[i]) > 0.0;
      if (cur != prev && emit(tc0 + cubicRoot(cub, split[i - 1], split[i], prev))) return true;
      prev = cur;
    }
    positive = prev;
    tCarry = tc1;
    return false;
  };

  const int lastMacro[3] = {cells.blockMax(0) >> 3, cells.blockMax(1) >> 3, cells.blockMax(2) >> 3};
  const int firstMacro[3] = {cells.blockMin(0) >> 3, cells.blockMin(1) >> 3, cells.blockMin(2) >> 3};
  static_assert(kMacro == 8, "groups are found by shifting block indices");
  Dda macros(o, d, t0, double(B) * kMacro, firstMacro, lastMacro);
  double tm = t0;
  while (tm < t1) {
    const double tmEnd = std::min(macros.exit(), t1);
    const int(&m)[3] = macros.cell;
    if (tmEnd > tm && cells.macroOn(m)) {
      int blo[3], bhi[3];
      for (int a = 0; a < 3; ++a) {
        blo[a] = std::max(m[a] * kMacro, cells.blockMin(a));
        bhi[a] = std::min(m[a] * kMacro + kMacro - 1, cells.blockMax(a));
      }
      Dda blocks(o, d, tm, double(B), blo, bhi);
      double ta = tm;
      while (ta < tmEnd) {
        const double tb = std::min(blocks.exit(), tmEnd);
        if (tb > ta && cells.blockOn(blocks.cell)) {
          int lo[3], hi[3];
          for (int a = 0; a < 3; ++a) {
            lo[a] = blocks.cell[a] * B;
            hi[a] = std::min(lo[a] + B - 1, cells.cellMax(a));
          }
          const std::uint64_t* mask = cells.cellMask(blocks.cell);
          Dda cellWalk(o, d, ta, 1.0, lo, hi);
          double tc = ta;
          while (tc < tb) {
            const double te = std::min(cellWalk.exit(), tb);
            if (exactTrilinear ? cellRoots(cellWalk.cell, tc, te) : sampleCell(cellWalk.cell, tc, te, mask, lo)) return;
            tc = te;
            if (!cellWalk.advance()) break;
          }
        }
        ta = tb;
        if (!blocks.advance()) break;
      }
    }
    tm = tmEnd;
    if (!macros.advance()) break;
  }
}

}  // namespace

void IsoSmurf::cast(const Ray& ray, bool firstOnly, std::vector<Hit>& out) const {
  if (analytic_) {
    analytic_->isolate(ray, firstOnly, out);
    return;
  }
  if (sparseBlocks_) {
    castCells(SparseCells{*volume_->asSparse(), *sparseBlocks_, options_.emptySpaceSkipping}, ray, firstOnly, out, iso_,
              options_);
    return;
  }
  castCells(DenseCells{*sampled_, sampled_->grid(), aligned_, indexFromWorld_, clipBox_, options_.blockSize, blocks_, macros_,
                       active_, macroActive_, maskIndex_, cellMasks_, maskWords_},
            ray, firstOnly, out, iso_, options_);
}

double IsoSmurf::value(const Vec3& x) const {
  VoxelCache local;
  return volume_->value(x, options_.kernel, voxelCache(options_.voxelCache, local));
}

Vec3 IsoSmurf::gradient(const Vec3& x) const {
  VoxelCache local;
  return volume_->evaluateGradient(x, options_.kernel, voxelCache(options_.voxelCache, local)).gradient;
}

double IsoSmurf::outward() const { return options_.orientation == IsoOrientation::Density ? -1.0 : 1.0; }

namespace {

// The iso-surface as the level set g = 0 that step() follows: g < 0 inside, grad g outward.
struct OutwardField {
  const IsoSmurf& s;
  double sign;  // -1 for density data (inside above the iso-value), +1 for level sets
  bool inDomain(const Vec3& x) const { return s.bounds().contains(x); }
  double value(const Vec3& x) const { return sign * (s.value(x) - s.isoValue()); }
  Vec3 gradient(const Vec3& x) const { return sign * s.gradient(x); }
  std::pair<double, Vec3> valueAndGradient(const Vec3& x) const {
    VoxelCache local;
    const FieldSample f = s.volume().evaluateGradient(x, s.options().kernel, voxelCache(s.options().voxelCache, local));
    return {sign * (f.value - s.isoValue()), sign * f.gradient};
  }
};

// Per-point record: f's gradient and Hessian rows from the kernel at the point.
struct IsoPointData {
  Vec3 gradient;
  Vec3 hessian[3];
  bool hasDerivatives;
};

}  // namespace

void IsoSmurf::evaluate(const SmurfPoint& p, Quantities wanted) const {
  if (wanted.contains(Quantity::Position)) setPosition(p, rayPoint(p));
  // The paper's scheme needs grid points; analytic data has its exact gradient instead.
  const bool cdNormal = options_.normals == NormalScheme::CentralDifference && sampled_;
  const bool needKernel = wanted.contains(Quantity::Curvature) ||
                          (wanted.contains(Quantity::Normal) && !cdNormal);
  auto& d = pointData<IsoPointData>(p);
  if (needKernel && !d.hasDerivatives) {
    VoxelCache local;
    const FieldSample f = volume_->evaluate(p.position(), options_.kernel,
                                            voxelCache(options_.voxelCache, local));
    d = IsoPointData{f.gradient, {f.hessian[0], f.hessian[1], f.hessian[2]}, true};
  }
  // Density data: inside above the iso-value, so -grad f points out; a level set: grad f.
  if (wanted.contains(Quantity::Normal)) {
    const double s = outward();
    setNormal(p, levelSetNormal(s * (cdNormal ? sampled_->centralDifferenceGradient(p.position()) : d.gradient)));
  }
  if (wanted.contains(Quantity::Curvature)) {
    const double s = outward();
    const Vec3 H[3] = {s * d.hessian[0], s * d.hessian[1], s * d.hessian[2]};
    setCurvature(p, levelSetGeometry(s * d.gradient, H).curvature);
  }
}

CurvatureField IsoSmurf::scaledCurvature(double scale) const {
  if (!sampled_) return {};
  const Kernel kernel = options_.kernel == Kernel::Trilinear ? Kernel::CatmullRom : options_.kernel;
  // The approximating B-spline's field (C2: its Hessian is continuous) is kept every `step`
  // samples along an axis where the scale spans three steps or more (see
  // SampledScalVolData::blurred). The B-spline smooths by a variance of h^2 / 3 on a grid of
  // spacing h, so the Gaussian is narrowed to leave the sum what it is on the full grid:
  // sigma^2 - (step^2 - 1) h^2 / 3. On the CT head's field at its line art's scale (10.4
  // samples, step 3) principal directions then differ from the full grid's by 0.07 degrees
  // (median; p90 0.33) and k1 by 0.2% (p90 1.3%). The other kernels' second derivatives jump
  // at cell faces, which a coarser grid would widen: they keep every sample.
  const Grid& g = sampled_->grid();
  std::array<int, 3> step{1, 1, 1};
  Vec3 sigma(scale);
  if (kernel == Kernel::BSpline) {
    for (int a = 0; a < 3; ++a) {
      const double h = g.spacing[a] * glm::length(g.direction[a]);
      step[a] = std::clamp(int(std::floor(scale / (3.0 * h))), 1, std::max(g.size[a] - 1, 1));
      if (step[a] > 1) sigma[a] = std::sqrt(scale * scale - (step[a] * step[a] - 1) * h * h / 3.0);
    }
  }
  return [blurred = std::shared_ptr<const SampledScalVolData>(sampled_->blurred(sigma, step)), kernel,
          s = outward()](const SmurfPoint& p) {
    thread_local VoxelCache cache;  // a line's steps stay in a cell or two
    const FieldSample f = blurred->evaluate(p.position(), kernel, cache);
    const Vec3 H[3] = {s * f.hessian[0], s * f.hessian[1], s * f.hessian[2]};
    Curvature k = levelSetGeometry(s * f.gradient, H).curvature;
    if (!k.defined || !p.normalDefined()) return Curvature::undefinedValue();
    // Into the point's own tangent plane (the blurred level set's is tilted a little).
    const Vec3 n = p.normal();
    const Vec3 d1 = k.dir1 - glm::dot(k.dir1, n) * n;
    if (!(glm::length(d1) > 1e-6)) return Curvature::undefinedValue();  // the two planes at right angles
    k.dir1 = glm::normalize(d1);
    k.dir2 = glm::cross(n, k.dir1);
    return k;
  };
}

std::string IsoSmurf::describe() const {
  char iso[32];
  std::snprintf(iso, sizeof iso, "%.9g", iso_);
  return "IsoSmurf on '" + volume_->name() + "' at iso-value " + iso;
}

/// True once the kernel's gradient and Hessian are in the point (tests of laziness).
bool IsoSmurf::hasKernelDerivatives(const SmurfPoint& p) const {
  if (&p.surface() != this) throw InvalidArgument("IsoSmurf::hasKernelDerivatives: a point of " + p.surface().describe());
  return pointData<IsoPointData>(p).hasDerivatives;
}

std::optional<SmurfPoint> IsoSmurf::stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance,
                                              double tolerance) const {
  const auto end = detail::stepOnLevelSet(OutwardField{*this, outward()}, from.position(), from.normal(),
                                          tangent, distance, bounds().diagonal(), tolerance);
  if (!end) return std::nullopt;
  return makePoint(from, *end, Hit{});
}

}  // namespace smurf
