#include "smurf/volume/scal_vol_data.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "../core/parallel_chunks.h"
#include "../core/reader_util.h"
#include "../math/implicit_solver.h"
#include "kernel_sums.h"
#include "typed_samples.h"
#include "smurf/core/error.h"

namespace smurf {

using detail::IndexSample;
using detail::kernelGradient;
using detail::kernelSample;
using detail::kernelValue;
using detail::nextVolumeId;
using detail::withSamples;
using detail::worldSample;

void Grid::validate(const std::string& what) const {
  for (int a = 0; a < 3; ++a) {
    if (size[a] < 2 || size[a] > (1 << 20)) {
      std::ostringstream s;
      s << what << ": grid size along axis " << a << " must be between 2 and 2^20, got "
        << size[a];
      throw InvalidArgument(s.str());
    }
    if (!(spacing[a] > 0.0) || !std::isfinite(spacing[a])) {
      std::ostringstream s;
      s << what << ": spacing along axis " << a << " must be positive and finite, got "
        << spacing[a];
      throw InvalidArgument(s.str());
    }
  }
  if (!isFinite(origin)) throw InvalidArgument(what + ": origin must be finite");
  if (!axisAligned()) {
    const double scale = glm::length(direction[0]) * glm::length(direction[1]) * glm::length(direction[2]);
    const double det = glm::determinant(direction);
    if (!std::isfinite(scale) || !(std::fabs(det) > 1e-9 * scale)) {
      throw InvalidArgument(what + ": the directions of the index axes must be finite and independent");
    }
  }
  if (double(size[0]) * size[1] * size[2] > double(1ull << 34)) {
    throw InvalidArgument(what + ": more than 2^34 samples");
  }
}

glm::dmat3 Grid::indexFromWorld() const {
  glm::dmat3 a = direction;
  for (int c = 0; c < 3; ++c) a[c] *= spacing[c];  // column c: the world step of index c
  return glm::inverse(a);
}

Bounds Grid::bounds() const {
  const Vec3 last(size[0] - 1, size[1] - 1, size[2] - 1);
  if (axisAligned()) return Bounds{origin, toWorld(last)};
  Bounds b;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p = toWorld(Vec3(corner & 1 ? last.x : 0.0, corner & 2 ? last.y : 0.0, corner & 4 ? last.z : 0.0));
    b = b.merged(Bounds{p, p});
  }
  return b;
}

Kernel parseKernel(const std::string& name) {
  if (name == "trilinear" || name == "linear") return Kernel::Trilinear;
  if (name == "catmull-rom" || name == "cubic") return Kernel::CatmullRom;
  if (name == "bspline") return Kernel::BSpline;
  if (name == "bspline-interp") return Kernel::BSplineInterpolating;
  throw InvalidArgument("unknown kernel '" + name +
                        "'; use trilinear, catmull-rom, bspline or bspline-interp");
}

const char* kernelName(Kernel k) {
  switch (k) {
    case Kernel::Trilinear: return "trilinear";
    case Kernel::CatmullRom: return "catmull-rom";
    case Kernel::BSpline: return "bspline";
    case Kernel::BSplineInterpolating: return "bspline-interp";
  }
  return "?";
}

namespace {

// The cell holding a continuous index (clamped to the grid: outside, the border cell) and the
// position inside it, in [0, 1] per axis.
void locateCell(const Grid& g, const Vec3& idx, int (&base)[3], double (&frac)[3]) {
  for (int a = 0; a < 3; ++a) {
    const double x = std::clamp(idx[a], 0.0, double(g.size[a] - 1));
    base[a] = std::min(int(std::floor(x)), g.size[a] - 2);
    frac[a] = x - base[a];
  }
}

// Beyond a border the interpolating B-spline's coefficients continue by extrapolation, the same
// in the prefilter and in evaluation: cubic (c[-1] = 4 c[0] - 6 c[1] + 4 c[2] - c[3], the
// not-a-knot condition: the spline is one cubic over the first two cells, so cubics are
// reproduced up to the border) on lines of 4 or more nodes, linear (c[-1] = 2 c[0] - c[1])
// on shorter ones. Weights of c[border], c[border -+ 1], ... for a line of n nodes:
struct Extrapolation {
  int taps;
  double w[4];
};
Extrapolation extrapolation(int n) {
  if (n >= 4) return {4, {4.0, -6.0, 4.0, -1.0}};
  return {2, {2.0, -1.0, 0.0, 0.0}};
}

// Cubic B-spline prefilter of one line in place: afterwards the B-spline through the
// coefficients c interpolates the samples s, (c[k-1] + 4 c[k] + c[k+1]) / 6 = s[k] at every
// node, with c[-1] and c[n] the extrapolation above. For n >= 4 the rows of nodes 0, 1, 2
// combine (row 0 + row 2 - 8 row 1) to c[1] = (8 s[1] - s[0] - s[2]) / 6, and likewise at the
// far end; the rows of nodes 2 .. n-3 are then a tridiagonal system with c[1] and c[n-2] as
// its ends (solved in double precision by the Thomas algorithm), and rows 1 and n-2 give
// c[0] and c[n-1]. A line of 3 nodes is the natural spline, of 2 the line through them.
void prefilterLine(std::vector<double>& c, std::vector<double>& s, std::vector<double>& upper) {
  const int n = int(c.size());
  if (n == 2) return;
  if (n == 3) {
    const double mid = 0.5 * (c[0] + c[2]);
    c[1] = mid + 1.5 * (c[1] - mid);  // e[1] = 6 (s[1] - L(1)) / 4 on top of the line L
    return;
  }
  s.assign(c.begin(), c.end());  // the samples (a scratch line kept by the caller)
  c[1] = (8.0 * s[1] - s[0] - s[2]) / 6.0;
  c[n - 2] = (8.0 * s[n - 2] - s[n - 1] - s[n - 3]) / 6.0;
  // Forward sweep over rows 2 .. n-3: c[k-1] + 4 c[k] + c[k+1] = 6 s[k].
  upper.assign(n, 0.0);
  double prevUpper = 0.0, prev = c[1];
  for (int k = 2; k <= n - 3; ++k) {
    const double denom = 4.0 - prevUpper;
    upper[k] = 1.0 / denom;
    prev = (6.0 * s[k] - (k == 2 ? c[1] : prev) - (k == n - 3 ? c[n - 2] : 0.0)) / denom;
    c[k] = prev;
    prevUpper = upper[k];
  }
  double next = 0.0;
  for (int k = n - 3; k >= 2; --k) {
    next = c[k] - upper[k] * next;
    c[k] = next;
  }
  c[0] = 6.0 * s[1] - 4.0 * c[1] - c[2];
  c[n - 1] = 6.0 * s[n - 2] - 4.0 * c[n - 2] - c[n - 3];
}

// A coefficient of the interpolating B-spline at any index within one node of the grid,
// extrapolated per axis beyond the borders.
double extendedCoefficient(const std::vector<float>& c, const Grid& g, int i, int j, int k) {
  const int idx[3] = {i, j, k};
  for (int a = 0; a < 3; ++a) {
    const int n = g.size[a];
    if (idx[a] >= 0 && idx[a] < n) continue;
    const Extrapolation x = extrapolation(n);
    const int edge = idx[a] < 0 ? 0 : n - 1, step = idx[a] < 0 ? 1 : -1;
    double v = 0.0;
    for (int t = 0; t < x.taps; ++t) {
      int q[3] = {i, j, k};
      q[a] = edge + t * step;
      v += x.w[t] * extendedCoefficient(c, g, q[0], q[1], q[2]);
    }
    return v;
  }
  return c[g.index(i, j, k)];
}

}  // namespace

ScalVolData::~ScalVolData() = default;

double ScalVolData::value(const Vec3& world, Kernel kernel) const {
  VoxelCache local;
  return value(world, kernel, local);
}

FieldSample ScalVolData::evaluate(const Vec3& world, Kernel kernel) const {
  VoxelCache local;
  return evaluate(world, kernel, local);
}

FieldSample ScalVolData::evaluateGradient(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  FieldSample f = evaluate(world, kernel, cache);
  for (Vec3& row : f.hessian) row = Vec3(0.0);
  return f;
}

std::shared_ptr<SampledScalVolData> ScalVolData::sampledOn(const Grid& grid, std::string name) const {
  grid.validate("sampling '" + name_ + "'");
  std::vector<float> s(grid.sampleCount());
  VoxelCache cache;
  for (int k = 0; k < grid.size[2]; ++k) {
    for (int j = 0; j < grid.size[1]; ++j) {
      for (int i = 0; i < grid.size[0]; ++i) {
        s[grid.index(i, j, k)] = float(value(grid.toWorld(Vec3(i, j, k)), Kernel::Trilinear, cache));
      }
    }
  }
  return std::make_shared<SampledScalVolData>(grid, std::move(s), std::move(name));
}

// --- AnalyticScalVolData ------------------------------------------------------------------

AnalyticScalVolData::AnalyticScalVolData(ScalarFunction f, const Bounds& domain, std::string name)
    : ScalVolData(std::move(name)),
      solver_(std::make_unique<detail::ImplicitSolver>(std::move(f), domain, ImplicitOptions{},
                                                       "analytic field '" + name_ + "'")) {}

AnalyticScalVolData::~AnalyticScalVolData() = default;

const ScalarFunction& AnalyticScalVolData::function() const { return solver_->function(); }

Bounds AnalyticScalVolData::bounds() const { return solver_->box(); }

double AnalyticScalVolData::value(const Vec3& world, Kernel, VoxelCache&) const { return solver_->value(world); }

FieldSample AnalyticScalVolData::evaluate(const Vec3& world, Kernel, VoxelCache&) const {
  FieldSample f;
  f.value = solver_->value(world);
  if (solver_->exactDerivatives()) {
    solver_->derivativesAD(world, f.gradient, f.hessian);
  } else {
    f.gradient = solver_->gradientFD(world);
    solver_->hessianFD(world, f.hessian);
  }
  return f;
}

// --- SampledScalVolData -------------------------------------------------------------------

SampledScalVolData::SampledScalVolData(const Grid& grid, SampleVector samples, std::string name)
    : ScalVolData(std::move(name)), id_(nextVolumeId()), grid_(grid), samples_(std::move(samples)) {
  grid_.validate("volume '" + name_ + "'");
  aligned_ = grid_.axisAligned();
  toIndex_ = grid_.indexFromWorld();
  std::visit([this](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    view_ = SampleView(voxelTypeOf<T>(), v.data(), v.size());
  }, samples_);
  const std::size_t n = view_.size();
  if (n != grid_.sampleCount()) {
    throw InvalidArgument("volume '" + name_ + "': " + std::to_string(n) + " samples for a grid of " +
                          std::to_string(grid_.sampleCount()));
  }
  if (const auto* f = std::get_if<std::vector<float>>(&samples_)) {
    const std::size_t bad = detail::firstNonFinite(f->data(), n);
    if (bad < n) throw InvalidArgument("volume '" + name_ + "': sample " + std::to_string(bad) + " is not finite");
  }
  // Eight running minima and maxima: independent chains the processor overlaps.
  withSamples(view_, [&](const auto* s) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(s)>>;
    std::array<T, 8> lo, hi;
    lo.fill(s[0]);
    hi.fill(s[0]);
    const std::size_t whole = n - n % 8;
    for (std::size_t i = 0; i < whole; i += 8) {
      for (int k = 0; k < 8; ++k) {
        lo[k] = std::min(lo[k], s[i + k]);
        hi[k] = std::max(hi[k], s[i + k]);
      }
    }
    for (std::size_t i = whole; i < n; ++i) {
      lo[0] = std::min(lo[0], s[i]);
      hi[0] = std::max(hi[0], s[i]);
    }
    min_ = float(*std::min_element(lo.begin(), lo.end()));
    max_ = float(*std::max_element(hi.begin(), hi.end()));
  });
}

SampledScalVolData::~SampledScalVolData() = default;

float SampledScalVolData::sample(int i, int j, int k) const {
  i = std::clamp(i, 0, grid_.size[0] - 1);
  j = std::clamp(j, 0, grid_.size[1] - 1);
  k = std::clamp(k, 0, grid_.size[2] - 1);
  return view_[grid_.index(i, j, k)];
}

void SampledScalVolData::cellCorners(const int (&cell)[3], float (&corners)[8]) const {
  detail::cellCorners(view_, grid_, cell, corners);
}

SampleView SampledScalVolData::coefficients(Kernel kernel) const {
  if (kernel != Kernel::BSplineInterpolating) return view_;
  std::call_once(prefilterOnce_, [this] {
    const auto& n = grid_.size;
    std::vector<double> c = withSamples(view_, [&](const auto* s) { return std::vector<double>(s, s + view_.size()); });
    std::vector<double> line, samples, scratch;
    for (int axis = 0; axis < 3; ++axis) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      line.resize(n[axis]);
      for (int q = 0; q < n[a2]; ++q) {
        for (int p = 0; p < n[a1]; ++p) {
          std::array<int, 3> idx{};
          idx[a1] = p;
          idx[a2] = q;
          for (int i = 0; i < n[axis]; ++i) {
            idx[axis] = i;
            line[i] = c[grid_.index(idx[0], idx[1], idx[2])];
          }
          prefilterLine(line, samples, scratch);
          for (int i = 0; i < n[axis]; ++i) {
            idx[axis] = i;
            c[grid_.index(idx[0], idx[1], idx[2])] = line[i];
          }
        }
      }
    }
    prefiltered_.assign(c.begin(), c.end());
  });
  return SampleView(VoxelType::Float32, prefiltered_.data(), prefiltered_.size());
}

const double* SampledScalVolData::neighbourhood(const int (&base)[3], Kernel kernel,
                                         VoxelCache& cache) const {
  // Key: which coefficients and how many taps (radius 1 gathers only the inner 2^3).
  const int r = kernelRadius(kernel);
  const int array = kernel == Kernel::BSplineInterpolating ? 2 : r - 1;
  if (cache.volume_ == id_ && cache.array_ == array && cache.base_[0] == base[0] &&
      cache.base_[1] == base[1] && cache.base_[2] == base[2]) {
    ++cache.hits_;
    return cache.c_;
  }
  ++cache.misses_;
  const SampleView c = coefficients(kernel);
  const int lo = 2 - r, hi = 2 + r;  // tap range inside [0, 4)
  bool interior = true;
  for (int a = 0; a < 3; ++a) interior = interior && base[a] + lo - 1 >= 0 && base[a] + hi - 2 < grid_.size[a];
  if (kernel == Kernel::BSplineInterpolating && !interior) {
    // Taps beyond the border: the interpolating spline's coefficients extended the way its
    // prefilter assumed, so that it interpolates the border samples too (issue #19 item 9).
    for (int kk = lo; kk < hi; ++kk) {
      for (int jj = lo; jj < hi; ++jj) {
        for (int ii = lo; ii < hi; ++ii) {
          cache.c_[16 * kk + 4 * jj + ii] =
              extendedCoefficient(prefiltered_, grid_, base[0] + ii - 1, base[1] + jj - 1, base[2] + kk - 1);
        }
      }
    }
    cache.volume_ = id_;
    cache.array_ = array;
    cache.haveRange_ = false;
    for (int a = 0; a < 3; ++a) cache.base_[a] = base[a];
    return cache.c_;
  }
  withSamples(c, [&](const auto* samples) {
    if (interior) {  // every tap inside the grid: rows copied as they are
      const std::size_t sy = std::size_t(grid_.size[0]), sz = sy * std::size_t(grid_.size[1]);
      const auto* corner = samples + grid_.index(base[0] + lo - 1, base[1] + lo - 1, base[2] + lo - 1);
      for (int kk = lo; kk < hi; ++kk) {
        for (int jj = lo; jj < hi; ++jj) {
          const auto* row = corner + std::size_t(kk - lo) * sz + std::size_t(jj - lo) * sy;
          double* out = cache.c_ + 16 * kk + 4 * jj;
          for (int ii = lo; ii < hi; ++ii) out[ii] = row[ii - lo];
        }
      }
    } else {  // the other kernels repeat the border sample
      for (int kk = lo; kk < hi; ++kk) {
        const int k = std::clamp(base[2] + kk - 1, 0, grid_.size[2] - 1);
        for (int jj = lo; jj < hi; ++jj) {
          const int j = std::clamp(base[1] + jj - 1, 0, grid_.size[1] - 1);
          const auto* row = samples + grid_.index(0, j, k);
          double* out = cache.c_ + 16 * kk + 4 * jj;
          for (int ii = lo; ii < hi; ++ii) out[ii] = row[std::clamp(base[0] + ii - 1, 0, grid_.size[0] - 1)];
        }
      }
    }
  });
  cache.volume_ = id_;
  cache.array_ = array;
  cache.haveRange_ = false;
  for (int a = 0; a < 3; ++a) cache.base_[a] = base[a];
  return cache.c_;
}

std::pair<double, double> SampledScalVolData::cellRange(const int (&cell)[3], Kernel kernel,
                                                VoxelCache& cache) const {
  int base[3];
  for (int a = 0; a < 3; ++a) base[a] = std::clamp(cell[a], 0, grid_.size[a] - 2);
  neighbourhood(base, kernel, cache);
  return cache.range(kernelRadius(kernel));
}

std::pair<double, double> VoxelCache::range(int radius) {
  if (!haveRange_) {
    const int lo = 2 - radius, hi = 2 + radius;
    double mn = c_[16 * lo + 4 * lo + lo], mx = mn;
    for (int kk = lo; kk < hi; ++kk) {
      for (int jj = lo; jj < hi; ++jj) {
        for (int ii = lo; ii < hi; ++ii) {
          mn = std::min(mn, c_[16 * kk + 4 * jj + ii]);
          mx = std::max(mx, c_[16 * kk + 4 * jj + ii]);
        }
      }
    }
    min_ = mn;
    max_ = mx;
    haveRange_ = true;
  }
  return {min_, max_};
}

FieldSample SampledScalVolData::evaluate(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  return sample(world, kernel, cache, true);
}

FieldSample SampledScalVolData::evaluateGradient(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  return sample(world, kernel, cache, false);
}

FieldSample SampledScalVolData::sample(const Vec3& world, Kernel kernel, VoxelCache& cache, bool hessian) const {
  const Vec3 idx = indexOf(world);
  int base[3];
  double frac[3];
  locateCell(grid_, idx, base, frac);
  const double* n = neighbourhood(base, kernel, cache);
  const IndexSample s = hessian ? kernelSample(n, kernel, frac) : kernelGradient(n, kernel, frac);
  // Outside the grid (clamped) the field is constant along the clamped axes.
  bool inside[3];
  for (int a = 0; a < 3; ++a) inside[a] = idx[a] >= 0.0 && idx[a] <= grid_.size[a] - 1;
  if (!aligned_) return worldSample(s, inside, toIndex_);
  const Vec3& h = grid_.spacing;
  FieldSample f;
  f.value = s.v;
  f.gradient = Vec3(inside[0] ? s.gx / h.x : 0.0, inside[1] ? s.gy / h.y : 0.0, inside[2] ? s.gz / h.z : 0.0);
  if (hessian) {
    const double Hm[3][3] = {{s.hxx, s.hxy, s.hxz}, {s.hxy, s.hyy, s.hyz}, {s.hxz, s.hyz, s.hzz}};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) f.hessian[a][b] = inside[a] && inside[b] ? Hm[a][b] / (h[a] * h[b]) : 0.0;
    }
  }
  return f;
}

double SampledScalVolData::value(const Vec3& world, Kernel kernel, VoxelCache& cache) const {
  int base[3];
  double frac[3];
  locateCell(grid_, indexOf(world), base, frac);
  if (kernel == Kernel::Trilinear) {  // the hot path of ray casting: 8 samples, no cache
    double c[8];
    detail::cellCorners(view_, grid_, base, c);
    return detail::trilinearValue(c, frac);
  }
  return kernelValue(neighbourhood(base, kernel, cache), kernel, frac);
}

namespace {

// One pass of SampledScalVolData::blurred along `axis` of the dims[0] x dims[1] x dims[2] samples
// at `src`: at every step-th index along the axis (0, step, ...; `out` of them, the last may lie
// beyond the border), w[0] c[i] + sum over r = 1..radius of w[r] (c[i - r] + c[i + r]) in that
// order, the border value standing in beyond the border, written to `dst` (the same dims but
// `out` along the axis). `dst` may be `src` when step is 1: each part is read into a buffer of
// doubles before it is written, and the parts of a pass are disjoint.
template <class Src>
void blurAxis(const Src* src, const std::array<int, 3>& dims, int axis, int step, int out,
              const std::vector<double>& w, float* dst) {
  const int radius = int(w.size()) - 1, len = dims[axis];
  const std::size_t nx = std::size_t(dims[0]);
  if (axis == 0) {
    // x lines, contiguous: each copied with `radius` border values before it and enough after
    // it for the last output. The sums run over r outside and the outputs inside (each output's
    // terms in the same order), so that the loop vectorises.
    const std::size_t lines = std::size_t(dims[1]) * dims[2], outNx = std::size_t(out);
    const int last = (out - 1) * step;  // the last output's index
    detail::parallelChunks(lines, 256, 0, [&](std::size_t begin, std::size_t end) {
      std::vector<double> padded(std::size_t(last + 1 + 2 * radius)), sum(outNx);
      const double* line = padded.data() + radius;
      for (std::size_t l = begin; l < end; ++l) {
        const Src* row = src + l * nx;
        for (int i = -radius; i <= last + radius; ++i) padded[std::size_t(i + radius)] = row[std::clamp(i, 0, len - 1)];
        for (int k = 0; k < out; ++k) sum[std::size_t(k)] = w[0] * line[k * step];
        for (int r = 1; r <= radius; ++r) {
          const double wr = w[r];
          const double *lo = line - r, *hi = line + r;
          for (int k = 0; k < out; ++k) sum[std::size_t(k)] += wr * (lo[k * step] + hi[k * step]);
        }
        float* to = dst + l * outNx;
        for (int k = 0; k < out; ++k) to[k] = float(sum[std::size_t(k)]);
      }
    });
    return;
  }
  // y or z: slabs of `len` x rows (a z plane for y, a y row of planes for z), the sums taken a
  // whole x row at a time, so that memory is read row by row and the loop over x vectorises.
  const std::size_t along = axis == 1 ? nx : nx * dims[1];  // between a slab's rows
  const std::size_t outAlong = axis == 1 ? nx : along;
  const std::size_t slabs = std::size_t(dims[axis == 1 ? 2 : 1]);
  const std::size_t slabStride = axis == 1 ? nx * dims[1] : nx, outSlabStride = axis == 1 ? nx * out : nx;
  detail::parallelChunks(slabs, 1, 0, [&](std::size_t begin, std::size_t end) {
    std::vector<double> rows(std::size_t(len) * nx), sum(nx);
    auto row = [&](int i) { return rows.data() + std::size_t(std::clamp(i, 0, len - 1)) * nx; };
    for (std::size_t slab = begin; slab < end; ++slab) {
      const Src* first = src + slab * slabStride;
      for (int i = 0; i < len; ++i) std::copy_n(first + std::size_t(i) * along, nx, rows.data() + std::size_t(i) * nx);
      for (int k = 0; k < out; ++k) {
        const int i = k * step;
        const double* c = row(i);
        for (std::size_t x = 0; x < nx; ++x) sum[x] = w[0] * c[x];
        for (int r = 1; r <= radius; ++r) {
          const double *lo = row(i - r), *hi = row(i + r);
          const double wr = w[r];
          for (std::size_t x = 0; x < nx; ++x) sum[x] += wr * (lo[x] + hi[x]);
        }
        float* to = dst + slab * outSlabStride + std::size_t(k) * outAlong;
        for (std::size_t x = 0; x < nx; ++x) to[x] = float(sum[x]);
      }
    }
  });
}

}  // namespace

std::shared_ptr<SampledScalVolData> SampledScalVolData::blurred(double sigma, std::array<int, 3> step) const {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw InvalidArgument("SampledScalVolData::blurred: sigma must be finite and positive, got " + std::to_string(sigma));
  }
  return blurred(Vec3(sigma), step);
}

std::shared_ptr<SampledScalVolData> SampledScalVolData::blurred(const Vec3& sigmas, std::array<int, 3> step) const {
  for (int a = 0; a < 3; ++a) {
    if (!(sigmas[a] > 0.0) || !std::isfinite(sigmas[a])) {
      throw InvalidArgument("SampledScalVolData::blurred: sigma along axis " + std::to_string(a) +
                            " must be finite and positive, got " + std::to_string(sigmas[a]));
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (step[a] < 1 || step[a] > std::max(grid_.size[a] - 1, 1)) {
      throw InvalidArgument("SampledScalVolData::blurred: step " + std::to_string(step[a]) + " along axis " +
                            std::to_string(a) + " must lie in [1, " + std::to_string(std::max(grid_.size[a] - 1, 1)) +
                            "] (the grid has " + std::to_string(grid_.size[a]) + " samples along it)");
    }
  }
  // One axis after the other. A pass that keeps every sample along its axis works in place on
  // the last pass's result; one that keeps every step-th writes a smaller one.
  Grid coarse = grid_;
  std::vector<float> a;  // the last pass's result
  std::array<int, 3> dims = grid_.size;
  for (int axis = 0; axis < 3; ++axis) {
    // One index step along this axis is spacing times its direction's length in world space.
    const double h = grid_.spacing[axis] * glm::length(grid_.direction[axis]);
    const double s = sigmas[axis] / h;
    const int radius = int(std::min(std::ceil(3.0 * s), double(dims[axis] - 1)));
    std::vector<double> w(std::size_t(radius) + 1);
    double total = 0.0;
    for (int r = 0; r <= radius; ++r) {
      w[r] = r == 0 ? 1.0 : std::exp(-0.5 * r * r / (s * s));  // (s * s may underflow)
      total += r == 0 ? w[r] : 2.0 * w[r];
    }
    for (double& x : w) x /= total;
    // Samples at 0, step, ... up to the first at or beyond the last one.
    const int out = (dims[axis] - 1 + step[axis] - 1) / step[axis] + 1;
    if (step[axis] == 1 && !a.empty()) {
      blurAxis(a.data(), dims, axis, 1, out, w, a.data());
    } else {
      std::array<int, 3> to = dims;
      to[axis] = out;
      const std::size_t count = std::size_t(to[0]) * std::size_t(to[1]) * std::size_t(to[2]);
      std::vector<float> b(count);
      if (a.empty()) {  // the first pass reads the samples as stored
        withSamples(view_, [&](const auto* src) { blurAxis(src, dims, axis, step[axis], out, w, b.data()); });
      } else {
        blurAxis(a.data(), dims, axis, step[axis], out, w, b.data());
      }
      a = std::move(b);
      dims = to;
    }
    coarse.size[axis] = out;
    coarse.spacing[axis] *= step[axis];
  }
  char scale[160];
  int used = sigmas.x == sigmas.y && sigmas.y == sigmas.z
                 ? std::snprintf(scale, sizeof scale, "%.6g", sigmas.x)
                 : std::snprintf(scale, sizeof scale, "%.6g x %.6g x %.6g", sigmas.x, sigmas.y, sigmas.z);
  if (step != std::array<int, 3>{1, 1, 1}) {
    std::snprintf(scale + used, sizeof scale - std::size_t(used), ", every %d x %d x %d samples", step[0], step[1], step[2]);
  }
  return std::make_shared<SampledScalVolData>(coarse, std::move(a), name_ + " blurred by " + scale);
}

Vec3 SampledScalVolData::centralDifferenceGradient(const Vec3& world) const {
  int b[3];
  double t[3];
  locateCell(grid_, indexOf(world), b, t);
  Vec3 g(0.0);
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) {
        const int x = b[0] + i, y = b[1] + j, z = b[2] + k;
        const double wgt = (i ? t[0] : 1 - t[0]) * (j ? t[1] : 1 - t[1]) * (k ? t[2] : 1 - t[2]);
        const Vec3 cd(sample(x + 1, y, z) - sample(x - 1, y, z),
                      sample(x, y + 1, z) - sample(x, y - 1, z),
                      sample(x, y, z + 1) - sample(x, y, z - 1));
        g += wgt * cd;
      }
    }
  }
  return aligned_ ? g / (2.0 * grid_.spacing) : worldGradient(0.5 * g);
}

Vec3 SampledScalVolData::worldGradient(const Vec3& g) const { return glm::transpose(toIndex_) * g; }

const std::vector<std::pair<float, float>>& SampledScalVolData::blockRanges(Kernel kernel, int blockSize) const {
  if (blockSize < 1) throw InvalidArgument("ScalVolData::blockRanges: blockSize must be at least 1");
  const SampleView c = coefficients(kernel);
  const bool prefiltered = kernel == Kernel::BSplineInterpolating;
  const int reach = kernelRadius(kernel) - 1;
  // One table per (coefficient array, reach, block size): trilinear and Catmull-Rom read the
  // samples (reach 0 and 1), the interpolating B-spline its prefiltered coefficients.
  const int which = (prefiltered ? 2 : 0) + reach;
  std::lock_guard<std::mutex> lock(rangesMutex_);
  auto& slot = ranges_[{which, blockSize}];
  if (slot) return *slot;
  const Grid& g = grid_;
  const int B = blockSize;
  int n[3];
  for (int a = 0; a < 3; ++a) n[a] = (g.size[a] - 2) / B + 1;
  auto table = std::make_unique<std::vector<std::pair<float, float>>>(std::size_t(n[0]) * n[1] * n[2]);
  // Slabs of blocks in parallel: each writes its own entries.
  detail::parallelChunks(std::size_t(n[2]), 1, 0, [&](std::size_t zBegin, std::size_t zEnd) {
    for (int bz = int(zBegin); bz < int(zEnd); ++bz) {
      for (int by = 0; by < n[1]; ++by) {
        for (int bx = 0; bx < n[0]; ++bx) {
          const int b[3] = {bx, by, bz};
          // The interpolating spline reads one extended coefficient beyond each border.
          const int beyond = prefiltered ? 1 : 0;
          int lo[3], hi[3];
          bool border = false;
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::max(-beyond, b[a] * B - reach);
            hi[a] = std::min(g.size[a] - 1 + beyond, std::min((b[a] + 1) * B, g.size[a] - 1) + reach);
            border = border || lo[a] < 0 || hi[a] > g.size[a] - 1;
          }
          float mn = std::numeric_limits<float>::infinity(), mx = -mn;
          for (int k = lo[2]; k <= hi[2]; ++k) {
            for (int j = lo[1]; j <= hi[1]; ++j) {
              if (border) {
                for (int i = lo[0]; i <= hi[0]; ++i) {
                  const double e = extendedCoefficient(prefiltered_, g, i, j, k);
                  // Rounded outwards to float, so that the range still encloses the spline.
                  mn = std::min(mn, std::nextafter(float(e), -std::numeric_limits<float>::infinity()));
                  mx = std::max(mx, std::nextafter(float(e), std::numeric_limits<float>::infinity()));
                }
                continue;
              }
              withSamples(c, [&](const auto* coefficient) {
                const auto* row = coefficient + g.index(0, j, k);
                for (int i = lo[0]; i <= hi[0]; ++i) {
                  mn = std::min(mn, float(row[i]));
                  mx = std::max(mx, float(row[i]));
                }
              });
            }
          }
          (*table)[(std::size_t(bz) * n[1] + by) * n[0] + bx] = {mn, mx};
        }
      }
    }
  });
  slot = std::move(table);
  return *slot;
}

// --- the kernels' sums, shared with SparseScalVolData ------------------------------------

namespace detail {

std::uint64_t nextVolumeId() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

namespace {

// Separable accumulation: along x, then y, then z (10 sums for value, gradient and Hessian; the
// first 4 of them, in the same order, without the Hessian).
template <bool Hessian>
IndexSample kernelSums(const double* n, Kernel kernel, const double (&frac)[3]) {
  double w[3][4], d[3][4], dd[3][4];
  for (int a = 0; a < 3; ++a) {
    valueWeights(kernel, frac[a], w[a]);
    derivativeWeights(kernel, frac[a], d[a], dd[a]);
  }
  const int r = kernelRadius(kernel);
  const int lo = 2 - r, hi = 2 + r;
  IndexSample s{};
  for (int kk = lo; kk < hi; ++kk) {
    double yv = 0, ydx = 0, ydy = 0, yddx = 0, ydxdy = 0, yddy = 0;
    for (int jj = lo; jj < hi; ++jj) {
      double xv = 0, xd = 0, xdd = 0;
      for (int ii = lo; ii < hi; ++ii) {
        const double c = n[16 * kk + 4 * jj + ii];
        xv += w[0][ii] * c;
        xd += d[0][ii] * c;
        if constexpr (Hessian) xdd += dd[0][ii] * c;
      }
      yv += w[1][jj] * xv;
      ydx += w[1][jj] * xd;
      ydy += d[1][jj] * xv;
      if constexpr (Hessian) {
        yddx += w[1][jj] * xdd;
        ydxdy += d[1][jj] * xd;
        yddy += dd[1][jj] * xv;
      }
    }
    s.v += w[2][kk] * yv;
    s.gx += w[2][kk] * ydx;
    s.gy += w[2][kk] * ydy;
    s.gz += d[2][kk] * yv;
    if constexpr (Hessian) {
      s.hxx += w[2][kk] * yddx;
      s.hxy += w[2][kk] * ydxdy;
      s.hyy += w[2][kk] * yddy;
      s.hxz += d[2][kk] * ydx;
      s.hyz += d[2][kk] * ydy;
      s.hzz += dd[2][kk] * yv;
    }
  }
  return s;
}

}  // namespace

IndexSample kernelSample(const double* n, Kernel kernel, const double (&frac)[3]) { return kernelSums<true>(n, kernel, frac); }
IndexSample kernelGradient(const double* n, Kernel kernel, const double (&frac)[3]) { return kernelSums<false>(n, kernel, frac); }

double kernelValue(const double* n, Kernel kernel, const double (&frac)[3]) {
  double w[3][4];
  for (int a = 0; a < 3; ++a) valueWeights(kernel, frac[a], w[a]);
  double v = 0;
  for (int kk = 0; kk < 4; ++kk) {
    double yv = 0;
    for (int jj = 0; jj < 4; ++jj) {
      const double* row = n + 16 * kk + 4 * jj;
      const double xv = ((w[0][0] * row[0] + w[0][1] * row[1]) + w[0][2] * row[2]) + w[0][3] * row[3];
      yv += w[1][jj] * xv;
    }
    v += w[2][kk] * yv;
  }
  return v;
}

FieldSample worldSample(const IndexSample& s, const bool (&inside)[3], const glm::dmat3& toIndex) {
  const double Hm[3][3] = {{s.hxx, s.hxy, s.hxz}, {s.hxy, s.hyy, s.hyz}, {s.hxz, s.hyz, s.hzz}};
  glm::dmat3 Hi(0.0);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) Hi[b][a] = inside[a] && inside[b] ? Hm[a][b] : 0.0;
  }
  FieldSample f;
  f.value = s.v;
  f.gradient = glm::transpose(toIndex) * Vec3(inside[0] ? s.gx : 0.0, inside[1] ? s.gy : 0.0, inside[2] ? s.gz : 0.0);
  const glm::dmat3 Hw = glm::transpose(toIndex) * Hi * toIndex;
  for (int a = 0; a < 3; ++a) f.hessian[a] = Vec3(Hw[0][a], Hw[1][a], Hw[2][a]);  // row a
  return f;
}

}  // namespace detail

}  // namespace smurf
