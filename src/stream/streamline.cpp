// Streamline integration (see streamline.h).

#include "smurf/stream/streamline.h"

#include <algorithm>
#include <cmath>

#include "smurf/core/error.h"

namespace smurf {

const char* stopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::Time: return "time";
    case StopReason::Length: return "length";
    case StopReason::LeftDomain: return "left the domain";
    case StopReason::CriticalPoint: return "critical point";
    case StopReason::Steps: return "step limit";
  }
  return "?";
}

namespace {

// Dormand & Prince 1980, RK5(4)7FM: the stages' nodes are not needed (autonomous field).
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
// Error weights: the fifth-order weights minus the fourth-order ones.
constexpr double e1 = b1 - 5179.0 / 57600, e3 = b3 - 7571.0 / 16695, e4 = b4 - 393.0 / 640,
                 e5 = b5 - -92097.0 / 339200, e6 = b6 - 187.0 / 2100, e7 = -1.0 / 40;

// What the integrator advances: a position (Vec3), or a position with a vector carried along
// by the variational equation dw/dt = J(x) w (WithTangent: the derivative of the flow map in
// one direction). A stage's arithmetic is the same on both, part by part, so the position of a
// WithTangent run is that of a Vec3 run to the bit.
struct WithTangent {
  Vec3 x, w;
};
WithTangent operator+(const WithTangent& a, const WithTangent& b) { return {a.x + b.x, a.w + b.w}; }
WithTangent operator*(double h, const WithTangent& a) { return {h * a.x, h * a.w}; }
const Vec3& positionOf(const Vec3& state) { return state; }
const Vec3& positionOf(const WithTangent& state) { return state.x; }

// The right-hand sides: v(x), and (v(x), J(x) w) from the field's sample (whose value is
// value()'s).
std::optional<Vec3> rate(const VectVolData& field, const Vec3& x) { return field.value(x); }
std::optional<WithTangent> rate(const VectVolData& field, const WithTangent& y) {
  const auto s = field.sample(y.x);
  if (!s) return std::nullopt;
  const auto& J = s->jacobian;
  return WithTangent{s->value, Vec3(glm::dot(J[0], y.w), glm::dot(J[1], y.w), glm::dot(J[2], y.w))};
}

struct Integration {
  const VectVolData& field;
  IntegrationOptions o;
  double minSpeed;

  // One step of size h (signed) from x with k1 = v(x): the new point and v there (FSAL),
  // and the error estimate (Dormand-Prince) — empty when a stage leaves the domain.
  // The error estimate and the arc length are the position's.
  template <class State>
  struct Step {
    State x, v;
    double error;
    double arc;  // arc length of the step: the stages' quadrature of |v| dt
  };
  template <class State>
  std::optional<Step<State>> step(const State& x, const State& k1, double h) const {
    auto f = [&](const State& p) { return rate(field, p); };
    auto speed = [](const State& v) { return glm::length(positionOf(v)); };
    if (o.method == Integrator::RK4) {
      const auto k2 = f(x + 0.5 * h * k1);
      if (!k2) return std::nullopt;
      const auto k3 = f(x + 0.5 * h * *k2);
      if (!k3) return std::nullopt;
      const auto k4 = f(x + h * *k3);
      if (!k4) return std::nullopt;
      const State y = x + (h / 6.0) * (k1 + 2.0 * *k2 + 2.0 * *k3 + *k4);
      const auto vy = f(y);
      if (!vy) return std::nullopt;
      const double arc = std::fabs(h) / 6.0 * (speed(k1) + 2.0 * speed(*k2) + 2.0 * speed(*k3) + speed(*k4));
      return Step<State>{y, *vy, 0.0, arc};
    }
    const auto k2 = f(x + h * (a21 * k1));
    if (!k2) return std::nullopt;
    const auto k3 = f(x + h * (a31 * k1 + a32 * *k2));
    if (!k3) return std::nullopt;
    const auto k4 = f(x + h * (a41 * k1 + a42 * *k2 + a43 * *k3));
    if (!k4) return std::nullopt;
    const auto k5 = f(x + h * (a51 * k1 + a52 * *k2 + a53 * *k3 + a54 * *k4));
    if (!k5) return std::nullopt;
    const auto k6 = f(x + h * (a61 * k1 + a62 * *k2 + a63 * *k3 + a64 * *k4 + a65 * *k5));
    if (!k6) return std::nullopt;
    const State y = x + h * (b1 * k1 + b3 * *k3 + b4 * *k4 + b5 * *k5 + b6 * *k6);
    const auto k7 = f(y);
    if (!k7) return std::nullopt;
    const Vec3 err = h * (e1 * positionOf(k1) + e3 * positionOf(*k3) + e4 * positionOf(*k4) + e5 * positionOf(*k5) +
                          e6 * positionOf(*k6) + e7 * positionOf(*k7));
    const double arc = std::fabs(h) * (b1 * speed(k1) + b3 * speed(*k3) + b4 * speed(*k4) + b5 * speed(*k5) +
                                       b6 * speed(*k6));
    return Step<State>{y, *k7, glm::length(err), arc};
  }

  // Integrates for `duration`; `visit(x, t)` sees every accepted point, and `last` (if given)
  // gets the state at the end.
  template <class State, class Visit>
  FlowEnd run(const State& seed, double duration, Visit&& visit, State* last = nullptr) const {
    FlowEnd end{positionOf(seed), 0.0, 0.0, StopReason::Time};
    if (last) *last = seed;
    auto v = rate(field, seed);
    if (!v) {
      end.stop = StopReason::LeftDomain;
      return end;
    }
    if (duration == 0.0) return end;
    const double dir = duration > 0.0 ? 1.0 : -1.0, total = std::fabs(duration);
    const double diag = field.bounds().diagonal();
    const double tolAbs = o.tolerance * diag;
    double h = o.step > 0.0 ? o.step : 1e-3 * diag / std::max(field.maxSpeed(), 1e-300);
    h = std::min(h, total);
    const double hMin = 1e-14 * total;
    double t = 0.0;
    State x = seed;
    for (std::size_t n = 0;; ++n) {
      if (glm::length(positionOf(*v)) < minSpeed) {
        end.stop = StopReason::CriticalPoint;
        break;
      }
      if (n >= o.maxSteps) {
        end.stop = StopReason::Steps;
        break;
      }
      const bool lastStep = t + h >= total;
      const double hs = lastStep ? total - t : h;
      const auto s = step(x, *v, dir * hs);
      if (!s) {
        // A stage left the domain: try a shorter step, and stop when it gets tiny.
        if (hs * 0.5 < hMin) {
          end.stop = StopReason::LeftDomain;
          break;
        }
        h = 0.5 * hs;
        continue;
      }
      if (o.method == Integrator::DormandPrince && s->error > tolAbs) {
        h = hs * std::max(0.2, 0.9 * std::pow(tolAbs / s->error, 0.2));
        if (h < hMin) {
          end.stop = StopReason::Steps;  // cannot meet the tolerance
          break;
        }
        continue;
      }
      if (end.length + s->arc > o.maxLength) {
        // Stop at the length limit on the streamline itself: bisect the step's size until
        // its arc reaches the limit.
        double lo = 0.0, hi = 1.0;
        Step<State> partial = *s;
        for (int i = 0; i < 60 && hi - lo > 1e-14; ++i) {
          const double mid = 0.5 * (lo + hi);
          const auto part = step(x, *v, dir * mid * hs);
          if (!part) {
            hi = mid;
            continue;
          }
          if (end.length + part->arc > o.maxLength) {
            hi = mid;
          } else {
            lo = mid;
            partial = *part;
          }
        }
        if (lo > 0.0) {
          x = partial.x;
          t += lo * hs;
          end.length += partial.arc;
          visit(positionOf(x), dir * t);
        }
        end.stop = StopReason::Length;
        break;
      }
      end.length += s->arc;
      x = s->x;
      v = s->v;
      t = lastStep ? total : t + hs;
      visit(positionOf(x), dir * t);
      if (lastStep) break;
      if (o.method == Integrator::DormandPrince) {
        const double grow = s->error > 0.0 ? 0.9 * std::pow(tolAbs / s->error, 0.2) : 5.0;
        h = hs * std::clamp(grow, 0.2, 5.0);
      }
    }
    end.position = positionOf(x);
    end.time = dir * t;
    if (last) *last = x;
    return end;
  }
};

Integration setup(const VectVolData& field, const Vec3& seed, double duration, const IntegrationOptions& o) {
  if (!isFinite(seed)) throw InvalidArgument("streamline seed: must be finite");
  if (!std::isfinite(duration)) throw InvalidArgument("streamline duration: must be finite");
  if (!(o.step >= 0.0) || !(o.tolerance > 0.0) || !(o.maxLength > 0.0) || !(o.minSpeed >= 0.0)) {
    throw InvalidArgument("IntegrationOptions: step and minSpeed must be >= 0, tolerance and maxLength > 0");
  }
  return Integration{field, o, o.minSpeed > 0.0 ? o.minSpeed : 1e-9 * field.maxSpeed()};
}

}  // namespace

Streamline traceStreamline(const VectVolData& field, const Vec3& seed, double duration,
                           const IntegrationOptions& options) {
  const Integration in = setup(field, seed, duration, options);
  Streamline line;
  line.points.push_back(seed);
  line.times.push_back(0.0);
  const FlowEnd end = in.run(seed, duration, [&](const Vec3& x, double t) {
    line.points.push_back(x);
    line.times.push_back(t);
  });
  line.length = end.length;
  line.stop = end.stop;
  return line;
}

FlowEnd advect(const VectVolData& field, const Vec3& seed, double duration, const IntegrationOptions& options) {
  return setup(field, seed, duration, options).run(seed, duration, [](const Vec3&, double) {});
}

FlowEndDerivative advectWithDerivative(const VectVolData& field, const Vec3& seed, const Vec3& direction,
                                       double duration, const IntegrationOptions& options) {
  if (!isFinite(direction)) throw InvalidArgument("advectWithDerivative: the direction must be finite");
  const WithTangent start{seed, direction};
  WithTangent last = start;
  FlowEndDerivative out;
  out.end = setup(field, seed, duration, options).run(start, duration, [](const Vec3&, double) {}, &last);
  out.derivative = last.w;
  return out;
}

}  // namespace smurf
