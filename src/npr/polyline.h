#pragma once
// Polyline helpers shared by the line-art paths (internal).

#include <cstdint>
#include <utility>
#include <vector>

namespace smurf::detail {

// Chains undirected edges (pairs of point ids, each id on at most a few edges) into
// polylines of ids; a closed loop ends with its first id again.
std::vector<std::vector<std::uint32_t>> chainEdges(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges);

}  // namespace smurf::detail
