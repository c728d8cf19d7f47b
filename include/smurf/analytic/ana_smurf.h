#pragma once
/// @file
/// AnaSmurf: analytic surfaces — implicit f(x) = 0 (SMURF case 6) and parametric x(u, v)
/// (case 5) — given as callables, plus a library of ready-made surfaces.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "smurf/core/smurf.h"
#include "smurf/math/dual.h"
#include "smurf/math/interval.h"
#include "smurf/math/jet.h"
#include "smurf/math/scalar_function.h"

namespace smurf {

/// Options of a parametric AnaSmurf.
struct ParametricOptions {
  /// A parameter box narrower than this fraction of the domain on both sides is not split
  /// further; Newton's method from its centre decides whether it holds a hit.
  double minBoxFraction = 1e-9;
  /// Hits closer than this fraction of the bounds diagonal (in world space) are one hit
  /// (the same point reached from both sides of a seam or a pole).
  double duplicateTolerance = 1e-9;
};

/// The rectangle [u0, u1] x [v0, v1] on which x(u, v) is defined. A periodic direction
/// wraps around (a torus in u and v, a sphere in its azimuth).
struct ParamDomain {
  double u0 = 0.0, u1 = 1.0, v0 = 0.0, v1 = 1.0;
  bool periodicU = false, periodicV = false;
};

/// The type-erased evaluators of a parametric surface x(u, v) (all filled by
/// AnaSmurf::parametric from one template callable).
struct ParametricFunction {
  std::function<Vec3T<double>(double, double)> value;
  std::function<Vec3T<Jet<2>>(const Jet<2>&, const Jet<2>&)> jet;
  std::function<Vec3T<Jet<2, Interval>>(const Jet<2, Interval>&, const Jet<2, Interval>&)>
      rangeJet;
  /// Optional: value and gradient enclosures without the Hessian (ray casting's subdivision
  /// needs no more; rangeJet serves where this is empty).
  std::function<Vec3T<Jet<2, Interval, 1>>(const Jet<2, Interval, 1>&, const Jet<2, Interval, 1>&)>
      rangeGradient;
  /// Optional: x and its first partials at a point (the Newton steps of ray casting need no
  /// more; `jet` serves where this is empty).
  std::function<Vec3T<Jet<2, double, 1>>(const Jet<2, double, 1>&, const Jet<2, double, 1>&)> gradient;
};

/// An analytic surface.
///
/// **Implicit (case 6)**: the surface f(x) = 0 inside a box. Inside is where f < 0; the
/// normal is grad f / |grad f| (outward); curvature comes from the gradient and Hessian
/// (the shape operator P H P / |grad f| in the tangent plane, P = I - n n^T). At a singular
/// point (grad f = 0) the normal and curvature are undefined (SmurfPoint::normalDefined).
///
/// For a callable written as a template (`[](const auto& p) { return ...; }`, using
/// smurf::sqr, smurf::sqrt, ... so that it works for every number type), ray casting is
/// guaranteed: interval arithmetic along the ray isolates every root in (tMin, tMax)
/// (Knoll et al. 2009), a derivative bound proves each isolated root unique, and
/// Newton-bisection refines it to full double precision. A callable that is a polynomial
/// of degree <= 8 (only +, -, *, sqr, pow and division by constants on the point; found
/// once, at construction) is evaluated once per ray instead, as the polynomial
/// F(s) = f(x(s)) with interval coefficients (IntervalPolynomial), and its roots are
/// isolated in Bernstein form with the same guarantee: no root missed, each proved unique
/// before refinement on f itself. Gradients and Hessians come from forward-mode automatic
/// differentiation, exact to rounding.
///
/// For an opaque `double(Vec3)` callable (implicitOpaque), ray casting samples the sign
/// along the ray (ImplicitOptions::samplesPerDiagonal) and refines each sign change;
/// roots closer than the sample spacing and tangential touches can be missed. Derivatives
/// are central differences: step cbrt(eps) * s for the gradient and eps^(1/4) * s for
/// the Hessian, with s = max(1e-3 * box diagonal, |x|_inf), the steps that balance
/// truncation and rounding error for a function of unit scale.
///
/// **Parametric (case 5)**: x(u, v) on a ParamDomain, the normal xu x xv / |xu x xv|, the
/// curvature from the first and second fundamental forms. Ray casting solves the two plane
/// equations of the SMURF paper (Sect. 3.1) by interval subdivision of the parameter
/// domain and Newton's method, proving uniqueness in each box where the interval Jacobian
/// is regular, so every intersection is found. Hit.u and Hit.v hold the parameters.
///
/// step() follows the plane curve of Smurf::step by fourth-order Runge-Kutta on its unit
/// tangent with step control by the turning of the tangent, projecting back onto the
/// surface (and the plane) after every step — the iterative small-step variant of the
/// paper's tangent step plus local ray cast.
///
/// Per-point record: implicit: the gradient and Hessian of f; parametric: xu, xv, xuu, xuv,
/// xvv. A singular point (grad f = 0, xu x xv = 0) has an undefined normal and curvature.
class AnaSmurf : public Smurf {
 public:
  enum class Kind { Implicit, Parametric };

  /// Case 6 from a template callable `f(const Vec3T<T>&) -> T`, defined inside `box`.
  template <class F>
  static std::shared_ptr<AnaSmurf> implicit(F f, const Bounds& box, ImplicitOptions options = {},
                                            std::string name = "implicit");
  /// Case 6 from an opaque callable (see the class comment for what can be missed).
  static std::shared_ptr<AnaSmurf> implicitOpaque(std::function<double(const Vec3&)> f,
                                                  const Bounds& box,
                                                  ImplicitOptions options = {},
                                                  std::string name = "implicit");
  /// Case 6 from explicit evaluators (what implicit() builds; for advanced use).
  static std::shared_ptr<AnaSmurf> fromImplicitFunction(ScalarFunction f, const Bounds& box,
                                                        ImplicitOptions options,
                                                        std::string name);

  /// Case 5 from a template callable `x(const T& u, const T& v) -> Vec3T<T>`.
  template <class F>
  static std::shared_ptr<AnaSmurf> parametric(F x, const ParamDomain& domain,
                                              ParametricOptions options = {},
                                              std::string name = "parametric");
  static std::shared_ptr<AnaSmurf> fromParametricFunction(ParametricFunction x,
                                                          const ParamDomain& domain,
                                                          ParametricOptions options,
                                                          std::string name);

  // --- ready-made surfaces (each with its exact curvature known) -------------------------
  /// Implicit sphere |x - c|^2 - r^2 = 0.
  static std::shared_ptr<AnaSmurf> sphere(Vec3 center, double radius);
  /// Implicit ellipsoid (x/a)^2 + (y/b)^2 + (z/c)^2 = 1 centred at the origin.
  static std::shared_ptr<AnaSmurf> ellipsoid(double a, double b, double c);
  /// Implicit torus around the z axis, centred at the origin: tube radius r around the
  /// circle of radius R, (|x|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) = 0. Needs R > r > 0.
  static std::shared_ptr<AnaSmurf> torus(double R, double r);
  /// Implicit cylinder x^2 + y^2 = radius^2 around the z axis, |z| <= halfLength.
  static std::shared_ptr<AnaSmurf> cylinder(double radius, double halfLength);
  /// The plane z = 0 in the square |x|, |y| <= halfSize; normal +z (inside is z < 0).
  static std::shared_ptr<AnaSmurf> plane(double halfSize);
  /// The saddle z = (x^2 - y^2) / 2 for |x|, |y| <= halfSize, as the implicit
  /// f = (x^2 - y^2) / 2 - z (inside above, normal pointing down at the origin where
  /// k1 = +1 along x, k2 = -1 along y).
  static std::shared_ptr<AnaSmurf> saddle(double halfSize);
  /// The "tangle cube" x^4 - 5x^2 + y^4 - 5y^2 + z^4 - 5z^2 + 11.8 = 0, a genus-5 quartic.
  static std::shared_ptr<AnaSmurf> tangleCube();
  /// Parametric sphere x = c + r (sin u cos v, sin u sin v, cos u), u in [0, pi],
  /// v in [0, 2 pi) periodic.
  static std::shared_ptr<AnaSmurf> parametricSphere(Vec3 center, double radius);
  /// Parametric torus ((R + r cos v) cos u, (R + r cos v) sin u, r sin v), both periodic.
  static std::shared_ptr<AnaSmurf> parametricTorus(double R, double r);
  /// Enneper's minimal surface (u - u^3/3 + u v^2, v - v^3/3 + v u^2, u^2 - v^2) on
  /// [-extent, extent]^2; k = +-2 / (1 + u^2 + v^2)^2, principal directions along u and v.
  static std::shared_ptr<AnaSmurf> enneper(double extent);

  /// Names accepted by builtin(): "sphere", "ellipsoid", "torus", ...
  static std::vector<std::string> builtinNames();
  /// A ready-made surface by name with default parameters (used by the `smurf` tool).
  /// Throws InvalidArgument naming the unknown name and listing the known ones.
  static std::shared_ptr<AnaSmurf> builtin(const std::string& name);

  Kind kind() const { return kind_; }
  const std::string& name() const { return name_; }
  std::string describe() const override { return "AnaSmurf '" + name_ + "'"; }

  /// Parametric surfaces have one: (u, v); parameterGrid takes points on a jittered grid of
  /// the domain with their (u, v) in the hit record.
  bool hasParameterisation() const override { return kind_ == Kind::Parametric; }

 protected:
  AnaSmurf(Kind kind, std::string name) : kind_(kind), name_(std::move(name)) {}

 private:
  Kind kind_;
  std::string name_;
};

// --- template factories ------------------------------------------------------------------

template <class F>
std::shared_ptr<AnaSmurf> AnaSmurf::implicit(F f, const Bounds& box, ImplicitOptions options,
                                             std::string name) {
  return fromImplicitFunction(ScalarFunction::fromTemplate(std::move(f)), box, options,
                              std::move(name));
}

template <class F>
std::shared_ptr<AnaSmurf> AnaSmurf::parametric(F x, const ParamDomain& domain,
                                               ParametricOptions options, std::string name) {
  ParametricFunction fn;
  fn.value = [x](double u, double v) { return Vec3T<double>(x(u, v)); };
  fn.jet = [x](const Jet<2>& u, const Jet<2>& v) { return Vec3T<Jet<2>>(x(u, v)); };
  fn.rangeJet = [x](const Jet<2, Interval>& u, const Jet<2, Interval>& v) {
    return Vec3T<Jet<2, Interval>>(x(u, v));
  };
  fn.rangeGradient = [x](const Jet<2, Interval, 1>& u, const Jet<2, Interval, 1>& v) {
    return Vec3T<Jet<2, Interval, 1>>(x(u, v));
  };
  fn.gradient = [x](const Jet<2, double, 1>& u, const Jet<2, double, 1>& v) {
    return Vec3T<Jet<2, double, 1>>(x(u, v));
  };
  return fromParametricFunction(std::move(fn), domain, options, std::move(name));
}

}  // namespace smurf
