#include "smurf/math/scalar_function.h"

namespace smurf {

ScalarFunction ScalarFunction::fromOpaque(std::function<double(const Vec3&)> f) {
  ScalarFunction fn;
  if (f) fn.value = [f = std::move(f)](const Vec3T<double>& p) { return f(Vec3(p.x, p.y, p.z)); };
  return fn;
}

ScalarFunction ScalarFunction::affine(double a, double b) const {
  ScalarFunction g;
  const ScalarFunction f = *this;
  if (f.value) g.value = [f, a, b](const Vec3T<double>& p) { return a * f.value(p) + b; };
  if (f.alongRay) {
    g.alongRay = [f, a, b](const Vec3T<Dual<double>>& p) { return a * f.alongRay(p) + b; };
  }
  if (f.range) g.range = [f, a, b](const Vec3T<Interval>& p) { return a * f.range(p) + b; };
  if (f.rangeAlongRay) {
    g.rangeAlongRay = [f, a, b](const Vec3T<Dual<Interval>>& p) {
      return a * f.rangeAlongRay(p) + b;
    };
  }
  if (f.alongLine) {
    g.alongLine = [f, a, b](const Vec3T<IntervalPolynomial>& p) { return a * f.alongLine(p) + b; };
  }
  if (f.jet) g.jet = [f, a, b](const Vec3T<Jet<3>>& p) { return a * f.jet(p) + b; };
  return g;
}

}  // namespace smurf
