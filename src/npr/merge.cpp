// Joining stroke fragments (see merge.h).

#include "merge.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "polyline.h"

namespace smurf::detail {

namespace {

// The unit direction in which a stroke leaves through one end (end 0: its first point, 1:
// its last), from the first point `reach` pixels inside it (or, for a shorter stroke, its
// other end) to the end; zero for a stroke of one point.
Point2 outward(const Stroke& s, int end, double reach) {
  const auto& p = s.points;
  const std::size_t n = p.size();
  const Point2 tip = end == 0 ? p.front() : p.back();
  Point2 direction{0.0, 0.0};
  for (std::size_t k = 1; k < n; ++k) {
    const Point2 q = end == 0 ? p[k] : p[n - 1 - k];
    const double dx = tip.first - q.first, dy = tip.second - q.second, l = std::hypot(dx, dy);
    if (l > 0.0) direction = {dx / l, dy / l};
    if (l >= reach) break;
  }
  return direction;
}

}  // namespace

void mergeFragments(std::vector<Stroke>& strokes, double gap, double maxTurnDegrees) {
  const std::size_t n = strokes.size();
  if (n < 2 || !(gap > 0.0)) return;
  const double minDot = std::cos(maxTurnDegrees * 3.14159265358979323846 / 180.0);
  // Ends in a hash grid of cells `gap` wide; end e = 2 stroke + (0 front, 1 back).
  auto cellOf = [&](const Point2& p) {
    return std::pair<long, long>(long(std::floor(p.first / gap)), long(std::floor(p.second / gap)));
  };
  auto key = [](long x, long y) { return (std::uint64_t(std::uint32_t(x)) << 32) | std::uint32_t(y); };
  auto tipOf = [&](std::size_t e) { return e % 2 == 0 ? strokes[e / 2].points.front() : strokes[e / 2].points.back(); };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  for (std::size_t e = 0; e < 2 * n; ++e) {
    if (strokes[e / 2].points.size() < 2) continue;
    const auto [cx, cy] = cellOf(tipOf(e));
    grid[key(cx, cy)].push_back(e);
  }
  struct Pair {
    double distance;
    std::size_t a, b;
  };
  std::vector<Pair> pairs;
  for (std::size_t e = 0; e < 2 * n; ++e) {
    const Stroke& s = strokes[e / 2];
    if (s.points.size() < 2) continue;
    const Point2 tip = tipOf(e), out = outward(s, int(e % 2), 2.0 * gap);
    const auto [cx, cy] = cellOf(tip);
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dx = -1; dx <= 1; ++dx) {
        const auto it = grid.find(key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (std::size_t f : it->second) {
          if (f <= e || f / 2 == e / 2 || strokes[f / 2].kind != s.kind) continue;
          const Point2 other = tipOf(f);
          const double d = std::hypot(other.first - tip.first, other.second - tip.second);
          if (d > gap) continue;
          // The two leave the junction in opposite directions: one continues the other.
          const Point2 back = outward(strokes[f / 2], int(f % 2), 2.0 * gap);
          if (-(out.first * back.first + out.second * back.second) < minDot) continue;
          pairs.push_back({d, e, f});
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.distance != y.distance ? x.distance < y.distance : x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  // link[e]: the end e is joined to (each end once; a chain joined back to its start is
  // closed, which the walk below finds).
  constexpr std::size_t kFree = std::size_t(-1);
  std::vector<std::size_t> link(2 * n, kFree);
  for (const Pair& p : pairs) {
    if (link[p.a] != kFree || link[p.b] != kFree) continue;
    link[p.a] = p.b;
    link[p.b] = p.a;
  }
  // Walk each chain from a free end (or, for a closed one, from anywhere) and concatenate.
  std::vector<char> used(n, 0);
  std::vector<Stroke> out;
  auto append = [](Stroke& to, const Stroke& from, bool reversed) {
    const std::size_t m = from.points.size();
    const bool widths = !from.widths.empty() || !to.widths.empty();
    if (widths && to.widths.empty()) to.widths.assign(to.points.size(), 1.0);
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = reversed ? m - 1 - k : k;
      to.points.push_back(from.points[i]);
      if (!from.world.empty()) to.world.push_back(from.world[i]);
      if (widths) to.widths.push_back(from.widths.empty() ? 1.0 : from.widths[i]);
    }
  };
  auto walk = [&](std::size_t start, std::size_t enterEnd) {
    Stroke merged{strokes[start].kind, {}, {}, {}};
    std::size_t s = start, in = enterEnd;  // enter stroke s through its end `in`
    for (;;) {
      used[s] = 1;
      append(merged, strokes[s], in == 1);
      const std::size_t leave = 2 * s + (1 - in);
      const std::size_t next = link[leave];
      if (next == kFree || used[next / 2]) {
        if (next != kFree) merged.points.push_back(merged.points.front());  // closed: back to the start
        if (next != kFree && !merged.world.empty()) merged.world.push_back(merged.world.front());
        if (next != kFree && !merged.widths.empty()) merged.widths.push_back(merged.widths.front());
        break;
      }
      s = next / 2;
      in = next % 2;
    }
    return merged;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (used[i]) continue;
    if (strokes[i].points.size() < 2) {
      used[i] = 1;
      out.push_back(std::move(strokes[i]));
      continue;
    }
    // Go back to the chain's free end first (none for a closed chain: start here).
    std::size_t s = i, in = 0;
    for (std::size_t steps = 0; steps < n; ++steps) {
      const std::size_t before = link[2 * s + in];
      if (before == kFree || before / 2 == i) break;
      s = before / 2;
      in = 1 - before % 2;
    }
    out.push_back(walk(s, in));
  }
  strokes = std::move(out);
}

void smoothKinds(const std::vector<std::pair<double, double>>& points, std::vector<StrokeKind>& kinds, double minRun) {
  struct Run {
    std::size_t begin, end;
    double length;
  };
  std::vector<Run> runs;
  for (;;) {
    runs.clear();
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      const double step = k == 0 ? 0.0 : std::hypot(points[k].first - points[k - 1].first, points[k].second - points[k - 1].second);
      if (runs.empty() || kinds[k] != kinds[runs.back().begin]) runs.push_back({k, k, 0.0});
      runs.back().end = k + 1;
      runs.back().length += step;
    }
    if (runs.size() < 2) return;
    std::size_t shortest = 0;
    for (std::size_t r = 1; r < runs.size(); ++r) {
      if (runs[r].length < runs[shortest].length) shortest = r;
    }
    if (runs[shortest].length >= minRun) return;
    const bool left = shortest > 0 && (shortest + 1 == runs.size() || runs[shortest - 1].length >= runs[shortest + 1].length);
    const StrokeKind kind = kinds[runs[left ? shortest - 1 : shortest + 1].begin];
    std::fill(kinds.begin() + std::ptrdiff_t(runs[shortest].begin), kinds.begin() + std::ptrdiff_t(runs[shortest].end), kind);
  }
}

void finishOutlines(std::vector<Stroke>& strokes, const OutlineOptions& o) {
  mergeFragments(strokes, o.joinGap, kJoinTurn);
  std::erase_if(strokes, [&](const Stroke& s) {
    const bool wanted = s.kind == StrokeKind::Silhouette ? o.silhouettes : s.kind == StrokeKind::Boundary ? o.boundaries : true;
    if (!wanted) return true;
    const double length = polylineLength(s.points);
    const bool loop = s.points.size() > 2 && std::hypot(s.points.back().first - s.points.front().first,
                                                        s.points.back().second - s.points.front().second) <= o.joinGap;
    return length < o.minLength || (loop && length < o.minLoopLength);
  });
}

}  // namespace smurf::detail
