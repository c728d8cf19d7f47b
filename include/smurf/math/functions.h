#pragma once
/// @file
/// The math functions a template callable may use, for every number type smurf evaluates
/// it with (double, Interval, Dual, Jet). Write them qualified, `smurf::sqrt(p.x)`, or
/// unqualified after `using namespace smurf::math;`, so one callable serves every type.
///
/// Template callables must be branch-free in their arguments (no `if (x < 0)`); use
/// smurf::abs, smurf::min and smurf::max instead.

#include <cmath>

namespace smurf {

inline double sqr(double x) { return x * x; }
inline double sqrt(double x) { return std::sqrt(x); }
inline double exp(double x) { return std::exp(x); }
inline double log(double x) { return std::log(x); }
inline double sin(double x) { return std::sin(x); }
inline double cos(double x) { return std::cos(x); }
inline double abs(double x) { return std::fabs(x); }
inline double min(double a, double b) { return a < b ? a : b; }
inline double max(double a, double b) { return a < b ? b : a; }
inline double pow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}

/// A point handed to template callables: three coordinates of the evaluation number type.
template <class T>
struct Vec3T {
  T x, y, z;
};

namespace math {
using smurf::abs;
using smurf::cos;
using smurf::exp;
using smurf::log;
using smurf::max;
using smurf::min;
using smurf::pow;
using smurf::sin;
using smurf::sqr;
using smurf::sqrt;
}  // namespace math

}  // namespace smurf
