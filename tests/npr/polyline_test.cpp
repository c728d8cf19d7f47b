// Polyline helpers behind the SVG output: simplification and pen-travel order.
#include <gtest/gtest.h>

#include <cmath>

#include "../src/core/random.h"
#include "npr/merge.h"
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

namespace smurf {
namespace {

// A circle of radius 50 px cut into four arcs with gaps of 0.5 px, the second one reversed,
// plus a spur meeting it at a right angle and a silhouette of another kind touching it:
// the arcs join into one closed outline (the reversed one turned round, its world points and
// widths with it), the spur and the other kind stay apart.
TEST(MergeFragments, JoinsPiecesThatContinueOneAnother) {
  auto arc = [](double a0, double a1, StrokeKind kind) {
    Stroke s{kind, {}, {}, {}};
    for (int k = 0; k <= 40; ++k) {
      const double a = a0 + (a1 - a0) * k / 40.0;
      s.points.emplace_back(100.0 + 50.0 * std::cos(a), 100.0 + 50.0 * std::sin(a));
      s.world.emplace_back(std::cos(a), std::sin(a), 0.0);
      s.widths.push_back(1.0 + a);
    }
    return s;
  };
  const double q = 0.5 * 3.14159265358979323846, gap = 0.5 / 50.0;
  std::vector<Stroke> strokes{arc(0.0, q - gap, StrokeKind::Silhouette), arc(2 * q - gap, q, StrokeKind::Silhouette),
                              arc(2 * q, 3 * q - gap, StrokeKind::Silhouette), arc(3 * q, 4 * q - gap, StrokeKind::Silhouette)};
  Stroke spur{StrokeKind::Silhouette, {{150.3, 100.0}, {170.0, 100.0}}, {}, {}};
  Stroke other = arc(0.05, 0.5, StrokeKind::Boundary);
  strokes.push_back(spur);
  strokes.push_back(other);
  detail::mergeFragments(strokes, 3.0, detail::kJoinTurn);
  ASSERT_EQ(strokes.size(), 3u);
  const Stroke& ring = strokes[0];
  EXPECT_EQ(ring.kind, StrokeKind::Silhouette);
  ASSERT_EQ(ring.points.size(), 4u * 41 + 1);  // closed: back to its first point
  EXPECT_EQ(ring.points.front(), ring.points.back());
  ASSERT_EQ(ring.world.size(), ring.points.size());
  ASSERT_EQ(ring.widths.size(), ring.points.size());
  // It runs round the circle one way: consecutive points never jump, the angle only grows.
  double turned = 0.0;
  for (std::size_t k = 1; k < ring.points.size(); ++k) {
    const double a0 = std::atan2(ring.points[k - 1].second - 100.0, ring.points[k - 1].first - 100.0);
    const double a1 = std::atan2(ring.points[k].second - 100.0, ring.points[k].first - 100.0);
    double d = a1 - a0;
    if (d < -3.14159) d += 2 * 3.14159265358979323846;
    EXPECT_GE(d, -1e-9) << k;
    EXPECT_LT(std::hypot(ring.points[k].first - ring.points[k - 1].first, ring.points[k].second - ring.points[k - 1].second), 4.0);
    // The world points go with their picture points.
    EXPECT_NEAR(100.0 + 50.0 * ring.world[k].x, ring.points[k].first, 1e-9);
    turned += d;
  }
  EXPECT_NEAR(turned, 2 * 3.14159265358979323846, 1e-6);
  EXPECT_EQ(strokes[1].points, spur.points);
  EXPECT_EQ(strokes[2].points, other.points);
}

// A piece shorter than the reach over which end directions are measured still has a direction
// (from its other end): a 3 px dash that continues a line across a 1 px gap joins it, one at
// a right angle does not.
TEST(MergeFragments, JoinsShortPiecesByTheirOtherEnd) {
  const Stroke line{StrokeKind::Silhouette, {{0.0, 0.0}, {10.0, 0.0}, {20.0, 0.0}}, {}, {}};
  const Stroke dash{StrokeKind::Silhouette, {{21.0, 0.0}, {24.0, 0.0}}, {}, {}};
  const Stroke across{StrokeKind::Silhouette, {{-1.0, 0.0}, {-1.0, 3.0}}, {}, {}};
  std::vector<Stroke> strokes{line, dash, across};
  detail::mergeFragments(strokes, 3.0, detail::kJoinTurn);
  ASSERT_EQ(strokes.size(), 2u);
  EXPECT_EQ(strokes[0].points.size(), 5u);
  EXPECT_EQ(strokes[0].points.back(), (std::pair<double, double>(24.0, 0.0)));
  EXPECT_EQ(strokes[1].points, across.points);
}

// Outline kinds along one chain: a run shorter than the minimum takes its longer neighbour's
// kind (flicker at the grazing threshold), runs at least that long stay (a silhouette running
// into a cut's boundary), and the shortest run goes first.
TEST(SmoothKinds, ShortRunsTakeTheirNeighboursKind) {
  constexpr StrokeKind S = StrokeKind::Silhouette, B = StrokeKind::Boundary;
  auto line = [](std::size_t n) {  // n points 1 px apart along x
    std::vector<detail::Point2> p;
    for (std::size_t k = 0; k < n; ++k) p.emplace_back(double(k), 0.0);
    return p;
  };
  auto kindsOf = [](std::initializer_list<std::pair<StrokeKind, int>> runs) {
    std::vector<StrokeKind> k;
    for (const auto& [kind, n] : runs) k.insert(k.end(), std::size_t(n), kind);
    return k;
  };
  // A 3 px flicker between two 30 px runs of the other kind.
  std::vector<StrokeKind> k = kindsOf({{S, 30}, {B, 3}, {S, 30}});
  detail::smoothKinds(line(k.size()), k, 12.0);
  EXPECT_EQ(k, kindsOf({{S, 63}}));
  // Two runs of 40 px: a real change of kind, kept.
  k = kindsOf({{S, 40}, {B, 40}});
  detail::smoothKinds(line(k.size()), k, 12.0);
  EXPECT_EQ(k, kindsOf({{S, 40}, {B, 40}}));
  // A short run at the chain's end joins its only neighbour.
  k = kindsOf({{B, 5}, {S, 40}});
  detail::smoothKinds(line(k.size()), k, 12.0);
  EXPECT_EQ(k, kindsOf({{S, 45}}));
  // Shortest first: the 2 px run joins the 20 px run beside it, and the 8 px run then lies
  // between runs of one kind.
  k = kindsOf({{S, 30}, {B, 8}, {S, 2}, {B, 20}, {S, 30}});
  detail::smoothKinds(line(k.size()), k, 12.0);
  EXPECT_EQ(k, kindsOf({{S, 30}, {B, 30}, {S, 30}}));
  // A chain shorter than the minimum becomes one run; minRun 0 changes nothing.
  k = kindsOf({{S, 3}, {B, 6}});
  detail::smoothKinds(line(k.size()), k, 12.0);
  EXPECT_EQ(k, kindsOf({{B, 9}}));
  k = kindsOf({{S, 30}, {B, 1}, {S, 30}});
  detail::smoothKinds(line(k.size()), k, 0.0);
  EXPECT_EQ(k, kindsOf({{S, 30}, {B, 1}, {S, 30}}));
}

}  // namespace
// The end of every path's outlines: short outlines left out (minLength), and loops, whose
// ends meet within joinGap, below minLoopLength as well; open outlines of any length from
// minLength on are kept, and so are the kinds asked for only.
TEST(FinishOutlines, LeavesOutShortOutlinesAndSmallLoops) {
  auto ring = [](double perimeter, double gapPixels, StrokeKind kind = StrokeKind::Boundary) {
    Stroke s{kind, {}, {}, {}};
    const double r = perimeter / (2 * 3.14159265358979323846);
    const int n = 64;
    const double end = 2 * 3.14159265358979323846 * (1.0 - gapPixels / perimeter);  // a gap of about gapPixels
    for (int k = 0; k <= n; ++k) {
      const double a = end * k / n;
      s.points.emplace_back(500.0 + perimeter * 10.0 + r * std::cos(a), 500.0 + r * std::sin(a));
    }
    if (gapPixels == 0.0) s.points.back() = s.points.front();
    return s;
  };
  auto open = [](double length) {
    return Stroke{StrokeKind::Silhouette, {{0.0, length}, {length, length}}, {}, {}};
  };
  auto lengths = [](const std::vector<Stroke>& strokes) {
    std::vector<long> l;
    for (const Stroke& s : strokes) l.push_back(std::lround(detail::polylineLength(s.points)));
    return l;
  };
  OutlineOptions o;  // minLength 12, minLoopLength 20, joinGap 3
  std::vector<Stroke> strokes{ring(15.0, 0.0), ring(18.0, 2.0), ring(19.0, 5.0), ring(25.0, 0.0),
                              open(10.0), open(15.0), open(40.0), ring(30.0, 0.0, StrokeKind::Suggestive)};
  std::vector<Stroke> kept = strokes;
  detail::finishOutlines(kept, o);
  // Gone: the closed 15 px ring, the 18 px ring with a 2 px gap (closed on paper), the 10 px
  // dash. Kept: the 19 px arc whose ends lie 5 px apart (open), the 25 px ring, the open 15
  // and 40 px outlines, the suggestive ring.
  EXPECT_EQ(lengths(kept), (std::vector<long>{14, 25, 15, 40, 30}));
  // minLoopLength 0: loops keep minLength only.
  o.minLoopLength = 0.0;
  kept = strokes;
  detail::finishOutlines(kept, o);
  EXPECT_EQ(lengths(kept), (std::vector<long>{15, 16, 14, 25, 15, 40, 30}));
  // Kinds not asked for are left out.
  o.silhouettes = false;
  kept = strokes;
  detail::finishOutlines(kept, o);
  EXPECT_EQ(lengths(kept), (std::vector<long>{15, 16, 14, 25, 30}));
}

}  // namespace smurf
