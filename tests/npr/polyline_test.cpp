// Polyline helpers behind the SVG output: simplification and pen-travel order.
#include <gtest/gtest.h>

#include <cmath>

#include "../src/core/random.h"
#include "npr/polyline.h"

namespace smurf::detail {
namespace {

double distanceToPolyline(const Point2& p, const std::vector<Point2>& line) {
  double best = 1e300;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double dx = line[i].first - line[i - 1].first, dy = line[i].second - line[i - 1].second;
    const double px = p.first - line[i - 1].first, py = p.second - line[i - 1].second;
    const double ll = dx * dx + dy * dy;
    const double s = ll > 0.0 ? std::clamp((px * dx + py * dy) / ll, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(px - s * dx, py - s * dy));
  }
  return best;
}

TEST(Polyline, SimplifyStaysWithinTheTolerance) {
  SplitMix64 rng(3);
  std::vector<Point2> wiggle;
  for (int i = 0; i < 500; ++i) wiggle.emplace_back(0.2 * i, 3.0 * std::sin(0.05 * i) + 0.04 * (rng.uniform() - 0.5));
  for (double tol : {0.01, 0.05, 0.5}) {
    const auto kept = simplify(wiggle, tol);
    EXPECT_EQ(kept.front(), wiggle.front());
    EXPECT_EQ(kept.back(), wiggle.back());
    EXPECT_LT(kept.size(), wiggle.size());
    for (const Point2& p : wiggle) EXPECT_LE(distanceToPolyline(p, kept), tol + 1e-12);
  }
  const std::vector<Point2> straight{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  EXPECT_EQ(simplify(straight, 1e-9).size(), 2u);
}

// The grid search gives the brute-force greedy order (ties to the smaller end id).
TEST(Polyline, PenTravelOrderIsTheGreedyNearestEnd) {
  SplitMix64 rng(11);
  for (int n : {1, 2, 7, 300}) {
    std::vector<std::pair<Point2, Point2>> ends;
    for (int i = 0; i < n; ++i) {
      const Point2 a{800 * rng.uniform(), 600 * rng.uniform()};
      ends.push_back({a, {a.first + 20 * rng.uniform(), a.second + 20 * rng.uniform()}});
    }
    std::vector<char> used(n, 0);
    Point2 pen{0, 0};
    const auto order = penTravelOrder(ends);
    ASSERT_EQ(order.size(), std::size_t(n));
    for (const auto& [i, reversed] : order) {
      double best = 1e300;
      std::size_t bestEnd = 0;
      for (std::size_t e = 0; e < 2 * ends.size(); ++e) {
        if (used[e / 2]) continue;
        const Point2& p = e % 2 ? ends[e / 2].second : ends[e / 2].first;
        const double d = std::hypot(p.first - pen.first, p.second - pen.second);
        if (d < best) best = d, bestEnd = e;
      }
      ASSERT_EQ(i, bestEnd / 2);
      ASSERT_EQ(reversed, bestEnd % 2 == 1);
      used[i] = 1;
      pen = reversed ? ends[i].first : ends[i].second;
    }
  }
}

}  // namespace
}  // namespace smurf::detail
