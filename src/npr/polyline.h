#pragma once
// Polyline helpers shared by the line-art paths (internal).

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace smurf::detail {

// Chains undirected edges (pairs of point ids, each id on at most a few edges) into
// polylines of ids; a closed loop ends with its first id again.
std::vector<std::vector<std::uint32_t>> chainEdges(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges);

using Point2 = std::pair<double, double>;

// The length of a polyline in the picture (pixels).
double polylineLength(const std::vector<Point2>& line);

// Douglas-Peucker: the points of `line` to keep so that no dropped point lies farther than
// `tolerance` from the kept polyline (the ends are always kept; at least two points stay).
std::vector<Point2> simplify(const std::vector<Point2>& line, double tolerance);

// Greedy pen-travel order: starting at `pen`, repeatedly the nearest unused end of a
// polyline (front or back; back means drawn reversed) from where the last one ended.
// `ends[i]` = (front, back) of polyline i. Returns (index, reversed) in drawing order; a
// grid over the ends keeps each search local.
std::vector<std::pair<std::size_t, bool>> penTravelOrder(const std::vector<std::pair<Point2, Point2>>& ends,
                                                          Point2 pen = {0.0, 0.0});

}  // namespace smurf::detail
