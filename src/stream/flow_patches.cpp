// A stream surface's points from strips of pre-integrated streamlines (see flow_patches.h).

#include "flow_patches.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "flow_states.h"

namespace smurf::detail {

namespace {
// The two checking streamlines, on [-1, 1]: between the middle nodes and between the first
// and second, where the error of interpolating at Chebyshev-Lobatto points, (1 - x^2) U'(x)
// times a derivative, is largest and about half of that.
double checkPoint(int k) {
  const int n = FlowPatches::kDegree;
  return -std::cos(std::numbers::pi * (k == 0 ? 0.5 * n + 0.5 : 1.5) / n);
}
constexpr double kSeedStep = 1e-5;  // the seed curve's tangent: a central difference
}  // namespace

FlowPatches::FlowPatches(const VectVolData& field, std::function<Vec3(double)> seed, double maxTime,
                         const IntegrationOptions& options)
    : field_(field), seed_(std::move(seed)), maxTime_(maxTime), options_(options),
      valueTolerance_(kValueTolerance * options.tolerance * field.bounds().diagonal()) {
  constexpr int n = kDegree;
  for (int k = 0; k <= n; ++k) {
    nodes_[k] = k == 0 ? -1.0 : k == n ? 1.0 : -std::cos(std::numbers::pi * k / n);
    weights_[k] = (k % 2 ? -1.0 : 1.0) * (k == 0 || k == n ? 0.5 : 1.0);
  }
  for (int i = 0; i <= n; ++i) {
    double diagonal = 0.0;
    for (int j = 0; j <= n; ++j) {
      if (i == j) continue;
      diff_[i][j] = weights_[j] / weights_[i] / (nodes_[i] - nodes_[j]);
      diagonal -= diff_[i][j];
    }
    diff_[i][i] = diagonal;  // the derivative of a constant is zero
  }
}

FlowPatches::~FlowPatches() = default;

std::size_t FlowPatches::linesIntegrated() const {
  std::lock_guard lock(mutex_);
  return integrated_;
}

std::size_t FlowPatches::stripsBuilt() const {
  std::lock_guard lock(mutex_);
  return strips_.size();
}

const FlowPatches::Line* FlowPatches::line(double s) const {
  auto& slot = lines_[s];
  if (slot) return slot.get();
  slot = std::make_unique<Line>();
  const Vec3 x0 = seed_(s);
  if (!field_.contains(x0)) return slot.get();
  std::vector<FlowState> states;
  traceFlowStates(field_, x0, nullptr, maxTime_, options_, states);
  ++integrated_;
  slot->states.reserve(states.size());
  for (const FlowState& f : states) {
    const auto j = field_.sample(f.x);
    if (!j) break;
    const auto& J = j->jacobian;
    slot->states.push_back({f.t, f.x, f.v, Vec3(glm::dot(J[0], f.v), glm::dot(J[1], f.v), glm::dot(J[2], f.v))});
  }
  if (!slot->states.empty()) slot->end = slot->states.back().t;
  return slot.get();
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
  constexpr int n = kDegree;
  std::array<Vec3, n + 1> x, d;
  for (int k = 0; k <= n; ++k) x[k] = strip.nodes[k]->at(t);
  for (int i = 0; i <= n; ++i) {
    Vec3 sum(0.0);
    for (int j = 0; j <= n; ++j) sum += diff_[i][j] * x[j];
    d[i] = sum;
  }
  const double half = 0.5 * (strip.b - strip.a), xi = (s - 0.5 * (strip.a + strip.b)) / half;
  // The barycentric formula (second form): stable up to the nodes, exact on them.
  double den = 0.0;
  Vec3 num(0.0), dnum(0.0);
  for (int k = 0; k <= n; ++k) {
    if (xi == nodes_[k]) return {x[k], d[k] / half};
    const double c = weights_[k] / (xi - nodes_[k]);
    den += c;
    num += c * x[k];
    dnum += c * d[k];
  }
  return {num / den, dnum / (den * half)};
}

const FlowPatches::Strip* FlowPatches::build(double a, double b, int depth) const {
  constexpr int n = kDegree;
  auto strip = std::make_unique<Strip>();
  strip->a = a;
  strip->b = b;
  strip->depth = depth;
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  double good = maxTime_;
  for (int k = 0; k <= n; ++k) {
    const Line* l = line(k == 0 ? a : k == n ? b : mid + half * nodes_[k]);
    strip->nodes[k] = l;
    good = std::min(good, l->end);
    strip->reach = std::max(strip->reach, l->end);
  }
  std::vector<FlowState> states;
  for (int c = 0; c < 2 && good >= 0.0; ++c) {
    const double s = mid + half * checkPoint(c);
    const Vec3 x0 = seed_(s);
    if (!field_.contains(x0)) {
      good = -1.0;
      break;
    }
    const Vec3 w0 = (seed_(s + kSeedStep) - seed_(s - kSeedStep)) / (2.0 * kSeedStep);
    traceFlowStates(field_, x0, &w0, maxTime_, options_, states);
    ++integrated_;
    if (!states.empty()) strip->reach = std::max(strip->reach, states.back().t);
    double passed = -1.0;  // the last time the check agrees up to
    bool failed = false;
    for (const FlowState& f : states) {
      if (f.t > good) break;
      const Point p = evaluate(*strip, s, f.t);
      if (glm::length(p.x - f.x) > valueTolerance_ || glm::length(p.dxds - f.w) > kTangentTolerance * glm::length(f.w)) {
        failed = true;
        break;
      }
      passed = f.t;
    }
    // Agreeing to the end of the nodes' common time: the strip answers up to it.
    if (!failed && !states.empty() && states.back().t >= good) passed = good;
    good = std::min(good, passed);
  }
  strip->good = good;
  strips_.push_back(std::move(strip));
  return strips_.back().get();
}

const FlowPatches::Strip* FlowPatches::child(const Strip* parent, int side) const {
  std::atomic<const Strip*>& slot = parent ? parent->half[side] : root_;
  if (const Strip* s = slot.load(std::memory_order_acquire)) return s;
  std::lock_guard lock(mutex_);
  const Strip* s = slot.load(std::memory_order_relaxed);
  if (!s) {
    if (!parent) {
      s = build(0.0, 1.0, 0);
    } else {
      const double mid = 0.5 * (parent->a + parent->b);
      s = side == 0 ? build(parent->a, mid, parent->depth + 1) : build(mid, parent->b, parent->depth + 1);
    }
    slot.store(s, std::memory_order_release);
  }
  return s;
}

std::optional<FlowPatches::Point> FlowPatches::at(double s, double t) const {
  if (!(s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= maxTime_)) return std::nullopt;
  const Strip* strip = child(nullptr, 0);
  for (;;) {
    if (t <= strip->good) return evaluate(*strip, s, t);
    if (strip->depth == kMaxDepth || (strip->depth >= kDepthPastEnds && t > strip->reach)) return std::nullopt;
    strip = child(strip, s < 0.5 * (strip->a + strip->b) ? 0 : 1);
  }
}

}  // namespace smurf::detail
