// Polyline helpers (see polyline.h).

#include "polyline.h"

#include <algorithm>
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

}  // namespace smurf::detail
