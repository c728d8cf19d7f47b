#pragma once
// Internal: bracketed root refinement shared by the sampled ray casters.

#include <algorithm>
#include <cmath>
#include <limits>

namespace smurf::detail {

/// The Illinois variant of regula falsi on a bracket [a, b] with f(a) = fa and f(b) = fb of
/// opposite signs: superlinear, never leaves the bracket, stops at full double precision.
template <class F>
double illinoisRoot(const F& f, double a, double b, double fa, double fb) {
  if (fa == 0.0) return a;  // an end on the root (the steps below would treat 0 as a sign)
  if (fb == 0.0) return b;
  int side = 0;
  double x = a;
  for (int i = 0; i < 200 && b - a > 2.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(a)); ++i) {
    x = (a * fb - b * fa) / (fb - fa);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    const double fx = f(x);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == (fb < 0.0)) {
      b = x;
      fb = fx;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = x;
      fa = fx;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return x;
}

}  // namespace smurf::detail
