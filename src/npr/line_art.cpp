// Line-art strokes, visibility and output (see line_art.h).

#include "smurf/npr/line_art.h"

#include <algorithm>
#include <charconv>
#include <deque>
#include <cmath>
#include <fstream>
#include <limits>
#include <functional>
#include <optional>
#include <map>
#include <unordered_map>

#include "../core/atomic_write.h"
#include "../core/progress.h"
#include "../core/random.h"
#include "ink_raster.h"
#include "../core/thread_leases.h"
#include "polyline.h"
#include "smurf/core/error.h"
#include "smurf/render/parallel.h"

namespace smurf {

namespace {

// Whether a stroke point is seen from the eye. Ray casting: a ray from the eye to the point
// meets no surface more than `tolerance` before it. The paper's depth buffer: one primary
// ray per pixel first; a point is seen when it is no farther than the surface at the four
// pixel centres around it (the farthest of them) plus `tolerance` (the paper's offset of the
// strokes towards the viewer).
class Visibility {
 public:
  Visibility(const Smurf& surface, const Camera& camera, const LineArtOptions& o)
      : surface_(surface), leases_(surface), camera_(camera), tolerance_(2e-3 * surface.bounds().diagonal()),
        buffered_(o.visibility == StrokeVisibility::DepthBuffer) {
    if (!buffered_) return;
    const int W = camera.width(), H = camera.height();
    depth_.assign(std::size_t(W) * H, std::numeric_limits<double>::infinity());
    ParallelOptions po;
    po.threads = o.threads;
    parallelForPixels(W, H, [&](int x, int y) {
      if (const auto hit = leases_.local().firstHit(camera.ray(x + 0.5, y + 0.5))) depth_[std::size_t(y) * W + x] = hit->hit().t;
    }, po);
  }

  bool operator()(const Vec3& p, const std::pair<double, double>& px) const {
    const Vec3 d = p - camera_.eye();
    const double dist = glm::length(d);
    if (!buffered_) {
      const auto hit = leases_.local().firstHit(Ray{camera_.eye(), d / dist, 0.0, dist + 10.0 * tolerance_});
      return !hit || hit->hit().t >= dist - tolerance_;
    }
    const int W = camera_.width(), H = camera_.height();
    const int x0 = int(std::floor(px.first - 0.5)), y0 = int(std::floor(px.second - 0.5));
    double far = 0.0;
    for (int y = y0; y <= y0 + 1; ++y) {
      for (int x = x0; x <= x0 + 1; ++x) {
        far = std::max(far, depth_[std::size_t(std::clamp(y, 0, H - 1)) * W + std::clamp(x, 0, W - 1)]);
      }
    }
    return dist <= far + tolerance_;
  }

 private:
  const Smurf& surface_;
  detail::ThreadLeases leases_;
  const Camera& camera_;
  double tolerance_;
  bool buffered_;
  std::vector<double> depth_;
};

// Splits a world polyline into the runs of points visible from the camera, in pixels.
// Segments longer than a pixel are sampled at about one pixel. `widths` (one per point of
// `line`, or null) go with the points into the runs.
void visibleRuns(const Camera& camera, const Visibility& seen, const std::vector<Vec3>& line, StrokeKind kind,
                 std::vector<Stroke>& out, const std::vector<double>* widths = nullptr) {
  Stroke run{kind, {}, {}, {}};
  auto flush = [&] {
    if (run.points.size() >= 2) out.push_back(run);
    run.points.clear();
    run.world.clear();
    run.widths.clear();
  };
  auto visit = [&](const Vec3& p, double width) {
    const auto px = camera.project(p);
    if (px && seen(p, *px)) {
      run.points.push_back(*px);
      run.world.push_back(p);
      if (widths) run.widths.push_back(width);
    } else {
      flush();
    }
  };
  auto widthAt = [&](std::size_t i) { return widths ? (*widths)[i] : 1.0; };
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (i > 0) {
      const auto a = camera.project(line[i - 1]), b = camera.project(line[i]);
      const double pixels = a && b ? std::hypot(b->first - a->first, b->second - a->second) : 1.0;
      const int n = std::clamp(int(pixels), 1, 64);
      for (int k = 1; k < n; ++k) {
        const double f = double(k) / n;
        visit(line[i - 1] + f * (line[i] - line[i - 1]), widthAt(i - 1) + f * (widthAt(i) - widthAt(i - 1)));
      }
    }
    visit(line[i], widthAt(i));
  }
  flush();
}

// Width factors that taper a polyline from `end` at both ends to 1 over the outer quarter of
// its length on each side (a pen put down and lifted).
std::vector<double> taperWidths(const std::vector<Vec3>& line, double end) {
  std::vector<double> arc(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) arc[i] = arc[i - 1] + glm::length(line[i] - line[i - 1]);
  const double total = arc.empty() ? 0.0 : arc.back();
  std::vector<double> w(line.size(), 1.0);
  if (!(total > 0.0)) return w;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const double fromEnd = std::min(arc[i], total - arc[i]) / (0.25 * total);
    w[i] = end + (1.0 - end) * std::min(1.0, fromEnd);
  }
  return w;
}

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

// The paper's stroke darkness: (1 - w) (1 - diffuse) + w (1 - facing); a two-sided
// surface is lit on whichever side faces the light.
double darkness(const Vec3& n, const Vec3& toEye, const LineArtOptions& o, double facing, bool twoSided) {
  const Vec3 l = o.light == Vec3(0.0) ? toEye : glm::normalize(o.light);
  const double nl = glm::dot(n, l);
  const double tone = twoSided ? std::fabs(nl) : std::max(0.0, nl);
  return (1.0 - o.silhouetteWeight) * (1.0 - tone) + o.silhouetteWeight * (1.0 - facing);
}

// One line from the two halves traced from its seed (backwards, forwards; both start there).
std::vector<Vec3> joinHalves(const std::vector<Vec3>& back, const std::vector<Vec3>& ahead) {
  std::vector<Vec3> line(back.rbegin(), back.rend());
  line.insert(line.end(), ahead.begin() + 1, ahead.end());
  return line;
}

// The drawn length of a stroke of `family` where the darkness is `dark`, the longest stroke
// being `longest` (0: none). The paper's rule: proportional to the darkness, cross strokes
// where it passes 1/2, short ones dropped. Tone matching draws full-length candidates
// wherever there is tone to match and lets matchTone cut them.
double drawnLength(LineFamily family, double dark, double longest, const LineArtOptions& o) {
  if (family == LineFamily::Min && (!o.crossHatching || dark < 0.5)) return 0.0;
  double length = family == LineFamily::Max ? longest * dark : longest * (dark - 0.5) * 2.0;
  if (o.toneMatching) length = dark > 0.0 ? longest : 0.0;
  if (!(length > 0.0) || (!o.toneMatching && length < o.minFraction * longest)) return 0.0;
  return length;
}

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
        length_(o.strokeLength > 0.0 ? o.strokeLength : 0.04 * surface.bounds().diagonal()),
        taken_{PointGrid(o.separation > 0.0 ? o.separation : 1.0), PointGrid(o.separation > 0.0 ? o.separation : 1.0)} {}

  double strokeLength() const { return length_; }
  const Visibility& visibility() const { return seen_; }

  template <class Trace>
  void hatch(const Vec3& at, double dark, const Vec3& dirMax, const Vec3& dirMin, Trace&& trace,
             std::vector<Stroke>& out) {
    const bool even = o_.separation > 0.0;
    for (LineFamily family : {LineFamily::Max, LineFamily::Min}) {
      const double length = drawnLength(family, dark, length_, o_);
      if (length <= 0.0) continue;
      const Vec3 heading = family == LineFamily::Max ? dirMax : dirMin;
      if (heading == Vec3(0.0)) continue;
      PointGrid& grid = taken_[family == LineFamily::Max ? 0 : 1];
      if (even && grid.near(at, o_.separation)) continue;
      CurvatureLineOptions lo;
      lo.family = family;
      lo.maxLength = 0.5 * length;
      if (even) lo.blocked = [&grid, d = 0.5 * o_.separation](const Vec3& q) { return grid.near(q, d); };
      const std::vector<Vec3> line = joinHalves(trace(-heading, lo), trace(heading, lo));
      if (even) {
        for (const Vec3& q : line) grid.add(q);
      }
      emit(line, out);
    }
  }

  // A hatching line's visible runs (tapered when asked).
  void emit(const std::vector<Vec3>& line, std::vector<Stroke>& out) const {
    if (o_.taper < 1.0) {
      const std::vector<double> widths = taperWidths(line, o_.taper);
      visibleRuns(camera_, seen_, line, StrokeKind::Hatching, out, &widths);
    } else {
      visibleRuns(camera_, seen_, line, StrokeKind::Hatching, out);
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
  if (o.separation > 0.0) {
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

// Outlines are drawn wider than hatching (in SVG and raster alike).
double kindWidth(StrokeKind kind) { return kind == StrokeKind::Hatching ? 1.0 : 1.8; }

// Tone matching: the picture's target ink per pixel is the darkness of the surface seen there
// (0 where no surface is seen, or only a culled back face). Hatching candidates are taken in
// a shuffled order and each is drawn only along the runs of points where the ink already on
// the paper, averaged over a small window, is below the target averaged over the same
// window; runs shorter than the shortest stroke kept are dropped. Outlines go first, so
// that the hatching makes up only what they leave.
void matchTone(const Smurf& surface, const Camera& camera, const LineArtOptions& o, bool twoSided,
               double strokeLength, std::vector<Stroke>& strokes) {
  const int W = camera.width(), H = camera.height();
  std::vector<double> target(std::size_t(W) * H, 0.0);
  ParallelOptions po;
  po.threads = o.threads;
  const detail::ThreadLeases leases(surface);
  parallelForPixels(W, H, [&](int x, int y) {
    const Ray ray = camera.ray(x + 0.5, y + 0.5);
    const auto p = leases.local().firstHit(ray);
    if (!p || !p->normalDefined()) return;  // a singular point has no tone
    const Vec3 n = p->normal(), toEye = -ray.direction;
    const double facing = twoSided ? std::fabs(glm::dot(n, toEye)) : glm::dot(n, toEye);
    if (facing <= o.backfaceThreshold) return;
    target[std::size_t(y) * W + x] = darkness(n, toEye, o, facing, twoSided);
  }, po);
  // Window means of the target from its summed-area table.
  std::vector<double> sat(std::size_t(W + 1) * (H + 1), 0.0);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      sat[std::size_t(y + 1) * (W + 1) + x + 1] = target[std::size_t(y) * W + x] + sat[std::size_t(y) * (W + 1) + x + 1] +
                                                  sat[std::size_t(y + 1) * (W + 1) + x] - sat[std::size_t(y) * (W + 1) + x];
    }
  }
  const int R = o.toneWindow;
  auto meanTarget = [&](double px, double py) {
    const int cx = int(std::floor(px)), cy = int(std::floor(py));
    const int x0 = std::clamp(cx - R, 0, W), x1 = std::clamp(cx + R + 1, 0, W);
    const int y0 = std::clamp(cy - R, 0, H), y1 = std::clamp(cy + R + 1, 0, H);
    if (x1 <= x0 || y1 <= y0) return 0.0;
    const double sum = sat[std::size_t(y1) * (W + 1) + x1] - sat[std::size_t(y0) * (W + 1) + x1] -
                       sat[std::size_t(y1) * (W + 1) + x0] + sat[std::size_t(y0) * (W + 1) + x0];
    return sum / double((x1 - x0) * (y1 - y0));
  };
  detail::InkRaster ink(W, H);
  std::vector<Stroke> out;
  std::vector<std::size_t> hatching;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    if (strokes[i].kind != StrokeKind::Hatching) {
      ink.draw(strokes[i].points, o.strokeWidthPixels * kindWidth(strokes[i].kind));
    } else {
      hatching.push_back(i);
    }
  }
  detail::SplitMix64 rng(o.seed ^ 0x746f6e65ull);  // "tone"
  for (std::size_t i = hatching.size(); i > 1; --i) {  // Fisher-Yates
    std::swap(hatching[i - 1], hatching[std::size_t(rng.uniform() * double(i))]);
  }
  // The shortest run kept: the paper's truncation, in pixels at the stroke's depth.
  auto pixelLength = [](const Stroke& st) { return detail::polylineLength(st.points); };
  for (std::size_t i : hatching) {
    const Stroke& st = strokes[i];
    const double worldLength = [&] {
      double l = 0.0;
      for (std::size_t k = 1; k < st.world.size(); ++k) l += glm::length(st.world[k] - st.world[k - 1]);
      return l;
    }();
    const double shortest = worldLength > 0.0 ? o.minFraction * strokeLength * pixelLength(st) / worldLength : 0.0;
    Stroke run{StrokeKind::Hatching, {}, {}, {}};
    auto flush = [&] {
      if (run.points.size() >= 2 && pixelLength(run) >= std::max(1.0, shortest)) {
        ink.draw(run.points, o.strokeWidthPixels, run.widths.empty() ? nullptr : &run.widths);
        out.push_back(run);
      }
      run.points.clear();
      run.world.clear();
      run.widths.clear();
    };
    for (std::size_t k = 0; k < st.points.size(); ++k) {
      const auto [x, y] = st.points[k];
      // Drawn where a stroke through the window brings its ink closer to the target: the
      // ink is below it by more than half of what one stroke adds (width / window side).
      if (ink.meanInk(x, y, R) + 0.5 * o.strokeWidthPixels / (2 * R + 1) < meanTarget(x, y)) {
        run.points.push_back(st.points[k]);
        run.world.push_back(st.world[k]);
        if (!st.widths.empty()) run.widths.push_back(st.widths[k]);
      } else {
        flush();
      }
    }
    flush();
  }
  for (Stroke& st : strokes) {
    if (st.kind != StrokeKind::Hatching) out.push_back(std::move(st));
  }
  strokes = std::move(out);
}

// Throws InvalidArgument naming the first field of `o` out of its range.
void checkOptions(const LineArtOptions& o) {
  auto require = [](bool ok, const char* field, const char* range, double value) {
    if (!ok) {
      throw InvalidArgument(std::string("LineArtOptions::") + field + " must be " + range + ", got " + std::to_string(value));
    }
  };
  require(o.strokeLength >= 0.0, "strokeLength", ">= 0", o.strokeLength);
  require(o.silhouetteWeight >= 0.0 && o.silhouetteWeight <= 1.0, "silhouetteWeight", "in [0, 1]", o.silhouetteWeight);
  require(o.minFraction >= 0.0 && o.minFraction < 1.0, "minFraction", "in [0, 1)", o.minFraction);
  require(isFinite(o.light), "light", "finite", o.light.x + o.light.y + o.light.z);
  require(o.separation >= 0.0, "separation", ">= 0", o.separation);
  require(o.strokeWidthPixels > 0.0, "strokeWidthPixels", "positive", o.strokeWidthPixels);
  require(o.toneWindow >= 0 && o.toneWindow <= 64, "toneWindow", "in [0, 64]", o.toneWindow);
  require(o.curvatureThreshold >= 0.0, "curvatureThreshold", ">= 0", o.curvatureThreshold);
  require(o.curvatureBoost >= 1.0 && o.curvatureBoost <= 100.0, "curvatureBoost", "in [1, 100]", o.curvatureBoost);
  require(o.distanceFalloff >= 0.0 && o.distanceFalloff <= 4.0, "distanceFalloff", "in [0, 4]", o.distanceFalloff);
  require(o.taper >= 0.0 && o.taper <= 1.0, "taper", "in [0, 1]", o.taper);
}

}  // namespace

namespace {

// The seeds by area with the curvature-thresholded increase (view-independent).
std::vector<SurfaceSample> surfaceSeeds(const PolySmurf& mesh, const LineArtOptions& o) {
  const auto& m = mesh.mesh();
  std::vector<SurfaceSample> seeds;
  if (o.curvatureThreshold > 0.0) {
    const MeshCurvature& k = mesh.curvature();
    const double diagonal = mesh.bounds().diagonal();
    std::vector<double> weight(m.triangles.size(), 1.0);
    double area = 0.0, weighted = 0.0;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      double kmax = 0.0;
      for (std::uint32_t v : m.triangles[f]) {
        if (k.defined[v]) kmax = std::max({kmax, std::fabs(k.curvature[v].k1), std::fabs(k.curvature[v].k2)});
      }
      if (kmax * diagonal > o.curvatureThreshold) weight[f] = o.curvatureBoost;
      const auto& t = m.triangles[f];
      const double a = glm::length(glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
      area += a;
      weighted += a * weight[f];
    }
    // The boost adds seeds: the unboosted triangles keep the density `o.seeds` gives them.
    const auto count = std::size_t(std::llround(double(o.seeds) * (area > 0.0 ? weighted / area : 1.0)));
    seeds = seedPoints(mesh, count, o.maxPerFace, o.seed, weight);
  } else {
    seeds = seedPoints(mesh, o.seeds, o.maxPerFace, o.seed);
  }
  return seeds;
}

// The distance falloff's decision for each of the seeds at `positions`, in order.
std::vector<char> keptByDistance(const Smurf& surface, const std::vector<Vec3>& positions, const Camera& camera,
                                 const LineArtOptions& o) {
  std::vector<char> keep(positions.size(), 1);
  if (!(o.distanceFalloff > 0.0)) return keep;
  const double d0 = glm::length(surface.bounds().center() - camera.eye());
  detail::SplitMix64 rng(o.seed ^ 0x64697374ull);  // "dist"
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double p = std::pow(d0 / glm::length(positions[i] - camera.eye()), 2.0 * o.distanceFalloff);
    keep[i] = rng.uniform() < p;
  }
  return keep;
}

}  // namespace

std::vector<SurfaceSample> lineArtSeeds(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o) {
  checkOptions(o);
  std::vector<SurfaceSample> seeds = surfaceSeeds(mesh, o);
  std::vector<Vec3> positions;
  for (const SurfaceSample& q : seeds) positions.push_back(q.position);
  const std::vector<char> keep = keptByDistance(mesh, positions, camera, o);
  std::size_t n = 0;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (keep[i]) seeds[n++] = seeds[i];
  }
  seeds.resize(n);
  return seeds;
}

namespace {

// The mesh path's end: silhouette edges (a front- and a back-facing face meet) and boundary
// edges as their own strokes, then tone matching when asked.
void finishMesh(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o, const Hatcher& hatcher,
                std::vector<Stroke>& out) {
  const auto& m = mesh.mesh();
  const MeshTopology& topo = mesh.topology();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> silhouette, boundary;
  auto front = [&](std::uint32_t f) {
    const auto& t = m.triangles[f];
    const Vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
    return glm::dot(mesh.faceNormal(f), camera.eye() - c) > 0.0;
  };
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = m.triangles[f][e], b = m.triangles[f][(e + 1) % 3];
      const std::uint32_t g = topo.across(f, e);
      if (g == MeshTopology::kNone) {
        if (o.boundaries && topo.boundary(a) && topo.boundary(b)) boundary.emplace_back(a, b);
      } else if (o.silhouettes && f < g && front(f) != front(g)) {
        silhouette.emplace_back(a, b);
      }
    }
  }
  for (const auto& [edges, kind] : {std::pair{&silhouette, StrokeKind::Silhouette}, std::pair{&boundary, StrokeKind::Boundary}}) {
    for (const auto& c : detail::chainEdges(*edges)) {
      std::vector<Vec3> line;
      for (std::uint32_t v : c) line.push_back(m.positions[v]);
      visibleRuns(camera, hatcher.visibility(), line, kind, out);
    }
  }
  if (o.toneMatching) matchTone(mesh, camera, o, false, hatcher.strokeLength(), out);
}

// The mesh path of lineArt: seeds by area on the faces, lines of curvature traced across
// triangles on the mesh's own curvature field (Rossl & Kobbelt, Sect. 3).
std::vector<Stroke> meshLineArt(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o) {
  checkOptions(o);
  const auto& m = mesh.mesh();
  const MeshCurvature& k = mesh.curvature();
  Hatcher hatcher(mesh, camera, o);
  const std::vector<SurfaceSample> seeds = lineArtSeeds(mesh, camera, o);
  // One seed's hatching; `traced`, when given, collects the max-direction lines it drew.
  auto hatchAt = [&](const SurfaceSample& s, std::vector<Stroke>& strokes, std::vector<CurvatureLine>* traced) {
    const Vec3 n = mesh.faceNormal(s.face);
    const Vec3 toEye = glm::normalize(camera.eye() - s.position);
    const double facing = glm::dot(n, toEye);
    if (facing <= o.backfaceThreshold) return;
    const Curvature& kv = k.curvature[m.triangles[s.face][0]];
    hatcher.hatch(s.position, darkness(n, toEye, o, facing, false), kv.dir1, kv.dir2,
                  [&](const Vec3& heading, const CurvatureLineOptions& lo) {
                    CurvatureLine line = traceCurvatureLine(mesh, s.face, s.position, heading, lo);
                    if (traced && lo.family == LineFamily::Max) traced->push_back(line);
                    return line.points;
                  }, strokes);
  };
  std::vector<Stroke> out;
  if (o.separation > 0.0) {
    // Evenly spaced (Jobard & Lefer): new lines start one separation to either side of the
    // lines already drawn, every separation along them (the offset point brought onto the
    // surface by a short ray against the normal); the random seeds only start regions no
    // line has reached yet.
    const double d = o.separation;
    std::deque<SurfaceSample> offsets;
    std::size_t next = 0;
    detail::ProgressBar progress(o.progress, "smurf lineart", long(seeds.size()));
    for (;;) {
      SurfaceSample s;
      if (!offsets.empty()) {
        s = offsets.front();
        offsets.pop_front();
      } else if (next < seeds.size()) {
        s = seeds[next++];
        progress.add(1);
      } else {
        break;
      }
      std::vector<CurvatureLine> traced;
      hatchAt(s, out, &traced);
      for (const CurvatureLine& line : traced) {
        double since = d;  // arc length since the last offset seed
        for (std::size_t i = 0; i + 1 < line.points.size(); ++i) {
          const Vec3 t = line.points[i + 1] - line.points[i];
          since += glm::length(t);
          if (since < d || !(glm::length(t) > 0.0)) continue;
          since = 0.0;
          const Vec3 nf = mesh.faceNormal(line.faces[i]);
          const Vec3 side = glm::cross(nf, t);
          if (!(glm::length(side) > 0.0)) continue;
          for (double sign : {1.0, -1.0}) {
            const Vec3 q = line.points[i] + sign * d * glm::normalize(side);
            if (const auto h = mesh.firstHit(Ray{q + d * nf, -nf, 0.0, 2.0 * d})) {
              offsets.push_back({h->hit().primitive, h->position()});
            }
          }
        }
      }
    }
  } else {
    out = forEachSeed(seeds.size(), o, [&](std::size_t i, std::vector<Stroke>& strokes) { hatchAt(seeds[i], strokes, nullptr); });
  }
  finishMesh(mesh, camera, o, hatcher, out);
  return out;
}

// The generic path: hatching from `count` seeds (seedAt(i): the i-th seed point, or none),
// then outlines and tone matching.
std::vector<Stroke> genericLineArt(const Smurf& surface, const Camera& camera, const LineArtOptions& o,
                                   std::size_t count, const std::function<std::optional<SmurfPoint>(std::size_t)>& seedAt) {
  checkOptions(o);
  Hatcher hatcher(surface, camera, o);
  const double step = hatcher.strokeLength() / 16.0;
  std::vector<Stroke> out = forEachSeed(count, o, [&](std::size_t i, std::vector<Stroke>& strokes) {
    const auto p = seedAt(i);
    if (!p || !p->normalDefined()) return;  // no hatching from a singular point
    const Vec3 n = p->normal(), toEye = glm::normalize(camera.eye() - p->position());
    const double facing = std::fabs(glm::dot(n, toEye));  // both sides are seen
    if (facing <= o.backfaceThreshold) return;
    const Curvature k = p->curvature();
    hatcher.hatch(p->position(), darkness(n, toEye, o, facing, true), k.dir1, k.dir2,
                  [&](const Vec3& heading, const CurvatureLineOptions& lo) {
                    CurvatureLineOptions on = lo;
                    on.throughUmbilics = true;
                    return traceCurvatureLine(surface, *p, heading, step, on).points;
                  }, strokes);
  });
  if (o.silhouettes || o.boundaries) {
    for (Stroke& s : outlineStrokes(surface, camera, o.outline)) {
      if (s.kind == StrokeKind::Silhouette ? o.silhouettes : o.boundaries) out.push_back(std::move(s));
    }
  }
  if (o.toneMatching) matchTone(surface, camera, o, true, hatcher.strokeLength(), out);
  return out;
}

}  // namespace

StrokeCandidates traceCandidates(const PolySmurf& mesh, const LineArtOptions& o) {
  checkOptions(o);
  const auto& m = mesh.mesh();
  const MeshCurvature& k = mesh.curvature();
  StrokeCandidates c;
  c.strokeLength = o.strokeLength > 0.0 ? o.strokeLength : 0.04 * mesh.bounds().diagonal();
  const std::vector<SurfaceSample> seeds = surfaceSeeds(mesh, o);
  c.strokes.resize(seeds.size());
  ParallelOptions po;
  po.threads = o.threads;
  po.progress = o.progress;
  po.label = "smurf lineart: candidates";
  parallelFor(seeds.size(), [&](std::size_t i) {
    CandidateStroke& cs = c.strokes[i];
    cs.seed = seeds[i];
    const Curvature& kv = k.curvature[m.triangles[cs.seed.face][0]];
    for (int f = 0; f < (o.crossHatching ? 2 : 1); ++f) {
      const Vec3 heading = f == 0 ? kv.dir1 : kv.dir2;
      if (heading == Vec3(0.0)) continue;
      CurvatureLineOptions lo;
      lo.family = f == 0 ? LineFamily::Max : LineFamily::Min;
      lo.maxLength = 0.5 * c.strokeLength;
      const auto a = traceCurvatureLine(mesh, cs.seed.face, cs.seed.position, -heading, lo).points;
      const auto b = traceCurvatureLine(mesh, cs.seed.face, cs.seed.position, heading, lo).points;
      cs.line[f] = joinHalves(a, b);
      cs.centre[f] = a.size() - 1;
    }
  }, po);
  return c;
}

namespace {

// The part of `line` within arc length `half` of point `centre` on either side (the ends
// interpolated).
std::vector<Vec3> around(const std::vector<Vec3>& line, std::size_t centre, double half) {
  std::vector<Vec3> before, after;
  for (int side = 0; side < 2; ++side) {
    std::vector<Vec3>& part = side == 0 ? before : after;
    double left = half;
    for (std::size_t i = centre;;) {
      const bool more = side == 0 ? i > 0 : i + 1 < line.size();
      if (!more) break;
      const std::size_t j = side == 0 ? i - 1 : i + 1;
      const double l = glm::length(line[j] - line[i]);
      if (l >= left) {
        if (left > 0.0) part.push_back(line[i] + (left / l) * (line[j] - line[i]));
        break;
      }
      left -= l;
      part.push_back(line[j]);
      i = j;
    }
  }
  std::vector<Vec3> out(before.rbegin(), before.rend());
  out.push_back(line[centre]);
  out.insert(out.end(), after.begin(), after.end());
  return out;
}

}  // namespace

std::vector<Stroke> lineArt(const PolySmurf& mesh, const StrokeCandidates& candidates, const Camera& camera,
                            const LineArtOptions& o) {
  checkOptions(o);
  if (o.separation > 0.0) {
    throw InvalidArgument("lineArt: evenly spaced placement (separation > 0) traces per view; use lineArt without candidates");
  }
  const double wanted = o.strokeLength > 0.0 ? o.strokeLength : 0.04 * mesh.bounds().diagonal();
  if (std::fabs(wanted - candidates.strokeLength) > 1e-12 * wanted) {
    throw InvalidArgument("lineArt: the candidates were traced for another stroke length");
  }
  Hatcher hatcher(mesh, camera, o);
  std::vector<Vec3> positions;
  for (const CandidateStroke& cs : candidates.strokes) positions.push_back(cs.seed.position);
  const std::vector<char> keep = keptByDistance(mesh, positions, camera, o);
  std::vector<Stroke> out = forEachSeed(candidates.strokes.size(), o, [&](std::size_t i, std::vector<Stroke>& strokes) {
    const CandidateStroke& cs = candidates.strokes[i];
    if (!keep[i]) return;
    const Vec3 n = mesh.faceNormal(cs.seed.face);
    const Vec3 toEye = glm::normalize(camera.eye() - cs.seed.position);
    const double facing = glm::dot(n, toEye);
    if (facing <= o.backfaceThreshold) return;
    const double dark = darkness(n, toEye, o, facing, false);
    for (int f = 0; f < 2; ++f) {
      const double length = drawnLength(f == 0 ? LineFamily::Max : LineFamily::Min, dark, candidates.strokeLength, o);
      if (length <= 0.0 || cs.line[f].size() < 2) continue;
      hatcher.emit(around(cs.line[f], cs.centre[f], 0.5 * length), strokes);
    }
  });
  finishMesh(mesh, camera, o, hatcher, out);
  return out;
}

std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const LineArtOptions& o) {
  if (const PolySmurf* mesh = surface.asMesh()) return meshLineArt(*mesh, camera, o);
  // Image-space seeds: one per cell of a grid over the picture, jittered.
  const double cell = std::max(1.0, std::sqrt(double(camera.width()) * camera.height() / double(std::max<std::size_t>(o.seeds, 1))));
  detail::SplitMix64 rng(o.seed);
  std::vector<std::pair<double, double>> pixels;
  for (double y = 0.0; y < camera.height(); y += cell) {
    for (double x = 0.0; x < camera.width(); x += cell) {
      const double px = x + rng.uniform() * cell;
      pixels.emplace_back(px, y + rng.uniform() * cell);
    }
  }
  const detail::ThreadLeases leases(surface);
  return genericLineArt(surface, camera, o, pixels.size(), [&](std::size_t i) {
    return leases.local().firstHit(camera.ray(pixels[i].first, pixels[i].second));
  });
}

std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const std::vector<SmurfPoint>& seeds,
                            const LineArtOptions& o) {
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (!surface.owns(seeds[i].surface())) {
      throw InvalidArgument("lineArt: seed " + std::to_string(i) + " is a point of " + seeds[i].surface().describe() +
                            ", not of " + surface.describe());
    }
  }
  return genericLineArt(surface, camera, o, seeds.size(), [&](std::size_t i) { return std::optional<SmurfPoint>(seeds[i]); });
}

void writeSvg(const std::vector<Stroke>& strokes, int width, int height, const std::filesystem::path& path,
              double millimetresPerPixel, double strokeWidth, double simplifyPixels) {
  if (width < 1 || height < 1 || !(millimetresPerPixel > 0.0) || !(strokeWidth > 0.0) || !(simplifyPixels >= 0.0)) {
    throw InvalidArgument("writeSvg: the size, millimetresPerPixel and strokeWidth must be positive, simplifyPixels >= 0");
  }
  detail::writeAtomically(path, "writing SVG '" + path.string() + "'", [&](const std::filesystem::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    char buf[64];
    auto num = [&](double x) {
      const auto r = std::to_chars(buf, buf + sizeof buf, std::round(x * 100.0) / 100.0, std::chars_format::general, 8);
      return std::string(buf, r.ptr);
    };
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
        << num(width * millimetresPerPixel) << "mm\" height=\"" << num(height * millimetresPerPixel) << "mm\" viewBox=\"0 0 "
        << width << ' ' << height << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    const char* names[3] = {"hatching", "silhouettes", "boundaries"};
    for (int kind = 0; kind < 3; ++kind) {
      // Pen travel: from the end of one stroke to the nearest start (or end, reversed) of the
      // rest, greedily; a stroke that starts where the last one ended continues its polyline
      // (the pen stays down), and every polyline is simplified within `simplifyPixels`.
      std::vector<const Stroke*> mine;
      std::vector<std::pair<detail::Point2, detail::Point2>> ends;
      for (const Stroke& s : strokes) {
        if (int(s.kind) != kind || s.points.empty()) continue;
        mine.push_back(&s);
        ends.emplace_back(s.points.front(), s.points.back());
      }
      const double w = strokeWidth * kindWidth(StrokeKind(kind)) / millimetresPerPixel;
      out << "<g id=\"" << names[kind] << "\" fill=\"none\" stroke=\"black\" stroke-width=\"" << num(w)
          << "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
      std::vector<detail::Point2> polyline;
      auto emit = [&] {
        if (polyline.empty()) return;
        out << "<polyline points=\"";
        std::pair<double, double> last{1e300, 1e300};
        bool firstPoint = true;
        for (const auto& p : detail::simplify(polyline, simplifyPixels)) {
          const double x = std::round(p.first * 100.0) / 100.0, y = std::round(p.second * 100.0) / 100.0;
          if (x == last.first && y == last.second) continue;  // no zero-length segments
          out << (firstPoint ? "" : " ") << num(x) << ',' << num(y);
          last = {x, y};
          firstPoint = false;
        }
        out << "\"/>\n";
        polyline.clear();
      };
      for (const auto& [i, reversed] : detail::penTravelOrder(ends)) {
        std::vector<detail::Point2> pts = mine[i]->points;
        if (reversed) std::reverse(pts.begin(), pts.end());
        const bool joins = !polyline.empty() && std::hypot(pts.front().first - polyline.back().first,
                                                            pts.front().second - polyline.back().second) < 0.01;
        if (!joins) emit();
        polyline.insert(polyline.end(), pts.begin() + (joins ? 1 : 0), pts.end());
      }
      emit();
      out << "</g>\n";
    }
    out << "</svg>\n";
    out.close();
    return bool(out);
  });
}

Image rasterize(const std::vector<Stroke>& strokes, int width, int height, double strokeWidthPixels) {
  if (!(strokeWidthPixels > 0.0)) throw InvalidArgument("rasterize: the stroke width must be positive");
  detail::InkRaster raster(width, height);
  for (const Stroke& s : strokes) raster.draw(s.points, strokeWidthPixels * kindWidth(s.kind), s.widths.empty() ? nullptr : &s.widths);
  Image image(width, height, Vec3(1.0));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) image.set(x, y, Vec3(1.0 - raster.ink(x, y)));
  }
  return image;
}

}  // namespace smurf
