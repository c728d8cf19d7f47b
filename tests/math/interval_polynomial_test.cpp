// IntervalPolynomial: a template callable evaluated on a line gives its restriction as a
// polynomial whose coefficient intervals enclose the exact ones; anything that is not a
// polynomial (of degree <= kMaxDegree) says so.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "smurf/math/functions.h"
#include "smurf/math/interval_polynomial.h"

namespace smurf {
namespace {

using P = IntervalPolynomial;

// The line x(s) = x0 + s d through three coordinates.
Vec3T<P> line(const double x0[3], const double d[3]) {
  return {P::linear(x0[0], d[0]), P::linear(x0[1], d[1]), P::linear(x0[2], d[2])};
}

// A polynomial of degree 6 with every kind of term, written as users write callables.
template <class T>
T sextic(const Vec3T<T>& p) {
  return 3.0 * sqr(p.x) * p.y - pow(p.z, 3) + 2.0 * p.x * p.y * p.z - 0.7 +
         sqr(sqr(p.x) + sqr(p.y) - p.z) * p.x * p.y / 4.0 - (p.x - 1.5) * 0.25;
}

long double horner(const std::array<long double, P::kMaxDegree + 1>& c, int n, long double s) {
  long double r = c[n];
  for (int k = n - 1; k >= 0; --k) r = r * s + c[k];
  return r;
}

TEST(IntervalPolynomial, CoefficientsOfASquareAreExactlyEnclosed) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  for (int i = 0; i < 2000; ++i) {
    const double x0 = U(rng), d = U(rng);
    const P q = sqr(P::linear(x0, d)) - 1.0;
    ASSERT_TRUE(q.polynomial);
    ASSERT_EQ(q.degree, 2);
    const long double X = x0, D = d;
    // The exact real coefficients lie inside (checked in long double, 11 more bits).
    EXPECT_LE(q.c[0].lo, X * X - 1.0L);
    EXPECT_GE(q.c[0].hi, X * X - 1.0L);
    EXPECT_LE(q.c[1].lo, 2.0L * X * D);
    EXPECT_GE(q.c[1].hi, 2.0L * X * D);
    EXPECT_LE(q.c[2].lo, D * D);
    EXPECT_GE(q.c[2].hi, D * D);
  }
}

TEST(IntervalPolynomial, EnclosesTheFunctionOnTheLineAndStaysTight) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-2.0, 2.0), S(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double x0[3] = {U(rng), U(rng), U(rng)}, d[3] = {U(rng), U(rng), U(rng)};
    const P q = sextic(line(x0, d));
    ASSERT_TRUE(q.polynomial);
    ASSERT_EQ(q.degree, 6);
    std::array<long double, P::kMaxDegree + 1> lo{}, hi{}, mid{};
    double width = 0.0, size = 0.0;
    long double terms = 1.0L;  // a bound on the size of Horner's terms, for its rounding
    for (int k = 0; k <= q.degree; ++k) {
      terms += std::fabs(static_cast<long double>(q.c[k].mid()));
      lo[k] = q.c[k].lo;
      hi[k] = q.c[k].hi;
      mid[k] = 0.5L * (lo[k] + hi[k]);
      width = std::max(width, q.c[k].width());
      size = std::max(size, std::fabs(q.c[k].mid()));
    }
    // Tight: the coefficients are known to a few hundred ulps of their size.
    EXPECT_LT(width, 1e-13 * size) << "line " << i;
    for (int j = 0; j < 5; ++j) {
      const long double s = S(rng);
      const Vec3T<long double> x{x0[0] + s * d[0], x0[1] + s * d[1], x0[2] + s * d[2]};
      const long double f = 3.0L * x.x * x.x * x.y - x.z * x.z * x.z + 2.0L * x.x * x.y * x.z -
                            0.7L +
                            (x.x * x.x + x.y * x.y - x.z) * (x.x * x.x + x.y * x.y - x.z) * x.x *
                                x.y / 4.0L -
                            (x.x - 1.5L) * 0.25L;
      // On s in [0, 1] the polynomial's value with interval coefficients lies between the
      // sums of the lower and upper coefficients' terms (s^k >= 0); the exact value is the
      // sum with the exact coefficients; so lo <= f <= hi up to long double rounding.
      const long double slack = 1e-17L * terms;
      EXPECT_LE(horner(lo, q.degree, s), f + slack) << "line " << i << " s " << double(s);
      EXPECT_GE(horner(hi, q.degree, s), f - slack) << "line " << i << " s " << double(s);
      EXPECT_NEAR(static_cast<double>(horner(mid, q.degree, s)), static_cast<double>(f),
                  1e-12 * (1.0 + std::fabs(static_cast<double>(f))));
    }
  }
}

TEST(IntervalPolynomial, DegreeIsStructural) {
  const double x0[3] = {0.5, -1.0, 2.0}, d[3] = {0.0, 0.0, 0.0};  // a point: still structural
  EXPECT_EQ((line(x0, d).z + 0.0 * line(x0, d).x).degree, 1);
  EXPECT_EQ(sextic(line(x0, d)).degree, 6);
  EXPECT_EQ(pow(line(x0, d).x, 8).degree, 8);
  EXPECT_EQ(P(2.5).degree, 0);
  EXPECT_TRUE(pow(line(x0, d).x, 8).polynomial);
}

TEST(IntervalPolynomial, WhatIsNotAPolynomialSaysSo) {
  const double x0[3] = {0.5, 1.0, 2.0}, d[3] = {1.0, 0.5, 0.25};
  const Vec3T<P> p = line(x0, d);
  EXPECT_FALSE(sqrt(p.x).polynomial);
  EXPECT_FALSE(exp(p.x).polynomial);
  EXPECT_FALSE(log(p.x).polynomial);
  EXPECT_FALSE(sin(p.x).polynomial);
  EXPECT_FALSE(cos(p.x).polynomial);
  EXPECT_FALSE(abs(p.x).polynomial);
  EXPECT_FALSE(min(p.x, p.y).polynomial);
  EXPECT_FALSE(max(p.x, p.y).polynomial);
  EXPECT_FALSE((p.x / p.y).polynomial);
  EXPECT_FALSE((1.0 / p.y).polynomial);
  EXPECT_FALSE(pow(p.x, P::kMaxDegree + 1).polynomial);          // beyond the degree
  EXPECT_FALSE((pow(p.x, 5) * pow(p.y, 4)).polynomial);
  EXPECT_FALSE((sqr(p.x) + 0.0 * sqrt(p.y)).polynomial);         // the flag propagates
  EXPECT_FALSE((-(sqrt(p.y)) * 2.0 - 1.0).polynomial);
  // Functions of constants are constants.
  const P two = sqrt(P(4.0));
  ASSERT_TRUE(two.polynomial);
  EXPECT_TRUE(two.c[0].contains(2.0));
  const P q = p.x * two / P(8.0) + cos(P(0.0)) + abs(P(-1.0)) + min(P(1.0), P(2.0));
  ASSERT_TRUE(q.polynomial);
  EXPECT_EQ(q.degree, 1);
  EXPECT_TRUE(q.c[0].contains(0.5 * 2.0 / 8.0 + 3.0));
  EXPECT_TRUE(q.c[1].contains(0.25));
}

}  // namespace
}  // namespace smurf
