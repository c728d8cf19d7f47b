// The jet's height fits and their fast paths (see height_fit.h).

#include "height_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "smurf/core/error.h"

namespace smurf::detail {

namespace {

// Four doubles as one value (a GCC vector, detail::Lanes): the moment sums run over four
// points at once. The baseline and the AVX2 build of the fit below use the same four lanes
// in the same order and neither contracts to FMA, so they give bit-for-bit the same results.

// The moment sums of the normal equations: sum x^a y^b for 2 <= a + b <= 2 degree (into
// moment[a][b], row stride 2 degree + 1) and sum z x^a y^b for 1 <= a + b <= degree (into
// rz[a][b], row stride degree + 1), over points given as columns x, y, z padded with zeros
// to a multiple of kLanes (a zero point adds nothing to these sums; the entries of lower
// order are not written). Every Gram entry is such a moment (42 for degree 4, against 105
// products).
template <int degree>
[[gnu::always_inline]] inline void momentSums(const double* xs, const double* ys, const double* zs,
                                              int count, double* moment, double* rz) {
  constexpr int top = 2 * degree;
  constexpr int nm = (top + 1) * (top + 2) / 2 - 3, nr = fitColumns(degree);
  Lanes acc[nm + nr];
  for (Lanes& a : acc) a = Lanes{};
  for (int i = 0; i < count; i += kLanes) {
    Lanes x, y, z;
    std::memcpy(&x, xs + i, sizeof x);
    std::memcpy(&y, ys + i, sizeof y);
    std::memcpy(&z, zs + i, sizeof z);
    Lanes xp[top + 1], yp[top + 1];
    xp[0] = yp[0] = Lanes{} + 1.0;
#pragma GCC unroll 16
    for (int k = 1; k <= top; ++k) {
      xp[k] = xp[k - 1] * x;
      yp[k] = yp[k - 1] * y;
    }
    // Unrolled completely (GCC leaves the triangular loops rolled otherwise, and the
    // accumulators then live in memory behind computed indices: three times slower).
    int m = 0;
#pragma GCC unroll 16
    for (int a = 0; a <= top; ++a) {
#pragma GCC unroll 16
      for (int b = a < 2 ? 2 - a : 0; a + b <= top; ++b) acc[m++] += xp[a] * yp[b];
    }
#pragma GCC unroll 16
    for (int a = 0; a <= degree; ++a) {
      const Lanes zx = z * xp[a];
#pragma GCC unroll 16
      for (int b = a < 1 ? 1 : 0; a + b <= degree; ++b) acc[m++] += zx * yp[b];
    }
  }
  auto total = [](const Lanes& v) {
    double t[kLanes];
    std::memcpy(t, &v, sizeof t);
    for (int width = kLanes / 2; width >= 1; width /= 2) {
      for (int i = 0; i < width; ++i) t[i] = t[2 * i] + t[2 * i + 1];
    }
    return t[0];
  };
  int m = 0;
  for (int a = 0; a <= top; ++a) {
    for (int b = a < 2 ? 2 - a : 0; a + b <= top; ++b) moment[a * (top + 1) + b] = total(acc[m++]);
  }
  for (int a = 0; a <= degree; ++a) {
    for (int b = a < 1 ? 1 : 0; a + b <= degree; ++b) rz[a * (degree + 1) + b] = total(acc[m++]);
  }
}

// The normal equations of heightFit (below): `gram` (cols x cols, upper triangle written),
// `r`, and the length unit h; `columns` is scratch for 3 * (count rounded up to kLanes) doubles.
template <int degree>
[[gnu::always_inline]] inline void heightGram(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2,
                                              const Vec3& n, double* columns, double* gram, double* r, double& h) {
  constexpr int cols = fitColumns(degree);
  // The points in the frame as zero-padded columns, then scaled (the same two roundings as
  // scaling each dot product at once).
  const int padded = (count + kLanes - 1) / kLanes * kLanes;
  double* xs = columns;
  double* ys = xs + padded;
  double* zs = ys + padded;
  double squares = 0.0;
  for (int i = 0; i < count; ++i) {
    const Vec3 d = q[i];
    squares += glm::dot(d, d);
    xs[i] = glm::dot(d, e1);
    ys[i] = glm::dot(d, e2);
    zs[i] = glm::dot(d, n);
  }
  h = count == 0 || !(squares > 0.0) ? 1.0 : std::sqrt(squares / double(count));
  const double inverseH = 1.0 / h;
  for (int i = 0; i < count; ++i) {
    xs[i] *= inverseH;
    ys[i] *= inverseH;
    zs[i] *= inverseH;
  }
  for (int i = count; i < padded; ++i) xs[i] = ys[i] = zs[i] = 0.0;
  constexpr int top = 2 * degree;
  double moment[(top + 1) * (top + 1)], rz[(degree + 1) * (degree + 1)];
  momentSums<degree>(xs, ys, zs, padded, moment, rz);
  // Monomials x^(d-j) y^j by degree d, the highest degree first: the curvature needs only
  // the coefficients of degrees 1 and 2, and as the last unknowns they are the first (and
  // the only ones) the back substitution has to find.
  int px[cols], py[cols], c = 0;
  for (int deg = degree; deg >= 1; --deg) {
    for (int j = 0; j <= deg; ++j, ++c) {
      px[c] = deg - j;
      py[c] = j;
    }
  }
  for (int i = 0; i < cols; ++i) {
    r[i] = rz[px[i] * (degree + 1) + py[i]];
    for (int j = i; j < cols; ++j) gram[i * cols + j] = moment[(px[i] + px[j]) * (top + 1) + py[i] + py[j]];
  }
}

// The least-squares height field of degree `degree` over the frame (e1, e2, n) through the
// origin, of the `count` neighbours (lengths scaled by 1 / h, h their root mean square
// distance, as typicalLength): its coefficients of x^2, xy, y^2, x and y into `coef` (scaled
// units) and h; false when the fit is ill-conditioned.
template <int degree>
[[gnu::always_inline]] inline bool heightFitOf(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2,
                                             const Vec3& n, double* columns, double* coef, double& h) {
  constexpr int cols = fitColumns(degree);
  double gram[cols * cols], r[cols];
  heightGram<degree>(q, count, e1, e2, n, columns, gram, r, h);
  if (!detail::solveNormalEquations<cols>(gram, r, kFitRcond, 5)) return false;
  std::copy(r + cols - 5, r + cols, coef);
  return true;
}

[[gnu::always_inline]] inline void jetGramLaneOf(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2,
                                               const Vec3& n, double* columns, JetLanes& lanes, int lane,
                                               double& h) {
  constexpr int cols = kJetColumns;
  double gram[cols * cols], r[cols];
  heightGram<4>(q, count, e1, e2, n, columns, gram, r, h);
  for (int i = 0; i < cols; ++i) {
    lanes.R[i][lane] = r[i];
    for (int j = i; j < cols; ++j) lanes.G[i * cols + j][lane] = gram[i * cols + j];
  }
}
[[gnu::always_inline]] inline void jetSolveLanesOf(JetLanes& lanes) {
  detail::solveNormalEquations<kJetColumns, 1, Lanes>(lanes.G, lanes.R, kFitRcond, 5, &lanes.ok);
}

template <int degree>
bool heightFitBaseline(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
                       double* columns, double* coef, double& h) {
  return heightFitOf<degree>(q, count, e1, e2, n, columns, coef, h);
}
void jetGramLaneBaseline(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
                         double* columns, JetLanes& lanes, int lane, double& h) {
  jetGramLaneOf(q, count, e1, e2, n, columns, lanes, lane, h);
}
void jetSolveLanesBaseline(JetLanes& lanes) { jetSolveLanesOf(lanes); }
#if defined(__GNUC__) && defined(__x86_64__)
#define SMURF_HEIGHT_FIT_AVX2 1
// Whether the AVX2 build runs: the processor has AVX2 and the environment variable
// SMURF_BASELINE_CPU is unset, empty or "0" (set, it checks that both builds agree).
bool useAvx2() {
  static const bool use = [] {
    const char* baseline = std::getenv("SMURF_BASELINE_CPU");
    return __builtin_cpu_supports("avx2") && !(baseline && *baseline && std::string_view(baseline) != "0");
  }();
  return use;
}
template <int degree>
[[gnu::target("avx2")]] bool heightFitAvx2(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2,
                                            const Vec3& n, double* columns, double* coef, double& h) {
  return heightFitOf<degree>(q, count, e1, e2, n, columns, coef, h);
}
[[gnu::target("avx2")]] void jetGramLaneAvx2(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2,
                                              const Vec3& n, double* columns, JetLanes& lanes, int lane,
                                              double& h) {
  jetGramLaneOf(q, count, e1, e2, n, columns, lanes, lane, h);
}
[[gnu::target("avx2")]] void jetSolveLanesAvx2(JetLanes& lanes) { jetSolveLanesOf(lanes); }
#endif


}  // namespace

bool heightFit(int degree, const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
               std::vector<double>& columns, double* coef, double& h) {
  columns.resize(3 * std::size_t((count + kLanes - 1) / kLanes * kLanes));
  double* c = columns.data();
#ifdef SMURF_HEIGHT_FIT_AVX2
  if (useAvx2()) {
    switch (degree) {
      case 2: return heightFitAvx2<2>(q, count, e1, e2, n, c, coef, h);
      case 3: return heightFitAvx2<3>(q, count, e1, e2, n, c, coef, h);
      case 4: return heightFitAvx2<4>(q, count, e1, e2, n, c, coef, h);
    }
  }
#endif
  switch (degree) {
    case 2: return heightFitBaseline<2>(q, count, e1, e2, n, c, coef, h);
    case 3: return heightFitBaseline<3>(q, count, e1, e2, n, c, coef, h);
    case 4: return heightFitBaseline<4>(q, count, e1, e2, n, c, coef, h);
  }
  throw InvalidArgument("heightFit: degree must be 2, 3 or 4");
}

void jetGramLane(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
                 std::vector<double>& columns, JetLanes& lanes, int lane, double& h) {
  columns.resize(3 * std::size_t((count + kLanes - 1) / kLanes * kLanes));
#ifdef SMURF_HEIGHT_FIT_AVX2
  if (useAvx2()) return jetGramLaneAvx2(q, count, e1, e2, n, columns.data(), lanes, lane, h);
#endif
  jetGramLaneBaseline(q, count, e1, e2, n, columns.data(), lanes, lane, h);
}

void jetSolveLanes(JetLanes& lanes) {
#ifdef SMURF_HEIGHT_FIT_AVX2
  if (useAvx2()) return jetSolveLanesAvx2(lanes);
#endif
  jetSolveLanesBaseline(lanes);
}

bool heightFitReference(int degree, const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
                        double* coef, double& h) {
  if (degree < 2 || degree > 4) throw InvalidArgument("heightFitReference: degree must be 2, 3 or 4");
  const int cols = fitColumns(degree);
  double squares = 0.0;
  for (int i = 0; i < count; ++i) squares += glm::dot(q[i], q[i]);
  h = count == 0 || !(squares > 0.0) ? 1.0 : std::sqrt(squares / double(count));
  // The unknowns in heightFit's order: x^(d-j) y^j by degree d, the highest degree first.
  std::vector<int> px, py;
  for (int deg = degree; deg >= 1; --deg) {
    for (int j = 0; j <= deg; ++j) {
      px.push_back(deg - j);
      py.push_back(j);
    }
  }
  double gram[14 * 14] = {}, r[14] = {};
  std::vector<double> row(static_cast<std::size_t>(cols));
  for (int i = 0; i < count; ++i) {
    const double x = glm::dot(q[i], e1) / h, y = glm::dot(q[i], e2) / h, z = glm::dot(q[i], n) / h;
    for (int c = 0; c < cols; ++c) row[std::size_t(c)] = std::pow(x, px[std::size_t(c)]) * std::pow(y, py[std::size_t(c)]);
    for (int a = 0; a < cols; ++a) {
      r[a] += z * row[std::size_t(a)];
      for (int b = a; b < cols; ++b) gram[a * cols + b] += row[std::size_t(a)] * row[std::size_t(b)];
    }
  }
  bool solved = false;
  switch (degree) {
    case 2: solved = solveNormalEquations<fitColumns(2)>(gram, r, kFitRcond, 5); break;
    case 3: solved = solveNormalEquations<fitColumns(3)>(gram, r, kFitRcond, 5); break;
    case 4: solved = solveNormalEquations<fitColumns(4)>(gram, r, kFitRcond, 5); break;
  }
  if (!solved) return false;
  std::copy(r + cols - 5, r + cols, coef);
  return true;
}

}  // namespace smurf::detail
