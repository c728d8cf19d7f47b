// Streamline integration (see streamline.h).

#include "smurf/stream/streamline.h"

#include "flow_states.h"

#include <algorithm>
#include <array>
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
// value()'s); in a sampled field's cell, from the cell's trilinear reconstruction.
using Cell = std::array<int, 3>;
WithTangent withJw(const VectorSample& s, const Vec3& w) {
  const auto& J = s.jacobian;
  return WithTangent{s.value, Vec3(glm::dot(J[0], w), glm::dot(J[1], w), glm::dot(J[2], w))};
}
std::optional<Vec3> rate(const VectVolData& field, const Vec3& x) { return field.value(x); }
std::optional<WithTangent> rate(const VectVolData& field, const WithTangent& y) {
  const auto s = field.sample(y.x);
  if (!s) return std::nullopt;
  return withJw(*s, y.w);
}
std::optional<Vec3> rateIn(const SampledVectVolData& field, const Cell& c, const Vec3& x) {
  const auto s = field.sampleInCell(x, c);
  if (!s) return std::nullopt;
  return s->value;
}
std::optional<WithTangent> rateIn(const SampledVectVolData& field, const Cell& c, const WithTangent& y) {
  const auto s = field.sampleInCell(y.x, c);
  if (!s) return std::nullopt;
  return withJw(*s, y.w);
}

// The grid index along a step's path over [lo, hi], as the cubic q(u) (u in [0, 1]) through
// its values at u = 0, 1/3, 2/3 and 1: exact on a regular grid (whose index is affine in
// space) for a step's cubic or quadratic path, close on a curvilinear grid's smooth cells.
struct IndexCubic {
  std::array<std::array<double, 4>, 3> c;  // per axis: q0, c1, c2, c3 of q0 + c1 u + c2 u^2 + c3 u^3
  IndexCubic(const Vec3& g0, const Vec3& g1, const Vec3& g2, const Vec3& g3) {
    for (int a = 0; a < 3; ++a) {
      // Newton's form q0 + d1 u + d2 u (u - 1/3) + d3 u (u - 1/3) (u - 2/3), expanded.
      const double q0 = g0[a], q1 = g1[a], q2 = g2[a], q3 = g3[a];
      const double d1 = 3.0 * (q1 - q0), d2 = 4.5 * (q2 - 2.0 * q1 + q0), d3 = 4.5 * (q3 - 3.0 * q2 + 3.0 * q1 - q0);
      c[a] = {q0, d1 - d2 / 3.0 + d3 * (2.0 / 9.0), d2 - d3, d3};
    }
  }
  double at(int a, double u) const { return c[a][0] + u * (c[a][1] + u * (c[a][2] + u * c[a][3])); }
  double slope(int a, double u) const { return c[a][1] + u * (2.0 * c[a][2] + u * 3.0 * c[a][3]); }
  // The first u in [0, 1] at which the cubic leaves the cell `in` along some axis (below
  // in[a] or above in[a] + 1), to about `tolerance`; the end of its monotone piece there (the
  // extremum of a graze, outside the cell); and the face's axis and level. u = 2 where it
  // stays in the cell. Between the cubic's extrema it is monotone, so each piece leaves the
  // cell at most once.
  struct Exit {
    double u = 2.0, end = 2.0;
    int axis = 0;
    double level = 0.0;  // the face's grid index along that axis
  };
  Exit firstExit(const Cell& in, double tolerance) const {
    Exit first;
    for (int a = 0; a < 3; ++a) {
      const double lower = in[a], upper = in[a] + 1.0;
      auto outside = [&](double u) {
        const double q = at(a, u);
        return q < lower || q > upper;
      };
      double cuts[4] = {0.0, 1.0, 1.0, 1.0};
      int n = 1;
      // The extrema: roots of c1 + 2 c2 u + 3 c3 u^2 in (0, 1), in order.
      const double c1 = c[a][1], c2 = c[a][2], c3 = c[a][3];
      double roots[2];
      int m = 0;
      if (std::fabs(c3) < 1e-300) {
        if (std::fabs(c2) > 1e-300) roots[m++] = -c1 / (2.0 * c2);
      } else if (const double disc = c2 * c2 - 3.0 * c3 * c1; disc >= 0.0) {
        roots[m++] = (-c2 - std::sqrt(disc)) / (3.0 * c3);
        roots[m++] = (-c2 + std::sqrt(disc)) / (3.0 * c3);
        if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
      }
      for (int r = 0; r < m; ++r) {
        if (roots[r] > 0.0 && roots[r] < 1.0) cuts[n++] = roots[r];
      }
      cuts[n++] = 1.0;
      for (int k = 0; k + 1 < n && cuts[k] < first.u; ++k) {
        if (!outside(cuts[k + 1])) continue;
        double lo = cuts[k], hi = cuts[k + 1];  // inside at lo (or the piece starts outside)
        const double level = at(a, hi) < lower ? lower : upper;
        double u = lo;
        if (!outside(lo)) {
          // Newton's method on q - level from the chord's root, kept inside the bracket
          // (halving where a step leaves it).
          u = lo + (hi - lo) * (level - at(a, lo)) / (at(a, hi) - at(a, lo));
          if (!(u > lo && u < hi)) u = 0.5 * (lo + hi);
          for (int i = 0; i < 40; ++i) {
            (outside(u) ? hi : lo) = u;
            double next = u - (at(a, u) - level) / slope(a, u);
            if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
            const bool done = std::fabs(next - u) < tolerance || hi - lo < tolerance;
            u = next;
            if (done) break;
          }
        }
        if (u < first.u) first = Exit{u, cuts[k + 1], a, level};
        break;
      }
    }
    return first;
  }
};

struct Integration {
  const VectVolData& field;
  IntegrationOptions o;
  double minSpeed;
  const SampledVectVolData* cells;  // a sampled field under Dormand-Prince: steps end at faces

  // One step of size h (signed) from x with k1 = v(x): the new point and v there (FSAL),
  // and the error estimate (Dormand-Prince) — empty when a stage leaves the domain.
  // The error estimate and the arc length are the position's.
  template <class State>
  struct Step {
    State x, v;
    double error;
    double arc;  // arc length of the step: the stages' quadrature of |v| dt
  };
  template <bool Faces, class State>
  std::optional<Step<State>> step(const State& x, const State& k1, double h, const std::optional<Cell>& in) const {
    auto f = [&](const State& p) {
      if constexpr (Faces) {
        if (in) return rateIn(*cells, *in, p);
      }
      return rate(field, p);
    };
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

  // A sampled field is smooth inside each cell and only continuous across the faces, where its
  // Jacobian jumps. A step whose stages straddle a face has a wrong error estimate (on the
  // test's field the ends were 3.1e-7 off at a tolerance of 6.9e-10) and mixes two cells'
  // Jacobians into the flow map's derivative (2.6e-4 off). So every stage of a step evaluates
  // one cell's trilinear reconstruction (extended a little beyond it), and a step that would
  // cross a face that matters ends just past it. `path(f)` predicts the step's path at the
  // fraction f of its time; the answer is the cell the path is in kEnd of the way along (none
  // where that is outside the domain: an unpinned step finds the edge) and the fraction at
  // which the path crosses the first face that matters (to a quarter of kEnd), or 1 where it
  // crosses none up to kEnd before its end (a straddle that short costs nothing measurable,
  // and a path that runs along a face does not cut its steps to nothing).
  struct Crossing {
    std::optional<Cell> from;
    double fraction = 1.0;
  };
  template <class Path>
  Crossing faceCrossing(const Path& path, double duration, double allowed, bool grazing) const {
    constexpr double kEnd = 1e-7;
    constexpr int kHalvings = 25;  // 2^-25 < kEnd / 4
    const double diagonal = field.bounds().diagonal();
    Crossing c;
    const auto gFrom = cells->locate(path(kEnd));
    if (!gFrom) return c;
    c.from = cells->cellAt(*gFrom);
    std::optional<Vec3> gLo = gFrom;  // the grid index at lo, where known
    Cell in = *c.from;   // the cell the path is in from `lo` on
    double lo = kEnd;
    // Whether a face at y, reached at fraction f, into cell `beyond`, matters (empty where a
    // reconstruction cannot be had there). The step's stages evaluate the first cell's
    // reconstruction; past the face the path is in another cell's, whose Jacobian differs by
    // some jump. The error of running on for the time left is then about half the jump of J v
    // times that time squared, and the flow map's derivative's (relative) the jump of J times
    // that time: the first under `allowed`, the second under allowed / diagonal (a tenth of
    // the relative tolerance), or the step ends at the face. (With the step's length in place
    // of the diagonal, short steps ran past faces that left the derivatives 1e-7 off on the
    // ABC flow sampled at 32^3-128^3, and 8e-8 on a curvilinear grid; 2e-9 to 6e-9 now.)
    // (Both tests on every run, so that the steps do not depend on whether the derivative is
    // carried: advect's end to the bit.)
    auto mattersAt = [&](const Vec3& y, const Cell& beyond, double f) -> std::optional<bool> {
      const auto s0 = cells->sampleInCell(y, *c.from), s1 = cells->sampleInCell(y, beyond);
      if (!s0 || !s1) return std::nullopt;
      Vec3 jump;
      double jumpJ = 0.0;
      for (int r = 0; r < 3; ++r) {
        jump[r] = glm::dot(s1->jacobian[r] - s0->jacobian[r], s0->value);
        jumpJ = std::max(jumpJ, glm::length(s1->jacobian[r] - s0->jacobian[r]));
      }
      const double rest = (1.0 - f) * duration;
      return !(0.5 * glm::length(jump) * rest * rest <= allowed && jumpJ * rest * diagonal <= allowed);
    };
    for (int face = 0; face < 6; ++face) {  // the faces the path crosses, in order
      const auto gTo = cells->locate(path(1.0 - kEnd));
      if (!gTo) return c;
      double hi = 1.0 - kEnd;  // the cell at lo is `in`, at hi it is not
      std::optional<Cell> atHi = cells->cellAt(*gTo);  // the cell at hi (none: outside the domain)
      const bool leaves = atHi != in;
      if (!leaves && !grazing) return c;
      // Where the path leaves `in` first, by the cubic through the grid index at four points
      // (which also sees a path that grazes a face and comes back within the step): the end of
      // that piece of the cubic, where the path is in another cell, bounds the search, and a
      // bracket of a fifth of kEnd around the cubic's exit (refined on a curvilinear grid)
      // ends it where it holds.
      if (!gLo) gLo = cells->locate(path(lo));
      const auto g1 = cells->locate(path(lo + (hi - lo) / 3.0)), g2 = cells->locate(path(lo + (hi - lo) * (2.0 / 3.0)));
      const std::optional<IndexCubic> fit = gLo && g1 && g2 ? std::optional(IndexCubic(*gLo, *g1, *g2, *gTo)) : std::nullopt;
      const auto exit = fit ? fit->firstExit(in, 0.01 * kEnd / (hi - lo)) : IndexCubic::Exit{};
      double guess = -1.0;
      if (exit.u <= 1.0) {
        const double span = hi - lo, end = lo + span * exit.end;
        const auto there = cells->cellOf(path(end));
        if (there && *there != in) {
          guess = lo + span * exit.u;
          hi = end;
          atHi = there;
          // On a curvilinear grid the cubic is close, not exact: secant steps on the face's
          // grid index along the path (the first with the cubic's slope), to a hundredth of kEnd.
          double last = 0.0, lastValue = 0.0;
          for (int i = 0; i < 5 && cells->isCurvilinear(); ++i) {
            const auto g = cells->locate(path(guess));
            if (!g) break;
            const double value = (*g)[exit.axis] - exit.level;
            const double d = i == 0 ? fit->slope(exit.axis, exit.u) / span : (value - lastValue) / (guess - last);
            if (!(std::fabs(d) > 0.0)) break;
            const double next = std::clamp(guess - value / d, lo, hi);
            last = guess, lastValue = value;
            guess = next;
            if (std::fabs(next - last) < 0.01 * kEnd) break;
          }
          // (On a regular grid, where the cubic is exact, the bracket always holds.)
          const double a = std::max(lo, guess - 0.1 * kEnd), b = std::min(hi, guess + 0.1 * kEnd);
          if (const auto atB = cells->cellOf(path(b)); atB != in) hi = b, atHi = atB;
          if (a > lo && cells->cellOf(path(a)) == in) lo = a;
        } else if (!leaves) {
          return c;  // (a graze the cubic sees and the path does not)
        }
      } else if (!leaves) {
        return c;
      }
      auto bisect = [&](int times) {
        for (int i = 0; i < times && hi - lo > 0.25 * kEnd; ++i) {
          const double mid = 0.5 * (lo + hi);
          if (const auto atMid = cells->cellOf(path(mid)); atMid == in) {
            lo = mid;
          } else {
            hi = mid, atHi = atMid;
          }
        }
      };
      // Where that did not end it: halvings, then false position on the grid index across the
      // face the path leaves by (Illinois': a few locates instead of two dozen halvings), then
      // halvings where that does not bracket.
      if (guess < 0.0) bisect(8);
      const auto next = hi - lo > 0.25 * kEnd ? atHi : std::nullopt;
      int axis = 0;
      while (axis < 3 && next && (*next)[axis] == in[axis]) ++axis;
      const auto gA = next && axis < 3 ? cells->locate(path(lo)) : std::nullopt;
      const auto gB = gA ? cells->locate(path(hi)) : std::nullopt;
      if (gA && gB) {
        const double at = double(std::max(in[axis], (*next)[axis]));
        double fLo = (*gA)[axis] - at, fHi = (*gB)[axis] - at;
        for (int i = 0, side = 0; i < 40 && hi - lo > 0.25 * kEnd && fLo * fHi < 0.0; ++i) {
          const double mid = std::clamp(lo + (hi - lo) * fLo / (fLo - fHi), lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo));
          const auto g = cells->locate(path(mid));
          if (!g) break;
          const double fm = (*g)[axis] - at;
          if ((fm < 0.0) == (fLo < 0.0)) {
            lo = mid, fLo = fm;
            if (side == -1) fHi *= 0.5;
            side = -1;
          } else {
            hi = mid, fHi = fm, atHi = cells->cellAt(*g);
            if (side == 1) fLo *= 0.5;
            side = 1;
          }
        }
      }
      bisect(kHalvings);
      const auto beyond = atHi;
      if (!beyond) break;  // the domain's edge: the step itself finds it
      const auto matters = mattersAt(path(hi), *beyond, hi);
      if (!matters) break;
      if (*matters) {
        c.fraction = hi;
        return c;
      }
      in = *beyond;  // a face that does not matter: on to the next one
      lo = hi;
      gLo.reset();
    }
    return c;
  }

  // Integrates for `duration`; `visit(x, v, t)` sees every accepted state with its rate, and
  // `last` (if given) gets the state at the end.
  template <class State, class Visit>
  FlowEnd run(const State& seed, double duration, Visit&& visit, State* last = nullptr) const {
    return cells ? runOn<true>(seed, duration, visit, last) : runOn<false>(seed, duration, visit, last);
  }
  // Faces: a sampled field's, whose steps end at its cells' faces.
  template <bool Faces, class State, class Visit>
  FlowEnd runOn(const State& seed, double duration, Visit& visit, State* last) const {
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
    const double kinkAllowed = 0.1 * tolAbs;  // a face a step runs past (faceCrossing)
    double h = o.step > 0.0 ? o.step : 1e-3 * diag / std::max(field.maxSpeed(), 1e-300);
    h = std::min(h, total);
    const double hMin = 1e-14 * total;
    double t = 0.0;
    State x = seed;
    std::optional<Cell> vIn;  // the cell v was evaluated in (none: by the field's own value)
    Vec3 acc(0.0);            // the change of v over the last step, for the next one's path
    for (std::size_t n = 0;; ++n) {
      if (glm::length(positionOf(*v)) < minSpeed) {
        end.stop = StopReason::CriticalPoint;
        break;
      }
      if (n >= o.maxSteps) {
        end.stop = StopReason::Steps;
        break;
      }
      bool lastStep = t + h >= total;
      double hs = lastStep ? total - t : h;
      bool cut = false;          // the step was ended at a cell's face
      std::optional<Cell> in;    // the cell whose reconstruction the step's stages evaluate
      const Vec3 a = positionOf(x);
      // Into `in` (v there again where it changed: the value is the same, the Jacobian not),
      // ending at fraction f; false where v cannot be had in that cell.
      auto enter = [&](const Crossing& c) {
        if (c.from && c.from != vIn) {
          const auto w = rateIn(*cells, *c.from, x);
          if (!w) return false;
          v = w;
          vIn = c.from;
        }
        in = c.from;
        if (c.fraction < 1.0) {
          hs *= c.fraction;
          lastStep = false;
          cut = true;
        }
        return true;
      };
      if constexpr (Faces) {  // the path predicted from v and its change over the last step
        const double H = dir * hs;
        const Vec3 va = positionOf(*v);
        enter(faceCrossing([&](double f) { return a + f * H * va + (0.5 * f * f * H * H) * acc; }, hs, kinkAllowed, false));
      }
      auto s = step<Faces>(x, *v, dir * hs, in);
      for (int k = 0; Faces && s && k < 3; ++k) {  // the step's own path: the cubic through its ends
        const double H = dir * hs;
        const Vec3 va = positionOf(*v), b = positionOf(s->x), vb = positionOf(s->v);
        const Crossing c = faceCrossing([&](double f) {
          const double f2 = f * f, f3 = f2 * f;
          return (2 * f3 - 3 * f2 + 1) * a + (f3 - 2 * f2 + f) * H * va + (3 * f2 - 2 * f3) * b + (f3 - f2) * H * vb;
        }, hs, kinkAllowed, true);
        if (!(c.fraction < 1.0) && c.from == in) break;
        if (!enter(c)) break;
        s = step<Faces>(x, *v, dir * hs, in);
      }
      if (!s) {
        // A stage left the domain: try a shorter step, and stop when it gets tiny, in time or
        // in space (a step that moves the point less than 1e-12 of the diagonal: at a face of
        // the domain that v leaves by, steps that short were accepted without moving the
        // point, on and on until the step limit).
        if (hs * 0.5 < hMin || 0.5 * hs * glm::length(positionOf(*v)) < 1e-12 * diag) {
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
          const auto part = step<Faces>(x, *v, dir * mid * hs, in);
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
          visit(x, partial.v, dir * t);
        }
        end.stop = StopReason::Length;
        break;
      }
      end.length += s->arc;
      if constexpr (Faces) acc = (positionOf(s->v) - positionOf(*v)) / (dir * hs);
      x = s->x;
      v = s->v;
      vIn = in;
      t = lastStep ? total : t + hs;
      visit(x, *v, dir * t);
      if (lastStep) break;
      if (o.method == Integrator::DormandPrince && !cut) {  // (after a cut, the size asked for)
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
  const SampledVectVolData* sampled = field.asSampled();
  const bool faces = o.method == Integrator::DormandPrince && sampled;
  return Integration{field, o, o.minSpeed > 0.0 ? o.minSpeed : 1e-9 * field.maxSpeed(), faces ? sampled : nullptr};
}

}  // namespace

Streamline traceStreamline(const VectVolData& field, const Vec3& seed, double duration,
                           const IntegrationOptions& options) {
  const Integration in = setup(field, seed, duration, options);
  Streamline line;
  line.points.push_back(seed);
  line.times.push_back(0.0);
  const FlowEnd end = in.run(seed, duration, [&](const Vec3& x, const Vec3&, double t) {
    line.points.push_back(x);
    line.times.push_back(t);
  });
  line.length = end.length;
  line.stop = end.stop;
  return line;
}

FlowEnd advect(const VectVolData& field, const Vec3& seed, double duration, const IntegrationOptions& options) {
  return setup(field, seed, duration, options).run(seed, duration, [](const Vec3&, const Vec3&, double) {});
}

FlowEndDerivative advectWithDerivative(const VectVolData& field, const Vec3& seed, const Vec3& direction,
                                       double duration, const IntegrationOptions& options) {
  if (!isFinite(direction)) throw InvalidArgument("advectWithDerivative: the direction must be finite");
  const WithTangent start{seed, direction};
  WithTangent last = start;
  FlowEndDerivative out;
  out.end = setup(field, seed, duration, options).run(start, duration, [](const auto&, const auto&, double) {}, &last);
  out.derivative = last.w;
  return out;
}

StopReason detail::traceFlowStates(const VectVolData& field, const Vec3& seed, const Vec3* direction, double duration,
                                   const IntegrationOptions& options, std::vector<FlowState>& out) {
  const Integration in = setup(field, seed, duration, options);
  out.clear();
  if (direction) {
    if (!isFinite(*direction)) throw InvalidArgument("traceFlowStates: the direction must be finite");
    const auto v0 = rate(field, WithTangent{seed, *direction});
    if (!v0) return StopReason::LeftDomain;
    out.push_back({0.0, seed, v0->x, *direction});
    return in.run(WithTangent{seed, *direction}, duration,
                  [&](const WithTangent& x, const WithTangent& v, double t) { out.push_back({t, x.x, v.x, x.w}); }).stop;
  }
  const auto v0 = rate(field, seed);
  if (!v0) return StopReason::LeftDomain;
  out.push_back({0.0, seed, *v0, Vec3(0.0)});
  return in.run(seed, duration, [&](const Vec3& x, const Vec3& v, double t) { out.push_back({t, x, v, Vec3(0.0)}); }).stop;
}

}  // namespace smurf
