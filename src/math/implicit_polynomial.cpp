// Ray casting of implicit surfaces whose function is a polynomial (of degree <= 8): one
// evaluation of f per ray gives F(s) = f(ray(t0 + s (t1 - t0))) with interval coefficients,
// whose roots on [0, 1] are isolated in Bernstein form.

#include "implicit_solver.h"

namespace smurf::detail {
namespace {

// (a + b) / 2, enclosing: one widening covers the rounded sum (halving is exact).
Interval midpoint(const Interval& a, const Interval& b) {
  return {interval_detail::down(0.5 * (a.lo + b.lo)), interval_detail::up(0.5 * (a.hi + b.hi))};
}

// F(s) = f(ray(t0 + s h)) on one segment [t0, t1] of the ray, h = t1 - t0.
template <int N>
struct Expansion {
  double t0, t1, h;
  std::array<double, N + 1> mid;  // F's coefficients, rounded: for starting guesses only
  double t(double s) const { return s == 1.0 ? t1 : t0 + s * h; }
};

// What the Bernstein coefficients b say about F on their interval: no root (the convex hull
// keeps F away from zero), or at most one (strictly monotone).
template <std::size_t M>
void classify(const std::array<Interval, M>& b, bool& none, bool& monotone) {
  bool positive = b[0].lo > 0.0, negative = b[0].hi < 0.0, increasing = true, decreasing = true;
  for (std::size_t i = 1; i < M; ++i) {
    positive = positive && b[i].lo > 0.0;
    negative = negative && b[i].hi < 0.0;
    increasing = increasing && b[i].lo > b[i - 1].hi;
    decreasing = decreasing && b[i].hi < b[i - 1].lo;
  }
  none = positive || negative;
  monotone = increasing || decreasing;
}

// True when the coefficients' rounding, not F's variation, decides: splitting cannot help.
template <std::size_t M>
bool blurred(const std::array<Interval, M>& b) {
  double lo = b[0].lo, hi = b[0].hi, width = b[0].width();
  for (std::size_t i = 1; i < M; ++i) {
    lo = std::min(lo, b[i].lo);
    hi = std::max(hi, b[i].hi);
    width = std::max(width, b[i].width());
  }
  return width > 0.25 * (hi - lo);
}

template <int N>
struct Node {
  double u, v;     // the subinterval of s
  int su, sv;      // the signs of F at u and v (0: a root to rounding)
  bool point;      // a split point that is a root to rounding, to be reported
  int e;           // the expansion s belongs to
  std::array<Interval, N + 1> b;  // F's Bernstein coefficients on [u, v]
};

}  // namespace

void ImplicitSolver::isolatePolynomial(const Ray& ray, double t0, double t1, bool firstOnly,
                                       std::vector<Hit>& out) const {
  switch (degree_) {
    case 1: return isolateDegree<1>(ray, t0, t1, firstOnly, out);
    case 2: return isolateDegree<2>(ray, t0, t1, firstOnly, out);
    case 3: return isolateDegree<3>(ray, t0, t1, firstOnly, out);
    case 4: return isolateDegree<4>(ray, t0, t1, firstOnly, out);
    case 5: return isolateDegree<5>(ray, t0, t1, firstOnly, out);
    case 6: return isolateDegree<6>(ray, t0, t1, firstOnly, out);
    case 7: return isolateDegree<7>(ray, t0, t1, firstOnly, out);
    default: return isolateDegree<8>(ray, t0, t1, firstOnly, out);
  }
}

// A subinterval of s whose Bernstein coefficients share one strict sign holds no root of F
// (for any polynomial inside the coefficient intervals, f's among them); one whose
// coefficients increase (or decrease) strictly holds at most one, which Newton's method
// refines on f itself, from a guess on the rounded polynomial. Depth-first from left to
// right, as isolateIntervals, with its tolerance and its rules for tangent roots.
//
// The sign at a split point is the sign of F's enclosure there (at the real point) or, when
// that holds 0, of f at the point rounded to a double t: a root within an ulp of a split
// point is still bracketed by one of the two halves, and refined to within that ulp.
template <int N>
void ImplicitSolver::isolateDegree(const Ray& ray, double t0, double t1, bool firstOnly,
                                   std::vector<Hit>& out) const {
  static_assert(N >= 1 && N <= IntervalPolynomial::kMaxDegree);
  using P = IntervalPolynomial;
  using Bern = std::array<Interval, N + 1>;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double tol = options_.tangentTolerance * scale_ / glm::length(ray.direction);
  const Vec3& o = ray.origin;
  const Vec3& d = ray.direction;

  // One stack of nodes and one list of expansions per thread, kept between rays.
  struct Work {
    std::vector<Node<N>> stack;
    std::vector<Expansion<N>> expansions;
  };
  thread_local Work work;
  std::vector<Node<N>>& stack = work.stack;
  std::vector<Expansion<N>>& expansions = work.expansions;
  stack.clear();
  expansions.clear();
  // Expands f on [ta, tb] of the ray: its Bernstein coefficients on s in [0, 1]; -1 when a
  // coefficient is not finite (an overflow, or f undefined there), which the interval path
  // then handles on that segment.
  auto expand = [&](double ta, double tb, Bern& b) {
    const double h = tb - ta;
    // x(s) = (o + ta d) + s (h d) contains ray(ta + s h) for every s in [0, 1].
    auto line = [&](int a) {
      return P::linear(Interval(o[a]) + Interval(ta) * Interval(d[a]),
                       Interval(h) * Interval(d[a]));
    };
    const P F = f_.alongLine({line(0), line(1), line(2)});
    Expansion<N> e{ta, tb, h, {}};
    for (int i = 0; i <= N; ++i) {
      if (!std::isfinite(F.c[i].lo) || !std::isfinite(F.c[i].hi)) return -1;
      e.mid[i] = F.c[i].mid();
      Interval sum = F.c[0];  // C(i, 0) / C(n, 0) = 1
      for (int j = 1; j <= i; ++j) {
        const Interval& r = toBernstein_[i][j];
        // A ratio that is a double (i / 4, 1 / 2, ...) multiplies as one: half the work.
        sum = sum + (r.lo == r.hi ? F.c[j] * r.lo : F.c[j] * r);
      }
      b[i] = sum;
    }
    expansions.push_back(e);
    return static_cast<int>(expansions.size()) - 1;
  };
  // The sign of F at s from the enclosure of F(s), or from f at that point when the
  // enclosure holds 0.
  auto signAt = [&](const Expansion<N>& e, double s, const Interval& enclosure) {
    const int sg = signOf(enclosure);
    return sg != 0 ? sg : signOf(thinValue(ray, e.t(s)));
  };
  // The root of the rounded polynomial in (u, v), where F changes sign once, to 1e-4 of the
  // expansion (Newton's method on it is cheap, but refine on f converges from there in a
  // step or two and is the more accurate), and the polynomial's |F'' / (2 F')| there (in t),
  // for refine's stopping rule.
  auto guess = [&](const Expansion<N>& e, double u, double v, int su, double fu, double fv) {
    double x = u + (v - u) * (fu / (fu - fv));  // where the chord crosses zero
    if (!(x > u && x < v)) x = 0.5 * (u + v);
    double p = 0.0, dp = 0.0, ddp = 0.0;
    for (int it = 0; it < 60; ++it) {
      p = e.mid[N], dp = 0.0, ddp = 0.0;
      for (int k = N - 1; k >= 0; --k) {
        ddp = ddp * x + 2.0 * dp;
        dp = dp * x + p;
        p = p * x + e.mid[k];
      }
      if (p == 0.0) break;
      if ((p < 0.0) == (su < 0)) u = x; else v = x;
      double next = x - p / dp;
      if (!(next > u && next < v)) next = 0.5 * (u + v);
      const bool done = std::fabs(next - x) <= 1e-4 || v - u <= 1e-4;
      x = next;
      if (done) break;
    }
    // A factor 4 of safety on the estimate (it is taken at the last iterate, not the root).
    const double curvature = 4.0 * std::fabs(ddp) / (2.0 * std::fabs(dp) * e.h);
    return NewtonStart{e.t(x), std::isfinite(curvature) ? curvature : kInf};
  };
  auto emit = [&](double t) {
    if (t <= ray.tMin || t >= ray.tMax) return false;
    if (!out.empty() && t - out.back().t <= 2.0 * tol) return false;  // same tangent root
    out.push_back(Hit{t});
    return firstOnly;
  };

  Bern b0;
  const int e0 = expand(t0, t1, b0);
  if (e0 < 0) return isolateIntervals(ray, t0, t1, firstOnly, out);
  const int s0 = signAt(expansions[e0], 0.0, b0[0]), s1 = signAt(expansions[e0], 1.0, b0[N]);
  if (s0 == 0 && emit(t0)) return;
  stack.push_back({0.0, 1.0, s0, s1, false, e0, b0});
  std::size_t count = 0;
  while (!stack.empty()) {
    Node<N> nd = stack.back();
    stack.pop_back();
    const Expansion<N>* ex = &expansions[nd.e];
    if (nd.point) {
      if (emit(ex->t(nd.u))) return;
      continue;
    }
    if (++count > options_.maxIntervalsPerRay) throwTooManyIntervals();
    const double ta = ex->t(nd.u), tb = ex->t(nd.v);
    bool none = false, monotone = false;
    classify(nd.b, none, monotone);
    if (!none && !monotone && nd.v - nd.u <= 1.0 / 16.0 && tb > ta && blurred(nd.b)) {
      // Expand f again on this node alone: its coefficients' rounding then scales with
      // the node, as an interval evaluation on it would.
      nd.e = expand(ta, tb, nd.b);
      if (nd.e < 0) {
        const std::size_t before = out.size();
        isolateIntervals(ray, ta, tb, firstOnly, out);
        if (firstOnly && out.size() > before) return;
        continue;
      }
      ex = &expansions[nd.e];
      nd.u = 0.0;
      nd.v = 1.0;
      classify(nd.b, none, monotone);
    }
    if (none) continue;
    if (monotone) {  // strictly monotone: one root iff the signs differ
      if (nd.su * nd.sv < 0 &&
          emit(refine(ray, ta, tb, nd.su, guess(*ex, nd.u, nd.v, nd.su, nd.b[0].mid(), nd.b[N].mid())))) {
        return;
      }
      continue;
    }
    const double m = 0.5 * (nd.u + nd.v);
    if (tb - ta <= tol || m <= nd.u || m >= nd.v) {
      if (nd.su * nd.sv < 0) {
        if (emit(refine(ray, ta, tb, nd.su))) return;
      } else if (nd.su != 0 && nd.sv != 0) {
        if (emit(0.5 * (ta + tb))) return;  // a tangent (double) root
      }
      continue;
    }
    // de Casteljau at the midpoint: the two halves' Bernstein coefficients.
    Node<N> left{nd.u, m, nd.su, 0, false, nd.e, {}};
    Node<N> right{m, nd.v, 0, nd.sv, false, nd.e, {}};
    Bern w = nd.b;
    left.b[0] = w[0];
    right.b[N] = w[N];
    for (int r = 1; r <= N; ++r) {
      for (int i = 0; i + r <= N; ++i) w[i] = midpoint(w[i], w[i + 1]);
      left.b[r] = w[0];
      right.b[N - r] = w[N - r];
    }
    const int sm = signAt(*ex, m, w[0]);
    left.sv = right.su = sm;
    stack.push_back(right);
    if (sm == 0) stack.push_back({m, m, 0, 0, true, nd.e, {}});
    stack.push_back(left);
  }
}

}  // namespace smurf::detail
