// Polyline helpers (see polyline.h).

#include "polyline.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace smurf::detail {

std::vector<std::vector<std::uint32_t>> chainEdges(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
  std::multimap<std::uint32_t, std::size_t> at;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    at.emplace(edges[e].first, e);
    at.emplace(edges[e].second, e);
  }
  std::vector<bool> used(edges.size(), false);
  std::vector<std::vector<std::uint32_t>> chains;
  for (std::size_t e0 = 0; e0 < edges.size(); ++e0) {
    if (used[e0]) continue;
    used[e0] = true;
    std::vector<std::uint32_t> c{edges[e0].first, edges[e0].second};
    for (int side = 0; side < 2; ++side) {
      for (;;) {
        const std::uint32_t end = c.back();
        std::size_t next = edges.size();
        for (auto [it, stop] = at.equal_range(end); it != stop; ++it) {
          if (!used[it->second]) {
            next = it->second;
            break;
          }
        }
        if (next == edges.size()) break;
        used[next] = true;
        c.push_back(edges[next].first == end ? edges[next].second : edges[next].first);
      }
      std::reverse(c.begin(), c.end());
    }
    chains.push_back(std::move(c));
  }
  return chains;
}

double polylineLength(const std::vector<Point2>& line) {
  double l = 0.0;
  for (std::size_t k = 1; k < line.size(); ++k) {
    l += std::hypot(line[k].first - line[k - 1].first, line[k].second - line[k - 1].second);
  }
  return l;
}

std::vector<Point2> simplify(const std::vector<Point2>& line, double tolerance) {
  if (line.size() <= 2) return line;
  std::vector<char> keep(line.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, line.size() - 1}};
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    const double dx = line[b].first - line[a].first, dy = line[b].second - line[a].second;
    const double ll = dx * dx + dy * dy;
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double px = line[i].first - line[a].first, py = line[i].second - line[a].second;
      const double s = ll > 0.0 ? std::clamp((px * dx + py * dy) / ll, 0.0, 1.0) : 0.0;
      const double d = std::hypot(px - s * dx, py - s * dy);  // to the segment, not the line
      if (d > worst) {
        worst = d;
        at = i;
      }
    }
    if (worst > tolerance) {
      keep[at] = 1;
      todo.emplace_back(a, at);
      todo.emplace_back(at, b);
    }
  }
  std::vector<Point2> out;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (keep[i]) out.push_back(line[i]);
  }
  return out;
}

std::vector<std::pair<std::size_t, bool>> penTravelOrder(const std::vector<std::pair<Point2, Point2>>& ends, Point2 pen) {
  const std::size_t n = ends.size();
  std::vector<std::pair<std::size_t, bool>> order;
  if (n == 0) return order;
  double x0 = pen.first, x1 = pen.first, y0 = pen.second, y1 = pen.second;
  for (const auto& [a, b] : ends) {
    for (const Point2& p : {a, b}) {
      x0 = std::min(x0, p.first), x1 = std::max(x1, p.first);
      y0 = std::min(y0, p.second), y1 = std::max(y1, p.second);
    }
  }
  // About two ends per cell.
  const double cell = std::max(1e-9, std::sqrt(std::max((x1 - x0) * (y1 - y0), 1e-18) / double(n)));
  const int nx = std::max(1, int((x1 - x0) / cell) + 1), ny = std::max(1, int((y1 - y0) / cell) + 1);
  auto cx = [&](double x) { return std::clamp(int((x - x0) / cell), 0, nx - 1); };
  auto cy = [&](double y) { return std::clamp(int((y - y0) / cell), 0, ny - 1); };
  std::vector<std::vector<std::uint32_t>> grid(std::size_t(nx) * ny);  // end id = 2 i + (back)
  for (std::size_t i = 0; i < n; ++i) {
    grid[std::size_t(cy(ends[i].first.second)) * nx + cx(ends[i].first.first)].push_back(std::uint32_t(2 * i));
    grid[std::size_t(cy(ends[i].second.second)) * nx + cx(ends[i].second.first)].push_back(std::uint32_t(2 * i + 1));
  }
  std::vector<char> used(n, 0);
  const int maxRing = std::max(nx, ny);
  for (std::size_t k = 0; k < n; ++k) {
    const int px = cx(pen.first), py = cy(pen.second);
    double best = 1e300;
    std::uint32_t bestEnd = 0;
    for (int r = 0; r <= maxRing; ++r) {
      for (int y = py - r; y <= py + r; ++y) {
        if (y < 0 || y >= ny) continue;
        const bool edgeRow = y == py - r || y == py + r;
        for (int x = px - r; x <= px + r; x += edgeRow ? 1 : 2 * r) {
          if (x >= 0 && x < nx) {
            for (std::uint32_t e : grid[std::size_t(y) * nx + x]) {
              if (used[e / 2]) continue;
              const Point2& p = e % 2 ? ends[e / 2].second : ends[e / 2].first;
              const double d = std::hypot(p.first - pen.first, p.second - pen.second);
              if (d < best || (d == best && e < bestEnd)) {
                best = d;
                bestEnd = e;
              }
            }
          }
          if (r == 0) break;
        }
      }
      if (best <= r * cell) break;  // every end in a farther ring is at least r cells away
    }
    const std::size_t i = bestEnd / 2;
    used[i] = 1;
    order.emplace_back(i, bestEnd % 2 == 1);
    pen = bestEnd % 2 ? ends[i].first : ends[i].second;
  }
  return order;
}

}  // namespace smurf::detail
