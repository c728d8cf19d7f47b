#pragma once
// Internal: ray casting and derivatives of an implicit surface g(x) = 0 given as a
// ScalarFunction — guaranteed interval root isolation for template callables, sign sampling
// for opaque ones — shared by AnaSmurf (case 6) and IsoSmurf on analytic fields (case 2).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "smurf/core/bounds.h"
#include "smurf/core/error.h"
#include "smurf/core/hit.h"
#include "smurf/math/scalar_function.h"
#include "root_finding.h"

namespace smurf::detail {

inline std::string str(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << '(' << v.x << ", " << v.y << ", " << v.z << ')';
  return s.str();
}

class ImplicitSolver {
 public:
  /// `name` names the surface in messages ("implicit surface 'torus'").
  ImplicitSolver(ScalarFunction f, const Bounds& box, const ImplicitOptions& options,
                 std::string name)
      : f_(std::move(f)), box_(box), options_(options), who_(std::move(name)) {
    const std::string& who = who_;
    if (!f_.value) throw InvalidArgument(who + ": no function given");
    if (box_.empty() || !isFinite(box_.lo) || !isFinite(box_.hi) || box_.diagonal() <= 0.0) {
      throw InvalidArgument(who + ": the box must be finite and non-empty, got lo = " +
                            str(box_.lo) + ", hi = " + str(box_.hi));
    }
    if (!(options_.tangentTolerance > 0.0) || options_.samplesPerDiagonal < 2 ||
        options_.maxIntervalsPerRay < 16) {
      throw InvalidArgument(who + ": ImplicitOptions out of range (tangentTolerance > 0, "
                                  "samplesPerDiagonal >= 2, maxIntervalsPerRay >= 16)");
    }
    guaranteed_ = f_.guaranteed();
    if (guaranteed_ && f_.alongLine) findPolynomialDegree();
    // A function that is NaN on the box corners or centre is caught here, at construction.
    for (int i = 0; i < 9; ++i) {
      const Vec3 p = i == 8 ? box_.center()
                            : Vec3(i & 1 ? box_.hi.x : box_.lo.x, i & 2 ? box_.hi.y : box_.lo.y,
                                   i & 4 ? box_.hi.z : box_.lo.z);
      if (std::isnan(f_.value({p.x, p.y, p.z}))) {
        throw InvalidArgument(who + ": the function returned NaN at " + str(p));
      }
    }
    scale_ = box_.diagonal();
  }

 public:
  // The field interface of detail::stepOnLevelSet.
  bool inDomain(const Vec3& x) const { return box_.contains(x); }
  double value(const Vec3& x) const {
    const double f = f_.value({x.x, x.y, x.z});
    if (std::isnan(f)) throwNaN(x);
    return f;
  }
  Vec3 gradient(const Vec3& x) const {
    if (f_.jet) {
      Vec3 g;
      derivativesAD(x, g, nullptr);
      return g;
    }
    return gradientFD(x);
  }

 private:
  [[noreturn]] void throwNaN(const Vec3& x) const {
    throw NumericalError(who_ + ": the function returned NaN at " + str(x));
  }

 public:
  /// Gradient and (if H) Hessian rows by automatic differentiation (template callables).
  void derivativesAD(const Vec3& x, Vec3& g, Vec3* H) const {
    using J = Jet<3>;
    const J r = f_.jet({J::variable(0, x.x), J::variable(1, x.y), J::variable(2, x.z)});
    g = Vec3(r.g[0], r.g[1], r.g[2]);
    if (!isFinite(g)) throwNaN(x);
    if (H) {
      for (int i = 0; i < 3; ++i) H[i] = Vec3(r.hessian(i, 0), r.hessian(i, 1), r.hessian(i, 2));
    }
  }

 private:
  double fdScale(const Vec3& x) const {
    return std::max({1e-3 * scale_, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
  }

 public:
  /// Central differences (opaque callables); steps documented in ana_smurf.h.
  Vec3 gradientFD(const Vec3& x) const {
    const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * fdScale(x);
    Vec3 g;
    for (int i = 0; i < 3; ++i) {
      Vec3 e(0.0);
      e[i] = h;
      g[i] = (value(x + e) - value(x - e)) / (2.0 * h);
    }
    return g;
  }

  void hessianFD(const Vec3& x, Vec3* H) const {
    const double h = std::pow(std::numeric_limits<double>::epsilon(), 0.25) * fdScale(x);
    const double f0 = value(x);
    for (int i = 0; i < 3; ++i) {
      Vec3 ei(0.0);
      ei[i] = h;
      H[i][i] = (value(x + ei) - 2.0 * f0 + value(x - ei)) / (h * h);
      for (int j = 0; j < i; ++j) {
        Vec3 ej(0.0);
        ej[j] = h;
        const double hij = (value(x + ei + ej) - value(x + ei - ej) - value(x - ei + ej) +
                            value(x - ei - ej)) / (4.0 * h * h);
        H[i][j] = H[j][i] = hij;
      }
    }
  }

  bool exactDerivatives() const { return bool(f_.jet); }
  const ScalarFunction& function() const { return f_; }
  const Bounds& box() const { return box_; }
  double scale() const { return scale_; }

  // --- root isolation along a ray ----------------------------------------------------

 public:
  /// Every root of f along the ray in (tMin, tMax) inside the box, in t order; with
  /// firstOnly, the first one only.
  void isolate(const Ray& ray, bool firstOnly, std::vector<Hit>& out) const {
    const auto range = box_.clip(ray);
    if (!range) return;
    if (degree_ > 0) {
      isolatePolynomial(ray, range->first, range->second, firstOnly, out);
    } else if (guaranteed_) {
      isolateIntervals(ray, range->first, range->second, firstOnly, out);
    } else {
      isolateSampled(ray, range->first, range->second, firstOnly, out);
    }
  }

 private:
  Interval thinValue(const Ray& ray, double t) const {
    const Interval ti(t);
    const Interval f = f_.range({Interval(ray.origin.x) + ti * Interval(ray.direction.x),
                                 Interval(ray.origin.y) + ti * Interval(ray.direction.y),
                                 Interval(ray.origin.z) + ti * Interval(ray.direction.z)});
    if (f.isNaN()) throwNaN(ray.at(t));
    return f;
  }

  // Guaranteed isolation: depth-first over [t0, t1] from left to right, so roots come out
  // sorted and a first-hit query stops at the first one.
  void isolateIntervals(const Ray& ray, double t0, double t1, bool firstOnly,
                        std::vector<Hit>& out) const {
    struct Node {
      double a, b;
      Interval fa, fb;
    };
    const double tol = options_.tangentTolerance * scale_ / glm::length(ray.direction);
    const Vec3& o = ray.origin;
    const Vec3& d = ray.direction;
    auto emit = [&](double t) {
      if (t <= ray.tMin || t >= ray.tMax) return false;
      if (!out.empty() && t - out.back().t <= 2.0 * tol) return false;  // same tangent root
      out.push_back(Hit{t});
      return firstOnly;
    };

    thread_local std::vector<Node> stack;  // kept between rays: no allocation per ray
    stack.clear();
    const Interval f0 = thinValue(ray, t0), f1 = thinValue(ray, t1);
    if (signOf(f0) == 0 && emit(t0)) return;
    stack.push_back({t0, t1, f0, f1});
    std::size_t count = 0;
    while (!stack.empty()) {
      const Node n = stack.back();
      stack.pop_back();
      if (n.a == n.b) {  // a split point that is a root to rounding
        if (emit(n.a)) return;
        continue;
      }
      if (++count > options_.maxIntervalsPerRay) throwTooManyIntervals();
      const Interval T(n.a, n.b);
      const Dual<Interval> F = f_.rangeAlongRay(
          {Dual<Interval>(Interval(o.x) + T * Interval(d.x), Interval(d.x)),
           Dual<Interval>(Interval(o.y) + T * Interval(d.y), Interval(d.y)),
           Dual<Interval>(Interval(o.z) + T * Interval(d.z), Interval(d.z))});
      if (F.v.isNaN() || F.d.isNaN()) throwNaN(ray.at(0.5 * (n.a + n.b)));
      if (!F.v.containsZero()) continue;  // the natural extension alone rules out a root
      const double c = 0.5 * (n.a + n.b);
      const Interval fc = thinValue(ray, c);
      // Natural extension intersected with the mean-value form F(c) + F'(T)(T - c).
      const Interval mv = fc + F.d * (T - Interval(c));
      const Interval enclosure(std::max(F.v.lo, mv.lo), std::min(F.v.hi, mv.hi));
      if (!enclosure.containsZero()) continue;
      const int sa = signOf(n.fa), sb = signOf(n.fb);
      if (!F.d.containsZero()) {  // strictly monotone: at most one root, inside iff signs differ
        if (sa * sb < 0 && emit(refine(ray, n.a, n.b, sa))) return;
        continue;
      }
      if (n.b - n.a <= tol || c <= n.a || c >= n.b) {
        if (sa * sb < 0) {
          if (emit(refine(ray, n.a, n.b, sa))) return;
        } else if (sa != 0 && sb != 0) {
          if (emit(c)) return;  // a tangent (double) root
        }
        continue;
      }
      stack.push_back({c, n.b, fc, n.fb});
      if (signOf(fc) == 0) stack.push_back({c, c, fc, fc});
      stack.push_back({n.a, c, n.fa, fc});
    }
  }

  // --- polynomials: one evaluation per ray, roots isolated in Bernstein form -----------

  using Bernstein = std::array<Interval, IntervalPolynomial::kMaxDegree + 1>;

  // A template callable that is a polynomial of degree 1..kMaxDegree is cast by
  // isolatePolynomial; the structural degree does not depend on the line, as callables are
  // branch-free.
  void findPolynomialDegree() {
    using P = IntervalPolynomial;
    const Vec3 c = box_.center();
    const P q = f_.alongLine({P::linear(c.x, 1.0), P::linear(c.y, 0.5), P::linear(c.z, 0.25)});
    if (!q.polynomial || q.degree < 1) return;
    degree_ = q.degree;
    // Power to Bernstein basis on [0, 1]: b_i = sum_(j <= i) C(i, j) / C(n, j) a_j.
    auto binomial = [](int n, int k) {
      double r = 1.0;
      for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;  // exact integers for n <= 8
      return r;
    };
    for (int i = 0; i <= degree_; ++i) {
      for (int j = 0; j <= i; ++j) {
        toBernstein_[i][j] = Interval(binomial(i, j)) / Interval(binomial(degree_, j));
      }
    }
  }

  static int signOf(const Interval& f) { return f.lo > 0.0 ? 1 : (f.hi < 0.0 ? -1 : 0); }

  // Guaranteed isolation of the roots of a polynomial f along the ray (implicit_polynomial.cpp).
  void isolatePolynomial(const Ray& ray, double t0, double t1, bool firstOnly,
                         std::vector<Hit>& out) const;
  template <int N>
  void isolateDegree(const Ray& ray, double t0, double t1, bool firstOnly,
                     std::vector<Hit>& out) const;

  [[noreturn]] void throwTooManyIntervals() const {
    throw NumericalError(who_ + ": more than " +
                         std::to_string(options_.maxIntervalsPerRay) +
                         " intervals on one ray; does the function vanish on a region?");
  }

  // Where refine starts: a guess inside the bracket, and an estimate of |F'' / (2 F')| near
  // the root (Newton's error after a step of length e is about that times e^2).
  struct NewtonStart {
    double x = std::numeric_limits<double>::quiet_NaN();
    double curvature = std::numeric_limits<double>::infinity();
  };

  // Newton's method safeguarded by bisection on a bracket [a, b] with sign(F(a)) = sa, from
  // start.x (the bracket's midpoint when that is not inside it).
  double refine(const Ray& ray, double a, double b, int sa) const {
    return refine(ray, a, b, sa, NewtonStart{});
  }
  double refine(const Ray& ray, double a, double b, int sa, const NewtonStart& start) const {
    const Vec3& o = ray.origin;
    const Vec3& d = ray.direction;
    double x = start.x > a && start.x < b ? start.x : 0.5 * (a + b);
    for (int i = 0; i < 200; ++i) {
      const Dual<double> t(x, 1.0);
      const Dual<double> F = f_.alongRay({o.x + t * d.x, o.y + t * d.y, o.z + t * d.z});
      if (std::isnan(F.v)) throwNaN(ray.at(x));
      if (F.v == 0.0) return x;
      if ((F.v < 0.0) == (sa < 0)) a = x; else b = x;
      const double newton = x - F.v / F.d;
      const bool inside = newton > a && newton < b;
      // The last step: a Newton step that leaves an error of a few ulps (f's rounding),
      // by its own length or by the quadratic convergence the curvature estimate predicts.
      const double step = std::fabs(newton - x);
      const double ulps = 8.0 * std::numeric_limits<double>::epsilon() * std::fabs(x);
      if (step <= ulps || (inside && start.curvature * step * step <= ulps)) return newton;
      const double next = inside ? newton : 0.5 * (a + b);
      if (b - a <= ulps) return next;
      x = next;
    }
    return x;
  }

  // Opaque functions: bounded sign sampling plus bisection-secant refinement.
  void isolateSampled(const Ray& ray, double t0, double t1, bool firstOnly,
                      std::vector<Hit>& out) const {
    const double len = (t1 - t0) * glm::length(ray.direction);
    const int samples = std::max(
        2, static_cast<int>(std::ceil(options_.samplesPerDiagonal * len / scale_)));
    double ta = t0, fa = value(ray.at(t0));
    for (int i = 1; i <= samples; ++i) {
      const double tb = i == samples ? t1 : t0 + (t1 - t0) * i / samples;
      const double fb = value(ray.at(tb));
      if ((fa < 0.0) != (fb < 0.0)) {
        const double t = refineOpaque(ray, ta, tb, fa);
        if (t > ray.tMin && t < ray.tMax) {
          out.push_back(Hit{t});
          if (firstOnly) return;
        }
      }
      ta = tb;
      fa = fb;
    }
  }

  double refineOpaque(const Ray& ray, double a, double b, double fa) const {
    return illinoisRoot([&](double t) { return value(ray.at(t)); }, a, b, fa, value(ray.at(b)));
  }

  ScalarFunction f_;
  Bounds box_;
  ImplicitOptions options_;
  std::string who_;
  bool guaranteed_ = false;
  int degree_ = 0;  // > 0: f is a polynomial of this degree, cast by isolatePolynomial
  std::array<Bernstein, IntervalPolynomial::kMaxDegree + 1> toBernstein_{};
  double scale_ = 1.0;
};

}  // namespace smurf::detail
