// Vector fields (see vect_vol_data.h).

#include "smurf/volume/vect_vol_data.h"

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <span>

#include "../core/atomic_write.h"
#include "smurf/core/error.h"
#include "vtk_array.h"

namespace smurf {

namespace {

// floor(g) clamped to [lo, hi], NaN giving lo (casting NaN, or a value beyond int's range, to
// int is undefined: a degenerate grid gives both).
int clampedFloor(double g, int lo, int hi) {
  if (!(g >= double(lo))) return lo;
  if (g >= double(hi)) return hi;
  return int(std::floor(g));
}

// The cell of grid coordinate g along an axis of n points.
int clampedCell(double g, int n) { return clampedFloor(g, 0, n - 2); }

}  // namespace

VectVolData::~VectVolData() = default;
SampledVectVolData::~SampledVectVolData() = default;
AnalyticVectVolData::~AnalyticVectVolData() = default;

SampledVectVolData::SampledVectVolData(const Grid& grid, std::vector<float> samples, std::string name)
    : VectVolData(std::move(name)), grid_(grid), samples_(std::move(samples)) {
  grid_.validate("VectVolData '" + name_ + "' grid");
  aligned_ = grid_.axisAligned();
  indexFromWorld_ = grid_.indexFromWorld();
  if (samples_.size() != 3 * grid_.sampleCount()) {
    throw InvalidArgument("VectVolData '" + name_ + "': " + std::to_string(samples_.size()) +
                          " values for a grid of " + std::to_string(grid_.sampleCount()) +
                          " points (need 3 per point)");
  }
  for (std::size_t i = 0; i < samples_.size(); i += 3) {
    const Vec3 v(samples_[i], samples_[i + 1], samples_[i + 2]);
    if (!isFinite(v)) {
      throw InvalidArgument("VectVolData '" + name_ + "': vector " + std::to_string(i / 3) + " is not finite");
    }
    maxSpeed_ = std::max(maxSpeed_, glm::length(v));
  }
  bounds_ = grid_.bounds();
}

// The coarse spatial index of a curvilinear grid: a regular lattice of buckets over its box,
// each listing the cells whose bounding boxes overlap it.
struct SampledVectVolData::Locator {
  Bounds box;
  std::array<int, 3> n{1, 1, 1};
  Vec3 cellSize{1.0};
  std::vector<std::uint32_t> start, cells;  // compressed rows per bucket

  int bucketIndex(const Vec3& x, int a) const {
    return clampedFloor((x[a] - box.lo[a]) / cellSize[a], 0, n[a] - 1);
  }
  std::span<const std::uint32_t> at(const Vec3& x) const {
    const std::size_t b = (std::size_t(bucketIndex(x, 2)) * n[1] + bucketIndex(x, 1)) * n[0] + bucketIndex(x, 0);
    return {cells.data() + start[b], cells.data() + start[b + 1]};
  }
};

namespace {

// The trilinear map of a hexahedral cell from its corners (in (i, j, k) order: bit 0 = i,
// bit 1 = j, bit 2 = k) as a polynomial in the local coordinates f:
// x(f) = a + b fx + c fy + d fz + e fx fy + g fy fz + h fz fx + k fx fy fz.
struct CellMap {
  Vec3 a, b, c, d, e, g, h, k;
  explicit CellMap(const Vec3 (&p)[8])
      : a(p[0]), b(p[1] - p[0]), c(p[2] - p[0]), d(p[4] - p[0]), e((p[3] - p[2]) - (p[1] - p[0])),
        g((p[6] - p[4]) - (p[2] - p[0])), h((p[5] - p[4]) - (p[1] - p[0])),
        k(((p[7] - p[6]) - (p[5] - p[4])) - ((p[3] - p[2]) - (p[1] - p[0]))) {}
  // x(f), and its partial derivatives d/dfx, d/dfy, d/dfz (the columns of its Jacobian).
  Vec3 at(const Vec3& f, Vec3 (&D)[3]) const {
    D[0] = b + f.y * (e + f.z * k) + f.z * h;
    D[1] = c + f.x * (e + f.z * k) + f.z * g;
    D[2] = d + f.y * (g + f.x * k) + f.x * h;
    return a + f.x * D[0] + f.y * (c + f.z * g) + f.z * d;
  }
};
// Solves [c0 c1 c2] u = r (Cramer); false when singular.
bool solve3(const Vec3 (&c)[3], const Vec3& r, Vec3& u) {
  const double det = glm::dot(c[0], glm::cross(c[1], c[2]));
  if (!(std::fabs(det) > 0.0)) return false;
  u = Vec3(glm::dot(r, glm::cross(c[1], c[2])), glm::dot(c[0], glm::cross(r, c[2])), glm::dot(c[0], glm::cross(c[1], r))) / det;
  return true;
}

// The cell this thread located a point in last (walks start there: streamlines are coherent).
thread_local const void* hintOwner = nullptr;
thread_local std::size_t hintCell = 0;

}  // namespace

SampledVectVolData::SampledVectVolData(const std::array<int, 3>& dims, std::vector<Vec3> nodes,
                                       std::vector<float> samples, std::string name)
    : VectVolData(std::move(name)), samples_(std::move(samples)), nodes_(std::move(nodes)) {
  grid_.size = dims;
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 2 || dims[a] > (1 << 20)) throw InvalidArgument("VectVolData '" + name_ + "': each dimension must lie in [2, 2^20]");
  }
  const std::size_t n = grid_.sampleCount();
  if (nodes_.size() != n || samples_.size() != 3 * n) {
    throw InvalidArgument("VectVolData '" + name_ + "': " + std::to_string(nodes_.size()) + " points and " +
                          std::to_string(samples_.size()) + " values for a grid of " + std::to_string(n) + " points");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!isFinite(nodes_[i])) throw InvalidArgument("VectVolData '" + name_ + "': point " + std::to_string(i) + " is not finite");
    const Vec3 v(samples_[3 * i], samples_[3 * i + 1], samples_[3 * i + 2]);
    if (!isFinite(v)) throw InvalidArgument("VectVolData '" + name_ + "': vector " + std::to_string(i) + " is not finite");
    maxSpeed_ = std::max(maxSpeed_, glm::length(v));
    bounds_ = bounds_.merged(Bounds{nodes_[i], nodes_[i]});
  }
  // The spatial index: about two cells per bucket, each cell listed in the buckets its box
  // overlaps.
  auto loc = std::make_shared<Locator>();
  loc->box = bounds_;
  const std::size_t cells = std::size_t(dims[0] - 1) * (dims[1] - 1) * (dims[2] - 1);
  const double perAxis = std::max(1.0, std::cbrt(double(cells) / 2.0));
  const Vec3 ext = bounds_.hi - bounds_.lo;
  const double unit = std::max({ext.x, ext.y, ext.z}) / perAxis;
  for (int a = 0; a < 3; ++a) {
    loc->n[a] = clampedFloor(std::ceil(ext[a] / unit), 1, 1024);  // all nodes in one point: 0 / 0
    loc->cellSize[a] = std::max(ext[a], 1e-300) / loc->n[a];
  }
  const std::size_t buckets = std::size_t(loc->n[0]) * loc->n[1] * loc->n[2];
  std::vector<std::array<int, 6>> range(cells);
  loc->start.assign(buckets + 1, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    Vec3 corner[8];
    cellCorners(c, corner);
    Bounds b;
    for (const Vec3& p : corner) b = b.merged(Bounds{p, p});
    for (int a = 0; a < 3; ++a) {
      range[c][a] = loc->bucketIndex(b.lo, a);
      range[c][3 + a] = loc->bucketIndex(b.hi, a);
    }
    for (int k = range[c][2]; k <= range[c][5]; ++k)
      for (int j = range[c][1]; j <= range[c][4]; ++j)
        for (int i = range[c][0]; i <= range[c][3]; ++i) ++loc->start[(std::size_t(k) * loc->n[1] + j) * loc->n[0] + i + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) loc->start[b + 1] += loc->start[b];
  loc->cells.resize(loc->start[buckets]);
  std::vector<std::uint32_t> fill(loc->start.begin(), loc->start.end() - 1);
  for (std::size_t c = 0; c < cells; ++c) {
    for (int k = range[c][2]; k <= range[c][5]; ++k)
      for (int j = range[c][1]; j <= range[c][4]; ++j)
        for (int i = range[c][0]; i <= range[c][3]; ++i)
          loc->cells[fill[(std::size_t(k) * loc->n[1] + j) * loc->n[0] + i]++] = std::uint32_t(c);
  }
  locator_ = std::move(loc);
}

std::size_t SampledVectVolData::cellIndex(const std::array<int, 3>& c) const {
  return (std::size_t(c[2]) * (grid_.size[1] - 1) + c[1]) * (grid_.size[0] - 1) + c[0];
}

void SampledVectVolData::cellCorners(std::size_t cell, Vec3 (&corner)[8]) const {
  const int ci = grid_.size[0] - 1, cj = grid_.size[1] - 1;
  const int i = int(cell % ci), j = int((cell / ci) % cj), k = int(cell / (std::size_t(ci) * cj));
  for (int c = 0; c < 8; ++c) corner[c] = nodes_[grid_.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))];
}

// The continuous index of x on a regular grid, or nothing outside the grid (an oriented
// grid's box holds more than its samples).
std::optional<Vec3> SampledVectVolData::regularIndex(const Vec3& x) const {
  if (!contains(x)) return std::nullopt;
  if (aligned_) return (x - grid_.origin) / grid_.spacing;
  const Vec3 g = indexFromWorld_ * (x - grid_.origin);
  constexpr double eps = 1e-9;
  for (int a = 0; a < 3; ++a) {
    if (!(g[a] >= -eps && g[a] <= grid_.size[a] - 1 + eps)) return std::nullopt;
  }
  return g;
}

// Newton's method on the trilinear map of `cell` from the guess xi; true when it converged
// (xi may lie outside [0, 1]^3: the point is then in another cell, in that direction).
bool SampledVectVolData::solveInCell(std::size_t cell, const Vec3& x, Vec3& xi) const {
  Vec3 corner[8];
  cellCorners(cell, corner);
  const CellMap map(corner);
  double last = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 30; ++iter) {
    Vec3 d[3], step;
    const Vec3 at = map.at(xi, d);
    if (!solve3(d, x - at, step)) return false;
    // Keep the iteration near the cell: a far guess of a curved cell can diverge.
    const double len = std::max({std::fabs(step.x), std::fabs(step.y), std::fabs(step.z)});
    if (len > 2.0) step *= 2.0 / len;
    xi += step;
    // Done when the step is under 1e-13, or where the steps shrink quadratically (the next
    // about len^3 / last^2) and the next would be under 1e-14.
    if (len < 1e-13 || (len < 1e-6 && len * len * len < 1e-14 * last * last)) return true;
    last = len;
  }
  return false;
}

std::optional<Vec3> SampledVectVolData::locate(const Vec3& x) const {
  if (!isCurvilinear()) return regularIndex(x);
  if (!contains(x)) return std::nullopt;
  const int ci = grid_.size[0] - 1, cj = grid_.size[1] - 1, ck = grid_.size[2] - 1;
  const std::size_t cells = std::size_t(ci) * cj * ck;
  // A cell holds the points whose local coordinates are in [0, 1]^3 up to Newton's precision
  // (the walk's test: so that a point near a face belongs to the cell on its side, whichever
  // cell the walk starts from, as on a regular grid), or up to 1e-9 where no cell is found so
  // (the index's test: points on the grid's boundary, or in a degenerate cell).
  auto insideBy = [](const Vec3& f, double eps) {
    return f.x >= -eps && f.x <= 1 + eps && f.y >= -eps && f.y <= 1 + eps && f.z >= -eps && f.z <= 1 + eps;
  };
  auto result = [&](std::size_t cell, const Vec3& f) {
    hintOwner = this;
    hintCell = cell;
    const int i = int(cell % ci), j = int((cell / ci) % cj), k = int(cell / (std::size_t(ci) * cj));
    return Vec3(i + std::clamp(f.x, 0.0, 1.0), j + std::clamp(f.y, 0.0, 1.0), k + std::clamp(f.z, 0.0, 1.0));
  };
  // Walk from this thread's last cell towards the cell the solution points to (as many cells
  // as its local coordinates say, up to 4 a step, within the grid).
  if (hintOwner == this && hintCell < cells) {
    std::size_t cell = hintCell;
    for (int walk = 0; walk < 12; ++walk) {
      Vec3 f(0.5);
      if (!solveInCell(cell, x, f)) break;
      if (insideBy(f, 1e-12)) return result(cell, f);
      auto stride = [](double fa) { return fa < 0.0 || fa > 1.0 ? int(std::clamp(std::floor(fa), -4.0, 4.0)) : 0; };
      const int i = int(cell % ci) + stride(f.x), j = int((cell / ci) % cj) + stride(f.y),
                k = int(cell / (std::size_t(ci) * cj)) + stride(f.z);
      const int ii = std::clamp(i, 0, ci - 1), jj = std::clamp(j, 0, cj - 1), kk = std::clamp(k, 0, ck - 1);
      const std::size_t next = (std::size_t(kk) * cj + jj) * ci + ii;
      if (next == cell) break;  // beyond the grid's boundary there: maybe outside, ask the index
      cell = next;
    }
  }
  // The index's cells whose box (padded by a millionth) holds x, each tried by Newton's method.
  for (std::uint32_t cell : locator_->at(x)) {
    Vec3 corner[8];
    cellCorners(cell, corner);
    Bounds box;
    for (const Vec3& p : corner) box = box.merged(Bounds{p, p});
    if (!box.padded(1e-6 * box.diagonal()).contains(x)) continue;
    Vec3 f(0.5);
    if (solveInCell(cell, x, f) && insideBy(f, 1e-9)) return result(cell, f);
  }
  return std::nullopt;
}

Vec3 SampledVectVolData::toWorld(const Vec3& index) const {
  if (!isCurvilinear()) return grid_.toWorld(index);
  int c[3];
  Vec3 f;
  for (int a = 0; a < 3; ++a) {
    c[a] = clampedCell(index[a], grid_.size[a]);
    f[a] = std::clamp(index[a] - c[a], 0.0, 1.0);
  }
  Vec3 corner[8], d[3];
  cellCorners(cellIndex({c[0], c[1], c[2]}), corner);
  return CellMap(corner).at(f, d);
}

AnalyticVectVolData::AnalyticVectVolData(VectorFunction f, const Bounds& domain, std::string name)
    : VectVolData(std::move(name)), f_(std::move(f)) {
  bounds_ = domain;
  if (!f_.value) throw InvalidArgument("VectVolData '" + name_ + "': no function");
  if (bounds_.empty() || !isFinite(bounds_.lo) || !isFinite(bounds_.hi)) {
    throw InvalidArgument("VectVolData '" + name_ + "': the domain must be a finite, non-empty box");
  }
  const Vec3 v = f_.value(bounds_.center());
  if (!isFinite(v)) throw InvalidArgument("VectVolData '" + name_ + "': the field is not finite at the domain's centre");
  // The speed scale: the largest |v| at the centre and the corners of the domain.
  maxSpeed_ = glm::length(v);
  for (int k = 0; k < 8; ++k) {
    const Vec3 c((k & 1 ? bounds_.hi : bounds_.lo).x, (k & 2 ? bounds_.hi : bounds_.lo).y, (k & 4 ? bounds_.hi : bounds_.lo).z);
    const Vec3 w = f_.value(c);
    if (isFinite(w)) maxSpeed_ = std::max(maxSpeed_, glm::length(w));
  }
}

std::shared_ptr<AnalyticVectVolData> VectVolData::fromOpaque(std::function<Vec3(const Vec3&)> f,
                                                     const Bounds& domain, std::string name) {
  VectorFunction fn;
  fn.value = std::move(f);
  return std::make_shared<AnalyticVectVolData>(std::move(fn), domain, std::move(name));
}

std::vector<std::string> VectVolData::builtinNames() { return {"abc", "lorenz", "saddle", "screw"}; }

std::shared_ptr<AnalyticVectVolData> VectVolData::builtin(const std::string& name) {
  const double pi = 3.14159265358979323846;
  if (name == "abc") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      const double A = std::sqrt(3.0), B = std::sqrt(2.0), C = 1.0;
      return Vec3T<T>{A * sin(p.z) + C * cos(p.y), B * sin(p.x) + A * cos(p.z), C * sin(p.y) + B * cos(p.x)};
    }, Bounds{Vec3(0.0), Vec3(2 * pi)}, "abc");
  }
  if (name == "lorenz") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      return Vec3T<T>{10.0 * (p.y - p.x), p.x * (28.0 - p.z) - p.y, p.x * p.y - (8.0 / 3.0) * p.z};
    }, Bounds{Vec3(-30, -30, -5), Vec3(30, 30, 60)}, "lorenz");
  }
  if (name == "screw") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      return Vec3T<T>{-p.y, p.x, T(0.2)};
    }, Bounds{Vec3(-2, -2, -1), Vec3(2, 2, 3)}, "screw");
  }
  if (name == "saddle") {
    return analytic([](const auto& p) {
      using T = std::decay_t<decltype(p.x)>;
      return Vec3T<T>{p.x, -p.y, T(0.3)};
    }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 2)}, "saddle");
  }
  std::string list;
  for (const auto& n : builtinNames()) list += (list.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown flow '" + name + "' (known: " + list + ")");
}

bool VectVolData::contains(const Vec3& x) const {
  return x.x >= bounds_.lo.x && x.x <= bounds_.hi.x && x.y >= bounds_.lo.y && x.y <= bounds_.hi.y &&
         x.z >= bounds_.lo.z && x.z <= bounds_.hi.z;
}

std::optional<Vec3> AnalyticVectVolData::value(const Vec3& x) const {
  if (!contains(x)) return std::nullopt;
  const Vec3 v = f_.value(x);
  if (!isFinite(v)) return std::nullopt;
  return v;
}

std::optional<Vec3> SampledVectVolData::value(const Vec3& x) const {
  const auto sampled = sample(x);  // empty outside a curvilinear grid's cells
  if (!sampled) return std::nullopt;
  return sampled->value;
}

std::optional<VectorSample> AnalyticVectVolData::sample(const Vec3& x) const {
  if (!contains(x)) return std::nullopt;
  VectorSample s;
  {
    s.value = f_.value(x);
    if (!isFinite(s.value)) return std::nullopt;
    if (f_.jet) {
      using J = Jet<3, double, 1>;
      const Vec3T<J> r = f_.jet({J::variable(0, x.x), J::variable(1, x.y), J::variable(2, x.z)});
      const J* c[3] = {&r.x, &r.y, &r.z};
      for (int i = 0; i < 3; ++i) s.jacobian[i] = Vec3(c[i]->g[0], c[i]->g[1], c[i]->g[2]);
    } else {
      // Central differences with a step of 1e-6 of the domain's diagonal, kept inside it.
      const double h = 1e-6 * bounds_.diagonal();
      for (int j = 0; j < 3; ++j) {
        Vec3 a = x, b = x;
        a[j] = std::max(bounds_.lo[j], x[j] - h);
        b[j] = std::min(bounds_.hi[j], x[j] + h);
        const Vec3 d = (f_.value(b) - f_.value(a)) / (b[j] - a[j]);
        for (int i = 0; i < 3; ++i) s.jacobian[i][j] = d[i];
      }
    }
    return s;
  }
}

std::optional<VectorSample> SampledVectVolData::sample(const Vec3& x) const {
  if (!contains(x)) return std::nullopt;  // (a curvilinear grid's box; locate() decides)
  // Trilinear in the cell holding x (the last cell for points on the far faces).
  const auto located = locate(x);
  if (!located || !isFinite(*located)) return std::nullopt;  // a degenerate curvilinear cell gives no index
  const Vec3 g = *located;
  const std::array<int, 3> c = cellAt(g);
  return trilinearSample(c, {g.x - c[0], g.y - c[1], g.z - c[2]});
}

// The last cell for points on the far faces.
std::array<int, 3> SampledVectVolData::cellAt(const Vec3& index) const {
  return {clampedCell(index.x, grid_.size[0]), clampedCell(index.y, grid_.size[1]), clampedCell(index.z, grid_.size[2])};
}

std::optional<std::array<int, 3>> VectVolData::cellOf(const Vec3&) const { return std::nullopt; }

std::optional<std::array<int, 3>> SampledVectVolData::cellOf(const Vec3& x) const {
  const auto g = locate(x);
  if (!g || !isFinite(*g)) return std::nullopt;
  return cellAt(*g);
}

std::optional<VectorSample> SampledVectVolData::sampleInCell(const Vec3& x, const std::array<int, 3>& cell) const {
  for (int a = 0; a < 3; ++a) {
    if (!(cell[a] >= 0 && cell[a] <= grid_.size[a] - 2)) return std::nullopt;
  }
  if (isCurvilinear()) {
    // The cell's own trilinear map, inverted at x by Newton's method (which may leave the
    // cell: the map extended beyond its faces). A point beyond a face of the grid's boundary
    // is outside the domain.
    if (!contains(x)) return std::nullopt;
    Vec3 f(0.5);
    if (!solveInCell(cellIndex(cell), x, f)) {
      return std::nullopt;
    }
    constexpr double eps = 1e-9;
    for (int a = 0; a < 3; ++a) {
      if ((f[a] < -eps && cell[a] == 0) || (f[a] > 1.0 + eps && cell[a] == grid_.size[a] - 2)) return std::nullopt;
    }
    return trilinearSample(cell, {f.x, f.y, f.z});
  }
  const auto g = regularIndex(x);
  if (!g) return std::nullopt;
  return trilinearSample(cell, {g->x - cell[0], g->y - cell[1], g->z - cell[2]});
}

// The trilinear reconstruction of cell c at the local coordinates f (inside the cell for f in
// [0, 1]^3, extended beyond it otherwise), with its Jacobian in world space.
std::optional<VectorSample> SampledVectVolData::trilinearSample(const std::array<int, 3>& c, const std::array<double, 3>& f) const {
  VectorSample s;
  auto at = [&](int i, int j, int k) {
    const std::size_t n = 3 * grid_.index(c[0] + i, c[1] + j, c[2] + k);
    return Vec3(samples_[n], samples_[n + 1], samples_[n + 2]);
  };
  const Vec3 v000 = at(0, 0, 0), v100 = at(1, 0, 0), v010 = at(0, 1, 0), v110 = at(1, 1, 0);
  const Vec3 v001 = at(0, 0, 1), v101 = at(1, 0, 1), v011 = at(0, 1, 1), v111 = at(1, 1, 1);
  // Along x, then y, then z; the derivatives from the same bilinear pieces.
  const Vec3 x00 = v000 + f[0] * (v100 - v000), x10 = v010 + f[0] * (v110 - v010);
  const Vec3 x01 = v001 + f[0] * (v101 - v001), x11 = v011 + f[0] * (v111 - v011);
  const Vec3 y0 = x00 + f[1] * (x10 - x00), y1 = x01 + f[1] * (x11 - x01);
  s.value = y0 + f[2] * (y1 - y0);
  const Vec3 dx0 = (v100 - v000) + f[1] * ((v110 - v010) - (v100 - v000));
  const Vec3 dx1 = (v101 - v001) + f[1] * ((v111 - v011) - (v101 - v001));
  Vec3 dx = dx0 + f[2] * (dx1 - dx0);  // derivatives in computational space
  Vec3 dy = (x10 - x00) + f[2] * ((x11 - x01) - (x10 - x00));
  Vec3 dz = y1 - y0;
  if (isCurvilinear()) {
    // Chain rule: dv/dx = dv/dxi (dx/dxi)^-1, the cell's Jacobian at the point.
    Vec3 corner[8], d[3];
    cellCorners(cellIndex(c), corner);
    CellMap(corner).at(Vec3(f[0], f[1], f[2]), d);
    // Rows of the inverse Jacobian: the dual basis of the columns d.
    const double det = glm::dot(d[0], glm::cross(d[1], d[2]));
    if (!(std::fabs(det) > 0.0)) return std::nullopt;
    const Vec3 r0 = glm::cross(d[1], d[2]) / det, r1 = glm::cross(d[2], d[0]) / det, r2 = glm::cross(d[0], d[1]) / det;
    for (int i = 0; i < 3; ++i) s.jacobian[i] = dx[i] * r0 + dy[i] * r1 + dz[i] * r2;
    return s;
  }
  if (!aligned_) {  // index-space rows through the world-to-index matrix M: M^T g
    const glm::dmat3 mt = glm::transpose(indexFromWorld_);
    for (int i = 0; i < 3; ++i) s.jacobian[i] = mt * Vec3(dx[i], dy[i], dz[i]);
    return s;
  }
  dx /= grid_.spacing.x;
  dy /= grid_.spacing.y;
  dz /= grid_.spacing.z;
  for (int i = 0; i < 3; ++i) s.jacobian[i] = Vec3(dx[i], dy[i], dz[i]);
  return s;
}

}  // namespace smurf
