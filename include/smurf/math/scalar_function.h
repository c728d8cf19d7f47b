#pragma once
/// @file
/// Scalar functions f(x) given as callables, in the forms smurf evaluates them: double,
/// forward derivatives along a ray, interval enclosures, and second-order jets.

#include <cstddef>
#include <functional>

#include "smurf/core/vec.h"
#include "smurf/math/dual.h"
#include "smurf/math/interval.h"
#include "smurf/math/interval_polynomial.h"
#include "smurf/math/jet.h"

namespace smurf {

/// Options of ray casting on an implicit surface f(x) = 0 (AnaSmurf, analytic IsoSmurf).
struct ImplicitOptions {
  /// Root isolation stops splitting an interval of t when it is narrower than this
  /// fraction of the box diagonal (in world length). Such an interval that may hold a
  /// root but shows no sign change is reported as one tangent (double) root; two distinct
  /// roots closer than this are reported once.
  double tangentTolerance = 1e-10;
  /// Opaque callables only: sign samples per box diagonal along a ray. Two roots closer
  /// than diagonal / samplesPerDiagonal, or a tangential touch, can be missed.
  int samplesPerDiagonal = 2048;
  /// Guard against a function that vanishes on a whole region (root isolation would never
  /// end): more intervals than this on one ray is a NumericalError.
  std::size_t maxIntervalsPerRay = 2'000'000;
};

/// The type-erased evaluators of a scalar function f(x). A template callable
/// `[](const auto& p) { ... }` fills all of them (fromTemplate); an opaque one only `value`
/// (fromOpaque), and then derivatives are finite differences and ray casting samples.
struct ScalarFunction {
  std::function<double(const Vec3T<double>&)> value;
  std::function<Dual<double>(const Vec3T<Dual<double>>&)> alongRay;
  std::function<Interval(const Vec3T<Interval>&)> range;
  std::function<Dual<Interval>(const Vec3T<Dual<Interval>>&)> rangeAlongRay;
  std::function<Jet<3>(const Vec3T<Jet<3>>&)> jet;
  /// f restricted to a line, x(s) = x0 + s d, as a polynomial in s with interval
  /// coefficients; its `polynomial` flag says whether f is a polynomial at all (then ray
  /// casting isolates the roots of that one polynomial).
  std::function<IntervalPolynomial(const Vec3T<IntervalPolynomial>&)> alongLine;

  /// All six evaluators from one template callable `f(const Vec3T<T>&) -> T`.
  template <class F>
  static ScalarFunction fromTemplate(F f);
  /// Only `value`, from an opaque callable.
  static ScalarFunction fromOpaque(std::function<double(const Vec3&)> f);
  /// a * f + b, with every evaluator this one has.
  ScalarFunction affine(double a, double b) const;
  /// True when ray casting can be guaranteed (interval evaluators present).
  bool guaranteed() const { return alongRay && range && rangeAlongRay; }
};

template <class F>
ScalarFunction ScalarFunction::fromTemplate(F f) {
  ScalarFunction fn;
  fn.value = [f](const Vec3T<double>& p) { return static_cast<double>(f(p)); };
  fn.alongRay = [f](const Vec3T<Dual<double>>& p) { return Dual<double>(f(p)); };
  fn.range = [f](const Vec3T<Interval>& p) { return Interval(f(p)); };
  fn.rangeAlongRay = [f](const Vec3T<Dual<Interval>>& p) { return Dual<Interval>(f(p)); };
  fn.jet = [f](const Vec3T<Jet<3>>& p) { return Jet<3>(f(p)); };
  fn.alongLine = [f](const Vec3T<IntervalPolynomial>& p) { return IntervalPolynomial(f(p)); };
  return fn;
}

/// Kept for code written against the first release.
using ImplicitFunction = ScalarFunction;

}  // namespace smurf
