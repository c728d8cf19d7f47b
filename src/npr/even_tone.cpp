// Tone-driven, evenly spaced hatching in image space (see even_tone.h).

#include "even_tone.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>

#include "../core/parallel_chunks.h"
#include "../core/random.h"
#include "merge.h"
#include "polyline.h"
#include "tone.h"

namespace smurf {

double toneCurve(double darkness, const EvenToneOptions& e) {
  return e.ceiling * std::clamp((darkness - e.white) / (1.0 - e.white), 0.0, 1.0);
}

}  // namespace smurf

namespace smurf::detail {

double layerSpacing(int layer, double ink, double width, const EvenToneOptions& e, bool crossHatching, double reach) {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  // Coverage w / d of one layer: the first takes what it can up to its closest spacing, the
  // crossing layer covers the rest of the paper it leaves.
  const double first = std::min(ink, width / e.minSpacing);
  double cover = first;
  if (layer == 1) {
    if (!crossHatching || first >= 1.0) return kNone;
    cover = (ink - first) / (1.0 - first);
  }
  if (!(cover * reach * e.maxSpacing >= width)) return kNone;  // lighter than the widest spacing
  return std::max(width / cover, e.minSpacing);
}

namespace {

// Points of the drawn strokes of one layer in a grid of square cells over the picture:
// "is any point nearer than r?" looks only at the cells within r.
class PixelGrid {
 public:
  PixelGrid(int width, int height, double cell)
      : cell_(cell), nx_(int(std::ceil(width / cell)) + 1), ny_(int(std::ceil(height / cell)) + 1),
        cells_(std::size_t(nx_) * ny_) {}

  void add(const Point2& p) { cells_[std::size_t(row(p.second)) * nx_ + column(p.first)].push_back(p); }

  // Adds the polyline's points and enough points between them that no gap exceeds a pixel.
  void addLine(const std::vector<Point2>& line) {
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (i > 0) {
        const Point2 a = line[i - 1], b = line[i];
        const int n = std::clamp(int(std::ceil(std::hypot(b.first - a.first, b.second - a.second))), 1, 1024);
        for (int k = 1; k < n; ++k) {
          const double f = double(k) / n;
          add({a.first + f * (b.first - a.first), a.second + f * (b.second - a.second)});
        }
      }
      add(line[i]);
    }
  }

  bool near(const Point2& p, double r) const {
    const int x0 = column(p.first - r), x1 = column(p.first + r);
    const int y0 = row(p.second - r), y1 = row(p.second + r);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        for (const Point2& q : cells_[std::size_t(y) * nx_ + x]) {
          const double dx = q.first - p.first, dy = q.second - p.second;
          if (dx * dx + dy * dy < r * r) return true;
        }
      }
    }
    return false;
  }

 private:
  int column(double x) const { return std::clamp(int(std::floor(x / cell_)), 0, nx_ - 1); }
  int row(double y) const { return std::clamp(int(std::floor(y / cell_)), 0, ny_ - 1); }
  double cell_;
  int nx_, ny_;
  std::vector<std::vector<Point2>> cells_;
};

}  // namespace

std::vector<Stroke> evenToneHatching(const Camera& camera, const LineArtOptions& o, const ToneTarget& target,
                                     const Hatcher& hatcher, HalfTracing halves,
                                     const std::function<std::optional<ToneSeed>(double, double)>& seedAt) {
  const EvenToneOptions& e = o.tone.even;
  const int W = target.width, H = target.height;
  auto inside = [&](const Point2& p) { return p.first >= 0.0 && p.first < W && p.second >= 0.0 && p.second < H; };
  // The ink the tone curve asks for at a pixel, computed where it is looked up: an array of it
  // would be 8 MB of fresh pages for a 1000 x 1000 picture (16 ms of page faults here).
  auto inkAt = [&](const Point2& p) { return toneCurve(target.darkness[std::size_t(p.second) * W + std::size_t(p.first)], e); };
  const double width = o.pen.widthPixels, tolerance = hatcher.visibility().tolerance();
  // World length of a pixel per unit of distance from the eye, at the picture's centre.
  const double cx = 0.5 * W, cy = 0.5 * H;
  const double pixelAngle = glm::length(camera.ray(cx + 1.0, cy).direction - camera.ray(cx, cy).direction);
  const int layers = o.hatching.crossHatching ? 2 : 1;
  // Many short parallel loops below (one a stroke): on all of the cap's threads they run on
  // oneTBB's own workers, where o.threads would make (and wait for) an arena each time.
  const int workers = halves == HalfTracing::TwoThreads ? detail::workerCount(o.threads) : 1;
  const int loopThreads = workers == detail::workerCount(0) ? 0 : o.threads;
  std::vector<Stroke> out;
  for (int layer = 0; layer < layers; ++layer) {
    auto spacing = [&](const Point2& p, double reach) {
      return layerSpacing(layer, inkAt(p), width, e, o.hatching.crossHatching, reach);
    };
    PixelGrid grid(W, H, std::max(2.0, e.minSpacing));
    // Where strokes start: one spacing beside the strokes drawn (queued as they are drawn),
    // and when none is left, the next point of a jittered grid over the picture.
    std::deque<Point2> beside;
    detail::SplitMix64 rng(o.seeds.randomSeed ^ (0x6576656eull + std::uint64_t(layer)));  // "even"
    const std::vector<Point2> fallback = jitteredPixels(W, H, 0.5 * e.maxSpacing, rng);
    std::size_t next = 0;
    while (const std::optional<Point2> seedPixel = nextSeed(beside, fallback, next)) {
      const Point2 at = *seedPixel;
      if (!inside(at)) continue;
      const double d = spacing(at, 1.0);
      if (!std::isfinite(d) || grid.near(at, e.seedFactor * d)) continue;
      const std::optional<ToneSeed> seed = seedAt(at.first, at.second);
      if (!seed) continue;
      const LineFamily family = layer == 0 ? e.family : e.family == LineFamily::Max ? LineFamily::Min : LineFamily::Max;
      const Vec3 heading = seed->direction[family == LineFamily::Max ? 0 : 1];
      if (heading == Vec3(0.0)) continue;
      CurvatureLineOptions lo;
      lo.family = family;
      lo.maxLength = 0.5 * e.maxPixels * pixelAngle * glm::length(seed->position - camera.eye());
      lo.maxTurning = o.hatching.maxTurning;
      lo.minAnisotropy = o.hatching.minAnisotropy;
      lo.blocked = [&](const Vec3& q) {
        const auto px = camera.project(q);
        if (!px || !inside(*px)) return true;
        if (!Visibility::seenInDepth(target.depth, W, H, glm::length(q - camera.eye()), *px, tolerance)) return true;
        if (target.facing[std::size_t(px->second) * W + std::size_t(px->first)] < e.minFacing) return true;
        const double dq = spacing(*px, 2.0);  // hysteresis: a running stroke goes on into lighter tones
        return !std::isfinite(dq) || grid.near(*px, e.testFactor * dq);
      };
      // The two halves on two threads where there are: neither adds to the grid before both end.
      std::array<TracedHalf, 2> halves;
      auto half = [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) halves[k] = seed->trace(k == 0 ? -heading : heading, lo);
      };
      if (workers > 1) detail::parallelChunks(2, 1, loopThreads, half);
      else half(0, 2);
      const std::vector<Vec3> onSurface = joinHalves(halves[0].points, halves[1].points);
      const bool moved = !halves[0].drawn.empty();
      const std::vector<Vec3> line = moved ? joinHalves(halves[0].drawn, halves[1].drawn) : onSurface;
      // A point drawn away from the surface is tested for visibility where it lies on it.
      std::vector<Vec3> probes;
      if (moved) {
        for (std::size_t i = 0; i < line.size(); ++i) probes.push_back(onSurface[i] - line[i]);
      }
      std::vector<Point2> pixels;
      for (const Vec3& q : line) {
        if (const auto px = camera.project(q)) pixels.push_back(*px);
      }
      if (pixels.size() < 2 || polylineLength(pixels) < e.minPixels) continue;
      grid.addLine(pixels);
      std::vector<Stroke> runs;
      hatcher.emit(line, runs, moved ? &probes : nullptr);
      for (Stroke& r : runs) {
        if (polylineLength(r.points) >= e.minPixels) out.push_back(std::move(r));
      }
      // Seeds one spacing to either side, every half spacing along the stroke.
      double since = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i + 1 < pixels.size(); ++i) {
        const double dx = pixels[i + 1].first - pixels[i].first, dy = pixels[i + 1].second - pixels[i].second;
        const double l = std::hypot(dx, dy);
        if (!(l > 0.0)) continue;
        const double di = inside(pixels[i]) ? spacing(pixels[i], 2.0) : std::numeric_limits<double>::infinity();
        since += l;
        if (!std::isfinite(di) || since < 0.5 * di) continue;
        since = 0.0;
        const double sx = -dy / l * di, sy = dx / l * di;
        beside.emplace_back(pixels[i].first + sx, pixels[i].second + sy);
        beside.emplace_back(pixels[i].first - sx, pixels[i].second - sy);
      }
    }
  }
  // Pieces of one stroke cut by visibility, and strokes that end where another of their layer
  // goes on, join where their ends meet (closer than any two strokes of a layer may come).
  mergeFragments(out, e.testFactor * e.minSpacing, kJoinTurn);
  return out;
}

}  // namespace smurf::detail
