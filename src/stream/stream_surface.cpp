// Stream surfaces by an advancing front (see stream_surface.h).

#include "smurf/stream/stream_surface.h"

#include <algorithm>
#include <cmath>

#include "smurf/core/error.h"

namespace smurf {

SeedCurve SeedCurve::line(const Vec3& a, const Vec3& b) {
  return SeedCurve{[a, b](double s) { return a + s * (b - a); }};
}

SeedCurve SeedCurve::polyline(std::vector<Vec3> points) {
  if (points.size() < 2) throw InvalidArgument("SeedCurve::polyline: needs at least 2 points");
  std::vector<double> at(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (!isFinite(points[i]) || !isFinite(points[i - 1])) throw InvalidArgument("SeedCurve::polyline: points must be finite");
    at[i] = at[i - 1] + glm::length(points[i] - points[i - 1]);
  }
  if (!(at.back() > 0.0)) throw InvalidArgument("SeedCurve::polyline: the points have no length");
  for (double& a : at) a /= at.back();
  return SeedCurve{[points = std::move(points), at = std::move(at)](double s) {
    s = std::clamp(s, 0.0, 1.0);
    const std::size_t i = std::min<std::size_t>(
        std::size_t(std::upper_bound(at.begin(), at.end(), s) - at.begin()), at.size() - 1);
    const std::size_t k = i == 0 ? 1 : i;
    const double f = at[k] > at[k - 1] ? (s - at[k - 1]) / (at[k] - at[k - 1]) : 0.0;
    return points[k - 1] + f * (points[k] - points[k - 1]);
  }};
}

namespace {

struct Particle {
  double s;
  Vec3 x;
  std::uint32_t vertex = 0;
  // Left the domain: x is its exit point (on the boundary) at time `time`; it stays on the
  // front, fixed there, while a neighbour still moves (see withoutExited).
  bool exited = false;
  double time = 0.0;
  bool anchored = false;  // exited earlier and kept as the front's end at the boundary
};

// A front: particles sorted by s, and torn[i] for the link between i and i + 1.
struct Front {
  std::vector<Particle> p;
  std::vector<bool> torn;
};

class Builder {
 public:
  Builder(const VectVolData& field, const SeedCurve& seed, const StreamSurfaceOptions& o)
      : field_(field), seed_(seed), o_(o) {}

  StreamSurface run() {
    const double dt = o_.timeStep;  // fixed time lines, or 0: adaptive (below)
    Front front;
    for (int i = 0; i < o_.seeds; ++i) {
      const double s = double(i) / (o_.seeds - 1);
      const Vec3 x = seed_.at(s);
      if (!isFinite(x)) throw InvalidArgument("buildStreamSurface: the seed curve is not finite at s = " + std::to_string(s));
      if (!field_.contains(x) || !field_.value(x)) {
        if (!front.p.empty()) front.torn.back() = true;  // a gap in the seed curve's part inside
        ++out_.stopped;
        continue;
      }
      front.p.push_back({s, x, vertex(x, s, 0.0)});
      front.torn.push_back(false);
    }
    if (!front.torn.empty()) front.torn.pop_back();  // one link fewer than particles
    if (front.p.empty()) throw InvalidArgument("buildStreamSurface: the seed curve lies outside the field's domain");
    double spacing = 0.0;
    for (std::size_t i = 0; i + 1 < front.p.size(); ++i) spacing = std::max(spacing, glm::length(front.p[i + 1].x - front.p[i].x));
    maxEdge_ = o_.maxEdge > 0.0 ? o_.maxEdge : 1.5 * spacing;
    if (!(maxEdge_ > 0.0)) throw InvalidArgument("buildStreamSurface: the seed curve has no length inside the domain");
    minEdge_ = o_.minEdge > 0.0 ? o_.minEdge : maxEdge_ / 4.0;
    maxAngle_ = o_.maxAngle * 3.14159265358979323846 / 180.0;
    double t = 0.0;
    for (int k = 1; t < o_.maxTime && !front.p.empty(); ++k) {
      double next = std::min(o_.maxTime, k * dt);
      if (!(o_.timeStep > 0.0)) {
        // Adaptive: the fastest particle of the front moves about maxEdge to the next time
        // line (near-isotropic triangles), with at least 10 time lines over maxTime.
        double speed = 0.0;
        for (const Particle& p : front.p) {
          if (const auto v = field_.value(p.x)) speed = std::max(speed, glm::length(*v));
        }
        const double step = speed > 0.0 ? maxEdge_ / speed : o_.maxTime;
        next = std::min(o_.maxTime, t + std::clamp(step, 1e-6 * o_.maxTime, 0.1 * o_.maxTime));
      }
      Front ahead = advance(front, next - t, t);
      refine(ahead, next);
      for (Particle& q : ahead.p) {
        if (!q.anchored) q.vertex = vertex(q.x, q.s, q.exited ? q.time : next);
      }
      strip(front, ahead);
      front = withoutExited(std::move(ahead));
      t = next;
    }
    return std::move(out_);
  }

 private:
  std::uint32_t vertex(const Vec3& x, double s, double t) {
    out_.mesh.positions.push_back(x);
    out_.s.push_back(s);
    out_.t.push_back(t);
    return std::uint32_t(out_.mesh.positions.size() - 1);
  }

  // Every particle one time step on; those that stop early leave the front, and the link
  // over them is torn when their neighbours cannot be joined later. A particle that leaves the
  // domain stays for this step at its exit point (advect stops it on the boundary), so that
  // the surface reaches the boundary rather than ending a whole step short of it.
  Front advance(const Front& front, double step, double now) {
    Front ahead;
    bool tornSince = false;  // a torn link since the last survivor
    for (std::size_t i = 0; i < front.p.size(); ++i) {
      if (i > 0 && front.torn[i - 1]) tornSince = true;
      if (front.p[i].exited) {  // an exit point the front still ends at: it stays where it is
        if (!ahead.p.empty()) ahead.torn.push_back(tornSince);
        ahead.p.push_back(front.p[i]);
        ahead.p.back().anchored = true;
        tornSince = false;
        continue;
      }
      const FlowEnd e = smurf::advect(field_, front.p[i].x, step, o_.integration);
      if (e.stop != StopReason::Time) ++out_.stopped;
      const bool exited = e.stop == StopReason::LeftDomain && e.time > 0.0;
      if (e.stop != StopReason::Time && !exited) continue;
      if (!ahead.p.empty()) ahead.torn.push_back(tornSince);
      ahead.p.push_back({front.p[i].s, e.position, 0, exited, now + e.time});
      tornSince = false;
    }
    return ahead;
  }

  // The front after a strip: a particle that exited the domain stays (fixed, at its exit
  // point) while a neighbour across an untorn link still moves, so that the streamlines
  // inserted between them later fill the wedge between that neighbour and the boundary; then
  // it leaves.
  static Front withoutExited(Front f) {
    const std::size_t n = f.p.size();
    auto live = [&](std::size_t i, std::size_t j) { return !f.torn[std::min(i, j)] && !f.p[j].exited; };
    Front kept;
    bool tornSince = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0 && f.torn[i - 1]) tornSince = true;
      if (f.p[i].exited && !(i > 0 && live(i, i - 1)) && !(i + 1 < n && live(i, i + 1))) continue;
      if (!kept.p.empty()) kept.torn.push_back(tornSince);
      kept.p.push_back(f.p[i]);
      tornSince = false;
    }
    return kept;
  }

  // Inserts streamlines (from the seed curve, integrated to `time`) where neighbours are
  // farther apart than maxEdge, tears where that cannot help, removes where the front
  // converges.
  void refine(Front& f, double time) {
    // The angle at particle k between its front segments (0 at the front's ends and tears).
    auto bend = [&](std::size_t k) {
      if (k == 0 || k + 1 >= f.p.size() || f.torn[k - 1] || f.torn[k]) return 0.0;
      const Vec3 a = f.p[k].x - f.p[k - 1].x, b = f.p[k + 1].x - f.p[k].x;
      const double la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.0 && lb > 0.0)) return 0.0;
      return std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0));
    };
    for (std::size_t i = 0; i + 1 < f.p.size();) {
      const double d = glm::length(f.p[i + 1].x - f.p[i].x);
      const bool far = d > maxEdge_;
      const bool bent = d > 2.0 * minEdge_ && std::max(bend(i), bend(i + 1)) > maxAngle_;
      if (f.torn[i] || !(far || bent)) {
        ++i;
        continue;
      }
      const double s = 0.5 * (f.p[i].s + f.p[i + 1].s);
      if (f.p[i + 1].s - f.p[i].s < o_.minSeedGap || f.p.size() >= o_.maxStreamlines) {
        f.torn[i] = true;
        ++out_.tears;
        ++i;
        continue;
      }
      const Vec3 x0 = seed_.at(s);
      const FlowEnd e = field_.contains(x0) ? smurf::advect(field_, x0, time, o_.integration) : FlowEnd{x0, 0.0, 0.0, StopReason::LeftDomain};
      // A new streamline that leaves the domain before `time` joins at its exit point (this
      // fills the wedge between the boundary and a neighbour that stays inside); one that
      // stops otherwise parts the surface here.
      const bool exited = e.stop == StopReason::LeftDomain && e.time > 0.0;
      if (e.stop != StopReason::Time && !exited) {
        f.torn[i] = true;
        ++out_.tears;
        ++i;
        continue;
      }
      f.p.insert(f.p.begin() + std::ptrdiff_t(i) + 1, Particle{s, e.position, 0, exited, e.time});
      f.torn.insert(f.torn.begin() + std::ptrdiff_t(i) + 1, false);
      ++out_.inserted;  // and look at the left half again
    }
    for (std::size_t i = 1; i + 1 < f.p.size();) {
      const bool close = glm::length(f.p[i].x - f.p[i - 1].x) < minEdge_ || glm::length(f.p[i + 1].x - f.p[i].x) < minEdge_;
      // (A particle where the front bends is kept: removing it would cut the corner.)
      if (!f.torn[i - 1] && !f.torn[i] && close && glm::length(f.p[i + 1].x - f.p[i - 1].x) < 0.5 * maxEdge_ &&
          bend(i) < 0.5 * maxAngle_ && !f.p[i].exited) {
        f.p.erase(f.p.begin() + std::ptrdiff_t(i));
        f.torn.erase(f.torn.begin() + std::ptrdiff_t(i));
        ++out_.removed;
        continue;
      }
      ++i;
    }
  }

  // Triangles between two fronts, zipped in the order of s (a monotone merge, so the strip
  // is triangulated without overlaps and every front vertex is used by both strips it
  // bounds: no T-junctions). Triangles over a torn link of either front are left out.
  void strip(const Front& a, const Front& b) {
    if (a.p.empty() || b.p.empty()) return;
    auto tornIntervals = [](const Front& f) {
      std::vector<std::pair<double, double>> gaps;
      for (std::size_t i = 0; i < f.torn.size(); ++i) {
        if (f.torn[i]) gaps.emplace_back(f.p[i].s, f.p[i + 1].s);
      }
      return gaps;
    };
    const auto gaps = [&] {
      auto g = tornIntervals(a);
      const auto h = tornIntervals(b);
      g.insert(g.end(), h.begin(), h.end());
      return g;
    }();
    auto emit = [&](const Particle& p, const Particle& q, const Particle& r) {
      // (A boundary exit point kept on both fronts would close a triangle onto itself.)
      if (p.vertex == q.vertex || q.vertex == r.vertex || r.vertex == p.vertex) return;
      const double lo = std::min({p.s, q.s, r.s}), hi = std::max({p.s, q.s, r.s});
      for (const auto& [g0, g1] : gaps) {
        if (lo < g1 && hi > g0) return;  // overlaps a tear
      }
      // Wound so that the face normal follows dx/dt x dx/ds (v x the time-line tangent).
      out_.mesh.triangles.push_back({p.vertex, q.vertex, r.vertex});
    };
    std::size_t i = 0, j = 0;
    while (i + 1 < a.p.size() || j + 1 < b.p.size()) {
      const bool canA = i + 1 < a.p.size(), canB = j + 1 < b.p.size();
      if (canA && canB && a.p[i + 1].s == b.p[j + 1].s) {
        // The same streamline on both fronts: a quad, split along its shorter diagonal.
        const Particle &p = a.p[i], &q = a.p[i + 1], &r = b.p[j], &u = b.p[j + 1];
        if (glm::length(q.x - r.x) <= glm::length(u.x - p.x)) {
          emit(p, r, q);
          emit(q, r, u);
        } else {
          emit(p, r, u);
          emit(p, u, q);
        }
        ++i;
        ++j;
      } else if (canA && (!canB || a.p[i + 1].s < b.p[j + 1].s)) {
        emit(a.p[i], b.p[j], a.p[i + 1]);
        ++i;
      } else {
        emit(a.p[i], b.p[j], b.p[j + 1]);
        ++j;
      }
    }
  }

  const VectVolData& field_;
  const SeedCurve& seed_;
  StreamSurfaceOptions o_;
  double maxEdge_ = 0.0, minEdge_ = 0.0, maxAngle_ = 0.0;
  StreamSurface out_;
};

}  // namespace

StreamSurface buildStreamSurface(const VectVolData& field, const SeedCurve& seed,
                                 const StreamSurfaceOptions& options) {
  if (!seed.at) throw InvalidArgument("buildStreamSurface: the seed curve has no function");
  if (!(options.maxTime > 0.0) || !std::isfinite(options.maxTime)) {
    throw InvalidArgument("StreamSurfaceOptions.maxTime: must be positive and finite");
  }
  if (!(options.timeStep >= 0.0) || options.seeds < 2 || !(options.maxEdge >= 0.0) || !(options.minEdge >= 0.0) ||
      !(options.minSeedGap > 0.0)) {
    throw InvalidArgument("StreamSurfaceOptions: timeStep, maxEdge, minEdge >= 0, minSeedGap > 0, seeds >= 2");
  }
  if (options.timeStep > 0.0 && options.maxTime / options.timeStep > 1e6) {
    throw InvalidArgument("StreamSurfaceOptions: more than a million time lines (timeStep too small)");
  }
  return Builder(field, seed, options).run();
}

PolyData streamSurfacePolyData(const StreamSurface& surface) {
  PolyData out;
  out.points = surface.mesh.positions;
  out.triangles = surface.mesh.triangles;
  out.addArray("s", 1, surface.s);
  out.addArray("t", 1, surface.t);
  return out;
}

}  // namespace smurf
