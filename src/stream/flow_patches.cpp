// A stream surface's points from strips of pre-integrated streamlines (see flow_patches.h).

#include "flow_patches.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "flow_states.h"

namespace smurf::detail {

namespace {
// The two checking streamlines of degree n, on [-1, 1]: between the middle nodes and between
// the first and second (for n = 2: the other side of the middle), where the error of
// interpolating at Chebyshev-Lobatto points, (1 - x^2) U'(x) times a derivative, is largest and
// about half of that.
double checkPoint(int k, int n) {
  const double middle = -std::cos(std::numbers::pi * (0.5 * n + 0.5) / n);
  return k == 0 ? middle : n == 2 ? -middle : -std::cos(std::numbers::pi * 1.5 / n);
}
constexpr double kSeedStep = 1e-5;  // the seed curve's tangent: a central difference
}  // namespace

FlowPatches::FlowPatches(const VectVolData& field, std::function<Vec3(double)> seed, double maxTime,
                         const IntegrationOptions& options)
    : field_(field), seed_(std::move(seed)), maxTime_(maxTime), options_(options),
      valueTolerance_(kValueTolerance * options.tolerance * field.bounds().diagonal()) {
  for (int level = 0; level < 3; ++level) {
    Grid& g = grids_[level];
    const int n = kDegrees[level];
    for (int k = 0; k <= n; ++k) {
      // The same doubles as the highest degree's points (k * 8 / n of them): nested lines.
      const int of8 = k * kDegree / n;
      g.nodes[k] = of8 == 0 ? -1.0 : of8 == kDegree ? 1.0 : -std::cos(std::numbers::pi * of8 / kDegree);
      g.weights[k] = (k % 2 ? -1.0 : 1.0) * (k == 0 || k == n ? 0.5 : 1.0);
    }
    for (int i = 0; i <= n; ++i) {
      double diagonal = 0.0;
      for (int j = 0; j <= n; ++j) {
        if (i == j) continue;
        g.diff[i][j] = g.weights[j] / g.weights[i] / (g.nodes[i] - g.nodes[j]);
        diagonal -= g.diff[i][j];
      }
      g.diff[i][i] = diagonal;  // the derivative of a constant is zero
    }
  }
}

FlowPatches::~FlowPatches() = default;

std::size_t FlowPatches::linesIntegrated() const { return integrated_.load(); }

std::size_t FlowPatches::stripsBuilt() const { return strips_.load(); }

std::size_t FlowPatches::bytesKept() const {
  std::lock_guard lock(linesMutex_);
  std::size_t bytes = 0;
  for (const auto& [s, l] : lines_) bytes += l->states.size() * sizeof(State);
  return bytes;
}

// Integrated outside the lock: two strips built at once may both integrate a line they share,
// and the first kept is the same as the other (the integration depends on s alone).
const FlowPatches::Line* FlowPatches::line(double s) const {
  {
    std::lock_guard lock(linesMutex_);
    if (const auto it = lines_.find(s); it != lines_.end()) return it->second.get();
  }
  auto made = std::make_unique<Line>();
  const Vec3 x0 = seed_(s);
  if (field_.contains(x0)) {
    std::vector<FlowState> states;
    traceFlowStates(field_, x0, nullptr, maxTime_, options_, states);
    ++integrated_;
    made->states.reserve(states.size());
    for (const FlowState& f : states) {
      const auto j = field_.sample(f.x);
      if (!j) break;
      const auto& J = j->jacobian;
      made->states.push_back({f.t, f.x, f.v, Vec3(glm::dot(J[0], f.v), glm::dot(J[1], f.v), glm::dot(J[2], f.v))});
    }
    if (!made->states.empty()) made->end = made->states.back().t;
  }
  std::lock_guard lock(linesMutex_);
  return lines_.try_emplace(s, std::move(made)).first->second.get();
}

// The quintic Hermite interpolant of the streamline's states (x, v, dv/dt at both ends of the
// step around t): its error is of the sixth order in the step, as the integration's local error.
Vec3 FlowPatches::Line::at(double t) const {
  const auto& S = states;
  if (S.size() == 1) return S[0].x;
  const auto it = std::upper_bound(S.begin(), S.end(), t, [](double u, const auto& s) { return u < s.t; });
  const std::size_t i = std::min<std::size_t>(it == S.begin() ? 0 : std::size_t(it - S.begin()) - 1, S.size() - 2);
  const auto &p = S[i], &q = S[i + 1];
  const double h = q.t - p.t, u = (t - p.t) / h;
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double h0 = 1 - 10 * u3 + 15 * u4 - 6 * u5, h1 = u - 6 * u3 + 8 * u4 - 3 * u5;
  const double h2 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5), h3 = 0.5 * (u3 - 2 * u4 + u5);
  const double h4 = -4 * u3 + 7 * u4 - 3 * u5, h5 = 10 * u3 - 15 * u4 + 6 * u5;
  return h0 * p.x + (h1 * h) * p.v + (h2 * h * h) * p.a + (h3 * h * h) * q.a + (h4 * h) * q.v + h5 * q.x;
}

FlowPatches::Point FlowPatches::evaluate(const Strip& strip, double s, double t) const {
  const Grid& g = grids_[strip.level];
  const int n = kDegrees[strip.level];
  // The points relative to the first: the sums below then cancel the strip's variation, not
  // the points' distance from the origin (a strip 1e-4 wide varies by 1e-4 across).
  std::array<Vec3, kDegree + 1> x;
  const Vec3 origin = strip.nodes[0]->at(t);
  x[0] = Vec3(0.0);
  for (int k = 1; k <= n; ++k) x[k] = strip.nodes[k]->at(t) - origin;
  const double half = 0.5 * (strip.b - strip.a), xi = (s - 0.5 * (strip.a + strip.b)) / half;
  // Within 1e-4 of a node (of [-1, 1]), the derivative at the nodes by the differentiation
  // matrix, interpolated (the formula below divides differences that vanish there).
  int near = -1;
  for (int k = 0; k <= n; ++k) near = std::fabs(xi - g.nodes[k]) < 1e-4 ? k : near;
  std::array<Vec3, kDegree + 1> d;
  if (near >= 0) {
    for (int i = 0; i <= n; ++i) {
      Vec3 sum(0.0);
      for (int j = 0; j <= n; ++j) sum += g.diff[i][j] * x[j];
      d[i] = sum;
    }
    if (xi == g.nodes[near]) return {origin + x[near], d[near] / half};
  }
  // The barycentric formula (second form): stable up to the nodes.
  std::array<double, kDegree + 1> c;
  double den = 0.0;
  Vec3 num(0.0);
  for (int k = 0; k <= n; ++k) {
    c[k] = g.weights[k] / (xi - g.nodes[k]);
    den += c[k];
    num += c[k] * x[k];
  }
  const Vec3 p = num / den;
  Vec3 dnum(0.0);
  if (near >= 0) {
    for (int k = 0; k <= n; ++k) dnum += c[k] * d[k];
  } else {  // p' = sum c_k (p - x_k) / (xi - x_k) / sum c_k
    for (int k = 0; k <= n; ++k) dnum += (c[k] / (xi - g.nodes[k])) * (p - x[k]);
  }
  return {origin + p, dnum / (den * half)};
}

std::unique_ptr<const FlowPatches::Strip> FlowPatches::build(double a, double b, int depth, int firstLevel) const {
  auto strip = std::make_unique<Strip>();
  strip->a = a;
  strip->b = b;
  strip->depth = depth;
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  std::vector<FlowState> states;
  struct Reach {
    double good, tangent;  // the times the strip answers up to, for x and for dx/ds (-1: none)
  };
  // The strip's nodes at a degree (their lines shared between the degrees): the time all of
  // them reach.
  auto setNodes = [&](int level) {
    const int n = kDegrees[level];
    strip->level = level;
    double cap = maxTime_;
    for (int k = 0; k <= n; ++k) {
      const Line* l = line(k == 0 ? a : k == n ? b : mid + half * grids_[level].nodes[k]);
      strip->nodes[k] = l;
      cap = std::min(cap, l->end);
      strip->reach = std::max(strip->reach, l->end);
    }
    return cap;
  };
  // The strip at a degree, checked; `cap`: the time all its nodes' lines reach.
  auto tryLevel = [&](int level, double& cap) {
    const int n = kDegrees[level];
    cap = setNodes(level);
    Reach r{cap, cap};
    for (int c = 0; c < 2 && r.good >= 0.0; ++c) {
      const double s = mid + half * checkPoint(c, n);
      const Vec3 x0 = seed_(s);
      if (!field_.contains(x0)) return Reach{-1.0, -1.0};
      const Vec3 w0 = (seed_(s + kSeedStep) - seed_(s - kSeedStep)) / (2.0 * kSeedStep);
      traceFlowStates(field_, x0, &w0, maxTime_, options_, states);
      ++integrated_;
      if (!states.empty()) strip->reach = std::max(strip->reach, states.back().t);
      // The last times the check agrees up to, in x and in dx/ds.
      double passed = -1.0, tangentPassed = -1.0;
      bool failed = false, tangentFailed = false;
      for (const FlowState& f : states) {
        if (f.t > r.good) break;
        const Point p = evaluate(*strip, s, f.t);
        if (glm::length(p.x - f.x) > valueTolerance_) {
          failed = true;
          break;
        }
        passed = f.t;
        tangentFailed = tangentFailed || glm::length(p.dxds - f.w) > kTangentTolerance * glm::length(f.w);
        if (!tangentFailed) tangentPassed = f.t;
      }
      // Agreeing to the end of the nodes' common time: the strip answers up to it.
      const bool whole = !failed && !states.empty() && states.back().t >= r.good;
      if (whole) passed = r.good;
      if (whole && !tangentFailed) tangentPassed = r.good;
      r.good = std::min(r.good, passed);
      r.tangent = std::min({r.tangent, tangentPassed, r.good});
    }
    return r;
  };
  // The lowest degree that answers (x) as long as any tried; a degree that answers as long as
  // its nodes' lines reach ends the search.
  int best = firstLevel;
  Reach bestReach{-2.0, -2.0};
  for (int level = firstLevel; level < 3; ++level) {
    double cap = 0.0;
    const Reach r = tryLevel(level, cap);
    if (r.good > bestReach.good) {
      best = level;
      bestReach = r;
    }
    if (r.good >= cap) break;
  }
  if (best != strip->level) (void)setNodes(best);  // back to its nodes (their lines are kept)
  strip->good = bestReach.good;
  strip->tangent = bestReach.tangent;
  ++strips_;
  return strip;
}

const FlowPatches::Strip* FlowPatches::child(const Strip* parent, int side) const {
  std::atomic<const Strip*>& slot = parent ? parent->half[side] : rootReady_;
  if (const Strip* s = slot.load(std::memory_order_acquire)) return s;
  std::lock_guard lock(parent ? parent->building[side] : rootMutex_);
  if (const Strip* s = slot.load(std::memory_order_relaxed)) return s;
  std::unique_ptr<const Strip>& owner = parent ? parent->owned[side] : root_;
  if (!parent) {
    owner = build(0.0, 1.0, 0, 0);
  } else {
    const double mid = 0.5 * (parent->a + parent->b);
    const int first = std::max(parent->level - 1, 0);
    owner = side == 0 ? build(parent->a, mid, parent->depth + 1, first) : build(mid, parent->b, parent->depth + 1, first);
  }
  slot.store(owner.get(), std::memory_order_release);
  return owner.get();
}

std::optional<FlowPatches::Point> FlowPatches::at(double s, double t) const {
  if (!(s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= maxTime_)) return std::nullopt;
  const Strip* strip = child(nullptr, 0);
  for (;;) {
    if (t <= strip->good) {
      Point p = evaluate(*strip, s, t);
      p.tangentChecked = t <= strip->tangent;
      return p;
    }
    if (strip->depth == kMaxDepth || (strip->depth >= kDepthPastEnds && t > strip->reach)) return std::nullopt;
    strip = child(strip, s < 0.5 * (strip->a + strip->b) ? 0 : 1);
  }
}

}  // namespace smurf::detail
