#pragma once
// Internal: tracing the plane curve of Smurf::step (the surface cut by the plane spanned by
// the normal and the step direction) by RK4 on its unit tangent, for any surface family
// that can say its tangent and project back onto the curve.

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>

#include "smurf/core/vec.h"

namespace smurf::detail {

/// Steps are not halved for accuracy below this fraction of the initial step.
inline constexpr double kSmallestControlledStep = 1e-4;

/// Curve must provide:
///   using State;
///   std::optional<R> rate(const State&) const;  // d state / d arc length, some type R
///   Vec3 position(const State&) const;
///   State add(const State&, const R&, double h) const;
///   std::optional<State> project(const State&) const;  // onto the curve; empty: left domain
/// and `initialStep` is a step length in world units that suits the surface's scale.
/// `tolerance`: the local error accepted per RK4 step, relative to the step length (step
/// doubling estimates it); summed over the curve the end's error stays near tolerance times
/// `length` (Smurf::step's tolerance; at its default 1e-9 the tests see 1e-8 of the distance).
template <class Curve>
std::optional<typename Curve::State> traceCurve(const Curve& curve, typename Curve::State s,
                                                double length, double initialStep, double tolerance) {
  using State = typename Curve::State;
  auto rk4 = [&curve](const State& x, double h) -> std::optional<State> {
    const auto k1 = curve.rate(x);
    if (!k1) return std::nullopt;
    const auto k2 = curve.rate(curve.add(x, *k1, 0.5 * h));
    if (!k2) return std::nullopt;
    const auto k3 = curve.rate(curve.add(x, *k2, 0.5 * h));
    if (!k3) return std::nullopt;
    const auto k4 = curve.rate(curve.add(x, *k3, h));
    if (!k4) return std::nullopt;
    State y = curve.add(x, *k1, h / 6.0);
    y = curve.add(y, *k2, h / 3.0);
    y = curve.add(y, *k3, h / 3.0);
    return curve.add(y, *k4, h / 6.0);
  };
  double done = 0.0;
  double h = std::min(initialStep, length);
  const double minStep = 1e-12 * std::max(length, initialStep);
  for (int guard = 0; done < length; ++guard) {
    if (guard > 1'000'000) return std::nullopt;
    const double hh = std::min(h, length - done);
    // Step doubling: one step of hh against two of hh / 2; keep the better one.
    const auto full = rk4(s, hh);
    const auto half = rk4(s, 0.5 * hh);
    const auto two = half ? rk4(*half, 0.5 * hh) : std::nullopt;
    std::optional<State> next = two ? curve.project(*two) : std::nullopt;
    double err = 0.0, allowed = 0.0;
    if (next && full) {
      const Vec3 a = curve.position(*full), b = curve.position(*two);
      err = glm::length(a - b);
      // Relative to the step, with a floor at rounding level for the last, tiny step.
      allowed = tolerance * hh + 1e-14 * (1.0 + glm::length(b));
    }
    if (!next || !full) {
      if (hh <= minStep) return std::nullopt;  // the curve ends here (domain edge, singularity)
      h = 0.5 * hh;
      continue;
    }
    // A field whose gradient jumps (trilinear data across cell faces) never meets the
    // tolerance; below a floor the step is taken as it is instead of halving forever.
    if (!(err <= allowed) && hh > kSmallestControlledStep * initialStep) {
      h = 0.5 * hh;
      continue;
    }
    s = *next;
    done += hh;
    if (err < allowed / 32.0) h = std::min(2.0 * hh, initialStep);
  }
  return s;
}

/// The plane curve of a level set g(x) = 0 (g < 0 inside, grad g outward), for traceCurve.
/// Field provides `double value(const Vec3&)`, `Vec3 gradient(const Vec3&)` and
/// `bool inDomain(const Vec3&)`, and may provide `std::pair<double, Vec3>
/// valueAndGradient(const Vec3&)` (the same two, at the cost of one evaluation); `scale` is the
/// surface's size (for the Newton tolerance).
template <class Field>
struct LevelSetCurve {
  const Field& field;
  Vec3 m;       // unit normal of the cutting plane
  Vec3 origin;  // a point of the plane (the start of the step)
  double scale;
  using State = Vec3;

  std::optional<Vec3> rate(const Vec3& x) const {
    const Vec3 t = glm::cross(m, field.gradient(x));
    const double l = glm::length(t);
    if (!(l > 0.0)) return std::nullopt;
    return t / l;
  }
  Vec3 position(const Vec3& x) const { return x; }
  Vec3 add(const Vec3& x, const Vec3& r, double h) const { return x + h * r; }
  std::optional<Vec3> project(Vec3 x) const {
    x -= glm::dot(x - origin, m) * m;  // back into the plane
    for (int i = 0; i < 50; ++i) {
      if (!field.inDomain(x)) return std::nullopt;
      double f;
      Vec3 g;
      if constexpr (requires { field.valueAndGradient(x); }) {  // one evaluation for both
        std::tie(f, g) = field.valueAndGradient(x);
      } else {
        f = field.value(x);
        g = field.gradient(x);
      }
      const Vec3 gp = g - glm::dot(g, m) * m;  // Newton within the plane
      const double gg = glm::dot(g, gp);
      if (!(gg > 0.0)) return std::nullopt;
      const Vec3 dx = (f / gg) * gp;
      x -= dx;
      if (glm::length(dx) <= 1e-15 * scale) break;
    }
    return field.inDomain(x) ? std::optional<Vec3>(x) : std::nullopt;
  }
};

/// Smurf::step for a level set: the curve in the plane through `start` spanned by `normal`
/// and `tangent`, traced for `distance` to `tolerance` (traceCurve).
template <class Field>
std::optional<Vec3> stepOnLevelSet(const Field& field, const Vec3& start, const Vec3& normal,
                                   const Vec3& tangent, double distance, double scale, double tolerance) {
  const LevelSetCurve<Field> curve{field, glm::normalize(glm::cross(normal, tangent)), start, scale};
  return traceCurve(curve, start, distance, 0.05 * scale, tolerance);
}

}  // namespace smurf::detail
