#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "smurf/math/jet.h"

namespace smurf {
namespace {

using J = Jet<3>;

TEST(Jet, GradientAndHessianOfAPolynomialAreExact) {
  // f = x^2 y + y z^3 - 3 x z
  const double x = 0.7, y = -1.3, z = 2.1;
  const J X = J::variable(0, x), Y = J::variable(1, y), Z = J::variable(2, z);
  const J f = sqr(X) * Y + Y * pow(Z, 3) - 3.0 * X * Z;
  EXPECT_DOUBLE_EQ(f.v, x * x * y + y * z * z * z - 3 * x * z);
  EXPECT_DOUBLE_EQ(f.g[0], 2 * x * y - 3 * z);
  EXPECT_DOUBLE_EQ(f.g[1], x * x + z * z * z);
  EXPECT_DOUBLE_EQ(f.g[2], 3 * y * z * z - 3 * x);
  EXPECT_DOUBLE_EQ(f.hessian(0, 0), 2 * y);
  EXPECT_DOUBLE_EQ(f.hessian(0, 1), 2 * x);
  EXPECT_DOUBLE_EQ(f.hessian(1, 0), 2 * x);
  EXPECT_DOUBLE_EQ(f.hessian(0, 2), -3.0);
  EXPECT_DOUBLE_EQ(f.hessian(1, 1), 0.0);
  EXPECT_DOUBLE_EQ(f.hessian(1, 2), 3 * z * z);
  EXPECT_NEAR(f.hessian(2, 2), 6 * y * z, 1e-14);
}

TEST(Jet, TranscendentalChainRule) {
  // f = exp(x) sin(y) / sqrt(z) + log(x z)
  const double x = 0.4, y = 1.1, z = 2.5;
  const J X = J::variable(0, x), Y = J::variable(1, y), Z = J::variable(2, z);
  const J f = exp(X) * sin(Y) / sqrt(Z) + log(X * Z);
  const double e = std::exp(x), s = std::sin(y), c = std::cos(y), r = std::sqrt(z);
  EXPECT_NEAR(f.g[0], e * s / r + 1 / x, 1e-14);
  EXPECT_NEAR(f.g[1], e * c / r, 1e-14);
  EXPECT_NEAR(f.g[2], -0.5 * e * s / (r * z) + 1 / z, 1e-14);
  EXPECT_NEAR(f.hessian(0, 0), e * s / r - 1 / (x * x), 1e-13);
  EXPECT_NEAR(f.hessian(1, 1), -e * s / r, 1e-14);
  EXPECT_NEAR(f.hessian(2, 2), 0.75 * e * s / (r * z * z) - 1 / (z * z), 1e-14);
  EXPECT_NEAR(f.hessian(0, 1), e * c / r, 1e-14);
  EXPECT_NEAR(f.hessian(0, 2), -0.5 * e * s / (r * z), 1e-14);
  EXPECT_NEAR(f.hessian(1, 2), -0.5 * e * c / (r * z), 1e-14);
}

TEST(Jet, IntervalJetEnclosesDerivatives) {
  using JI = Jet<2, Interval>;
  const JI u = JI::variable(0, Interval(0.1, 0.3)), v = JI::variable(1, Interval(1.0, 1.2));
  const JI f = cos(u) * sqr(v);
  for (double a = 0.1; a <= 0.3; a += 0.05) {
    for (double b = 1.0; b <= 1.2; b += 0.05) {
      EXPECT_TRUE(f.v.contains(std::cos(a) * b * b));
      EXPECT_TRUE(f.g[0].contains(-std::sin(a) * b * b));
      EXPECT_TRUE(f.g[1].contains(2 * std::cos(a) * b));
    }
  }
}

// A first-order jet computes the value and gradient of a second-order one with the same
// operations: the same numbers bit for bit, for doubles and intervals.
TEST(Jet, FirstOrderKeepsValueAndGradientBitForBit) {
  auto f = [](const auto& x, const auto& y) { return exp(x) * sin(y) / sqrt(x * y + 2.0) + pow(x - y, 3) * cos(x); };
  {
    using J2 = Jet<2>;
    using J1 = Jet<2, double, 1>;
    const J2 a = f(J2::variable(0, 0.4), J2::variable(1, 1.3));
    const J1 b = f(J1::variable(0, 0.4), J1::variable(1, 1.3));
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.g[0], b.g[0]);
    EXPECT_EQ(a.g[1], b.g[1]);
    static_assert(sizeof(J1) < sizeof(J2));
  }
  {
    using J2 = Jet<2, Interval>;
    using J1 = Jet<2, Interval, 1>;
    const Interval x(0.3, 0.5), y(1.2, 1.4);
    const J2 a = f(J2::variable(0, x), J2::variable(1, y));
    const J1 b = f(J1::variable(0, x), J1::variable(1, y));
    for (const auto& [p, q] : {std::pair{a.v, b.v}, std::pair{a.g[0], b.g[0]}, std::pair{a.g[1], b.g[1]}}) {
      EXPECT_EQ(p.lo, q.lo);
      EXPECT_EQ(p.hi, q.hi);
    }
  }
}

}  // namespace
}  // namespace smurf
