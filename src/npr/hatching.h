#pragma once
// Line art's hatching placement (Rossl & Kobbelt, Sect. 3.3): stroke darkness and length,
// evenly spaced placement, the two halves of a stroke traced from its seed, and the seed
// loop that keeps the output independent of the threads.

#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <unordered_map>
#include <vector>

#include "../core/progress.h"
#include "../core/random.h"
#include "smurf/npr/curvature_lines.h"
#include "smurf/npr/line_art.h"
#include "smurf/render/parallel.h"
#include "stroke_style.h"
#include "visibility.h"

namespace smurf::detail {

// Width factors that taper a polyline from `end` at both ends to 1 over the outer quarter of
// its length on each side (a pen put down and lifted).
std::vector<double> taperWidths(const std::vector<Vec3>& line, double end);

// Points of accepted strokes in a hash grid of cells `cell` wide: "is any point nearer than
// r?" looks at the 27 cells around.
class PointGrid {
 public:
  explicit PointGrid(double cell) : cell_(cell) {}
  void add(const Vec3& p) { cells_[key(p)].push_back(p); }
  bool near(const Vec3& p, double r) const {
    const auto c = coords(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (const Vec3& q : it->second) {
            if (glm::length(q - p) < r) return true;
          }
        }
    return false;
  }

 private:
  std::array<std::int64_t, 3> coords(const Vec3& p) const {
    return {std::int64_t(std::floor(p.x / cell_)), std::int64_t(std::floor(p.y / cell_)), std::int64_t(std::floor(p.z / cell_))};
  }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (std::uint64_t(x & 0x1fffff) << 42) | (std::uint64_t(y & 0x1fffff) << 21) | std::uint64_t(z & 0x1fffff);
  }
  std::uint64_t key(const Vec3& p) const {
    const auto c = coords(p);
    return pack(c[0], c[1], c[2]);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells_;
};

// One point per cell of a grid of `cell`-pixel squares over a width x height picture, placed
// at random inside its cell (row by row; the same rng state gives the same points).
std::vector<std::pair<double, double>> jitteredPixels(int width, int height, double cell, detail::SplitMix64& rng);

// Where evenly spaced placement (Jobard & Lefer) starts its next line: the front of `beside`
// (seeds one separation beside the lines drawn), else the next of `fallback` (counted in
// `next`), none when both are used up. `fromFallback` says which.
template <class Seed>
std::optional<Seed> nextSeed(std::deque<Seed>& beside, const std::vector<Seed>& fallback, std::size_t& next,
                             bool* fromFallback = nullptr) {
  if (fromFallback) *fromFallback = beside.empty() && next < fallback.size();
  if (!beside.empty()) {
    Seed s = beside.front();
    beside.pop_front();
    return s;
  }
  if (next < fallback.size()) return fallback[next++];
  return std::nullopt;
}

// The paper's stroke darkness: (1 - w) (1 - diffuse) + w (1 - facing); a two-sided
// surface is lit on whichever side faces the light.
double darkness(const Vec3& n, const Vec3& toEye, const LineArtOptions& o, double facing, bool twoSided);

// One line from the two halves traced from its seed (backwards, forwards; both start there).
std::vector<Vec3> joinHalves(const std::vector<Vec3>& back, const std::vector<Vec3>& ahead);

// The drawn length of a stroke of `family` where the darkness is `dark`, the longest stroke
// being `longest` (0: none). The paper's rule: proportional to the darkness, cross strokes
// where it passes 1/2, short ones dropped. Tone matching draws full-length candidates
// wherever there is tone to match and lets matchTone cut them.
double drawnLength(LineFamily family, double dark, double longest, const LineArtOptions& o);

// The hatching at one seed point, shared by the mesh and the generic path: a stroke along
// the maximum direction for a length set by the darkness (and a cross stroke along the
// minimum direction where dark), both halves traced by `trace(family, heading, options)`,
// kept apart from earlier strokes in evenly spaced placement, hidden parts cut. Safe to call
// concurrently unless the placement is evenly spaced (then every stroke depends on the
// ones before).
class Hatcher {
 public:
  Hatcher(const Smurf& surface, const Camera& camera, const LineArtOptions& o)
      : camera_(camera), o_(o), seen_(surface, camera, o),
        length_(o.hatching.strokeLength > 0.0 ? o.hatching.strokeLength : 0.04 * surface.bounds().diagonal()),
        taken_{PointGrid(o.seeds.separation > 0.0 ? o.seeds.separation : 1.0), PointGrid(o.seeds.separation > 0.0 ? o.seeds.separation : 1.0)} {}

  double strokeLength() const { return length_; }
  const Visibility& visibility() const { return seen_; }

  template <class Trace>
  void hatch(const Vec3& at, double dark, const Vec3& dirMax, const Vec3& dirMin, Trace&& trace,
             std::vector<Stroke>& out) {
    const bool even = o_.seeds.separation > 0.0;
    for (LineFamily family : {LineFamily::Max, LineFamily::Min}) {
      const double length = drawnLength(family, dark, length_, o_);
      if (length <= 0.0) continue;
      const Vec3 heading = family == LineFamily::Max ? dirMax : dirMin;
      if (heading == Vec3(0.0)) continue;
      PointGrid& grid = taken_[family == LineFamily::Max ? 0 : 1];
      if (even && grid.near(at, o_.seeds.separation)) continue;
      CurvatureLineOptions lo;
      lo.family = family;
      lo.maxLength = 0.5 * length;
      lo.maxTurning = o_.hatching.maxTurning;
      lo.minAnisotropy = o_.hatching.minAnisotropy;
      if (even) lo.blocked = [&grid, d = 0.5 * o_.seeds.separation](const Vec3& q) { return grid.near(q, d); };
      const std::vector<Vec3> line = joinHalves(trace(-heading, lo), trace(heading, lo));
      if (even) {
        for (const Vec3& q : line) grid.add(q);
      }
      emit(line, out);
    }
  }

  // A hatching line's visible runs (tapered when asked).
  // `probes`: per point, where visibility is tested (as visibleRuns takes them), or null.
  void emit(const std::vector<Vec3>& line, std::vector<Stroke>& out, const std::vector<Vec3>* probes = nullptr) const {
    if (o_.pen.taper < 1.0) {
      const std::vector<double> widths = taperWidths(line, o_.pen.taper);
      visibleRuns(camera_, seen_, line, StrokeKind::Hatching, out, &widths, probes);
    } else {
      visibleRuns(camera_, seen_, line, StrokeKind::Hatching, out, nullptr, probes);
    }
  }

 private:
  const Camera& camera_;
  const LineArtOptions& o_;
  Visibility seen_;
  double length_;
  PointGrid taken_[2];
};

// Runs seed(i, out) for every seed i in [0, n) and returns the strokes in seed order, so
// that the output does not depend on the threads: on the worker threads for random
// placement, one after another for evenly spaced placement.
template <class Seed>
std::vector<Stroke> forEachSeed(std::size_t n, const LineArtOptions& o, const Seed& seed) {
  std::vector<std::vector<Stroke>> perSeed(n);
  if (o.seeds.separation > 0.0) {
    detail::ProgressBar progress(o.progress, "smurf lineart", long(n));
    for (std::size_t i = 0; i < n; ++i) {
      seed(i, perSeed[i]);
      progress.add(1);
    }
  } else {
    ParallelOptions po;
    po.threads = o.threads;
    po.progress = o.progress;
    po.label = "smurf lineart";
    parallelFor(n, [&](std::size_t i) { seed(i, perSeed[i]); }, po);
  }
  std::vector<Stroke> out;
  for (auto& strokes : perSeed) {
    for (Stroke& st : strokes) out.push_back(std::move(st));
  }
  return out;
}


}  // namespace smurf::detail
