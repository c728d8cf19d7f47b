#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "smurf/math/dual.h"
#include "smurf/math/interval.h"

namespace smurf {
namespace {

// Every function value at points inside the argument intervals lies in the result.
TEST(Interval, EnclosesSampledValues) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-4.0, 4.0), W(0.0, 2.0), S(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double alo = U(rng), blo = U(rng);
    const Interval a(alo, alo + W(rng)), b(blo, blo + W(rng));
    const double x = a.lo + S(rng) * a.width(), y = b.lo + S(rng) * b.width();
    EXPECT_TRUE((a + b).contains(x + y));
    EXPECT_TRUE((a - b).contains(x - y));
    EXPECT_TRUE((a * b).contains(x * y));
    if (!b.containsZero()) {
      EXPECT_TRUE((a / b).contains(x / y));
    }
    EXPECT_TRUE(sqr(a).contains(x * x));
    EXPECT_TRUE(pow(a, 3).contains(x * x * x));
    EXPECT_TRUE(pow(a, 4).contains(x * x * x * x));
    EXPECT_TRUE(exp(a).contains(std::exp(x)));
    EXPECT_TRUE(sin(a).contains(std::sin(x))) << a.lo << " " << a.hi << " " << x;
    EXPECT_TRUE(cos(a).contains(std::cos(x))) << a.lo << " " << a.hi << " " << x;
    EXPECT_TRUE(abs(a).contains(std::fabs(x)));
    if (x >= 0.0) {
      EXPECT_TRUE(sqrt(a).contains(std::sqrt(x)));
    }
    if (x > 0.0) {
      EXPECT_TRUE(log(a).contains(std::log(x)));
    }
  }
}

TEST(Interval, RoundsOutward) {
  // 0.1 + 0.2 is not 0.3 in double; the interval must hold the exact real sum of the
  // operands (0.1 and 0.2 as doubles), which lies strictly between two doubles.
  const Interval s = Interval(0.1) + Interval(0.2);
  EXPECT_LT(s.lo, 0.1 + 0.2);
  EXPECT_GT(s.hi, 0.1 + 0.2);
  EXPECT_LE(s.width(), 4 * 0x1p-52);
}

TEST(Interval, SquareOfIntervalAroundZeroIsTight) {
  const Interval s = sqr(Interval(-1.0, 2.0));
  EXPECT_EQ(s.lo, 0.0);
  EXPECT_GE(s.hi, 4.0);
  EXPECT_LT(s.hi, 4.0 + 1e-14);
  const Interval p = Interval(-1.0, 2.0) * Interval(-1.0, 2.0);  // dependency: [-2, 4]
  EXPECT_LE(p.lo, -2.0);
}

TEST(Interval, SinCosExtremes) {
  const Interval c = cos(Interval(-0.1, 0.1));
  EXPECT_EQ(c.hi, 1.0);
  const Interval s = sin(Interval(1.5, 1.7));  // contains pi/2
  EXPECT_EQ(s.hi, 1.0);
  const Interval m = sin(Interval(4.6, 4.8));  // contains 3 pi / 2
  EXPECT_EQ(m.lo, -1.0);
  const Interval w = cos(Interval(0.0, 7.0));
  EXPECT_EQ(w.lo, -1.0);
  EXPECT_EQ(w.hi, 1.0);
}

// sin's extremum search (through cos, shifted by an enclosure of pi/2): an interval around a
// maximum or a minimum, however narrow and however far out, reaches 1 or -1; one between them
// does not.
TEST(Interval, SinFindsEveryExtremum) {
  const double pi = std::numbers::pi;
  for (int k = -1000; k <= 1000; k += 7) {
    for (double eps : {1e-3, 1e-9, 1e-13}) {
      const double top = pi / 2 + 2 * pi * k, bottom = -pi / 2 + 2 * pi * k;
      const double w = eps * std::max(1.0, std::fabs(top));
      EXPECT_EQ(sin(Interval(top - w, top + w)).hi, 1.0) << k << " " << eps;
      EXPECT_EQ(sin(Interval(bottom - w, bottom + w)).lo, -1.0) << k << " " << eps;
      const Interval between = sin(Interval(2 * pi * k - 0.5, 2 * pi * k + 0.5));
      EXPECT_LT(between.hi, 0.48);
      EXPECT_GT(between.lo, -0.48);
    }
  }
  // The double nearest pi/2 lies below it: an interval starting there holds the maximum.
  EXPECT_EQ(sin(Interval(pi / 2, 1.7)).hi, 1.0);
}

TEST(Interval, DivisionByIntervalWithZeroIsWhole) {
  const Interval q = Interval(1.0, 2.0) / Interval(-1.0, 1.0);
  EXPECT_TRUE(std::isinf(q.lo) && std::isinf(q.hi));
}

TEST(Dual, DerivativeOfComposite) {
  // f(t) = sin(t^2) / (1 + t): f' = 2t cos(t^2)/(1+t) - sin(t^2)/(1+t)^2
  for (double t : {-0.5, 0.3, 1.7, 2.9}) {
    const Dual<double> x(t, 1.0);
    const Dual<double> f = sin(sqr(x)) / (1.0 + x);
    const double expect = 2 * t * std::cos(t * t) / (1 + t) - std::sin(t * t) / ((1 + t) * (1 + t));
    EXPECT_NEAR(f.v, std::sin(t * t) / (1 + t), 1e-15);
    EXPECT_NEAR(f.d, expect, 1e-14);
  }
}

TEST(Dual, IntervalDerivativeEnclosesPointDerivatives) {
  // F(t) = t^3 - 2t on [0.5, 1.5]: F' = 3t^2 - 2 in [-1.25, 4.75].
  const Dual<Interval> x(Interval(0.5, 1.5), Interval(1.0));
  const Dual<Interval> F = pow(x, 3) - 2.0 * x;
  for (double t = 0.5; t <= 1.5; t += 0.01) {
    EXPECT_TRUE(F.d.contains(3 * t * t - 2));
    EXPECT_TRUE(F.v.contains(t * t * t - 2 * t));
  }
}

}  // namespace
}  // namespace smurf
