// Outlines of any surface in image space (see line_art.h: outlineStrokes).
//
// A grid of primary rays every `spacing` pixels; between two neighbouring samples an outline
// passes when they lie on different sheets (one ray misses, they hit different members of a
// set, or the depth jumps by more than the surface's slope explains). Each such crossing is
// bisected with further rays to a fraction of a pixel, and the crossings are linked square by
// square as in marching squares, then chained into polylines. Suggestive contours take the
// same grid and linking, with the radial curvature's sign changes as the crossings.


#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "merge.h"
#include "outlines.h"
#include "polyline.h"
#include "../core/parallel_chunks.h"
#include "../core/thread_leases.h"
#include "smurf/core/error.h"
#include "smurf/npr/line_art.h"
#include "smurf/render/parallel.h"

namespace smurf {
namespace {

// The weak outline test's share of OutlineOptions::minJump (see OutlineFinder::differ).
constexpr double kWeakJump = 0.4;

struct Sample {
  bool hit = false;
  double t = 0.0;
  Vec3 p{0.0};
  double facing = 0.0;  // |n . towards the eye|
  std::uint32_t member = 0;
  // Radial curvature with the normal turned towards the eye (suggestive contours; NaN where
  // the normal or the view's direction in the tangent plane is undefined), and that direction.
  double radial = std::numeric_limits<double>::quiet_NaN();
  Vec3 w{0.0};
};

struct Crossing {
  double x = 0.0, y = 0.0;  // image position
  Vec3 world{0.0};          // the nearer side's surface point next to it
  StrokeKind kind = StrokeKind::Silhouette;
  bool strong = true;       // found by the full test, not only by the weak one (hysteresis)
};

class OutlineFinder {
 public:
  OutlineFinder(const Smurf& surface, const Camera& camera, const OutlineOptions& o)
      : surface_(surface), camera_(camera), o_(o) {
    const Vec3 a = camera.ray(0.5 * camera.width(), 0.5 * camera.height()).direction;
    const Vec3 b = camera.ray(0.5 * camera.width() + 1.0, 0.5 * camera.height()).direction;
    pixelAngle_ = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
  }

  Sample cast(double x, double y, bool radial = false) const {
    const Ray r = camera_.ray(x, y);
    Sample s;
    const auto p = leases_.local().firstHit(r);
    if (!p) return s;
    s.hit = true;
    s.t = p->hit().t;
    s.p = p->position();
    s.facing = p->normalDefined() ? std::fabs(glm::dot(p->normal(), r.direction)) : 0.0;  // singular: as grazing
    s.member = p->hit().member;
    if (radial && p->normalDefined()) {
      // DeCarlo et al. 2003, Sect. 2: kappa_r = II(w, w) / |w|^2 with w the direction to the eye
      // in the tangent plane; seen from the side the normal points away from, the curvature's
      // sign turns with the normal.
      const Vec3 n = p->normal(), view = -r.direction;
      const Vec3 w = view - glm::dot(view, n) * n;
      const double ww = glm::dot(w, w);
      if (ww > 1e-12) {
        const Curvature k = p->curvature();
        const double a = glm::dot(w, k.dir1), b = glm::dot(w, k.dir2);
        s.radial = (k.k1 * a * a + k.k2 * b * b) / ww * (glm::dot(n, view) >= 0.0 ? 1.0 : -1.0);
        s.w = w / std::sqrt(ww);
      }
    }
    return s;
  }

  // The zero of the radial curvature between samples a and b of one sheet (opposite signs),
  // bisected with further rays; none where a ray in between leaves the sheet or finds no
  // radial curvature (next to a silhouette: the bracket would stay wide).
  std::optional<Crossing> refineRadial(Sample a, double xa, double ya, Sample b, double xb, double yb) const {
    // At least `refinements` bisections, and on until the bracket is short on the surface too
    // (near a silhouette a sliver of the picture spans much of it).
    for (int i = 0; i < std::max(o_.refinements, 24) && (i < o_.refinements || glm::length(b.p - a.p) > 1e-3 * diagonal_); ++i) {
      const double xm = 0.5 * (xa + xb), ym = 0.5 * (ya + yb);
      const Sample m = cast(xm, ym, true);
      if (!m.hit || std::isnan(m.radial) || differ(a, m, std::hypot(xm - xa, ym - ya)) ||
          differ(m, b, std::hypot(xb - xm, yb - ym))) {
        return std::nullopt;
      }
      if ((m.radial < 0.0) == (a.radial < 0.0)) {
        a = m, xa = xm, ya = ym;
      } else {
        b = m, xb = xm, yb = ym;
      }
    }
    if (glm::length(b.p - a.p) > 1e-3 * diagonal_) return std::nullopt;  // still not placed
    const double f = a.radial / (a.radial - b.radial);  // linear between the last two
    Crossing c;
    c.x = xa + f * (xb - xa);
    c.y = ya + f * (yb - ya);
    c.world = a.p + f * (b.p - a.p);
    c.kind = StrokeKind::Suggestive;
    return c;
  }

  // Do samples `pixels` apart lie on different sheets? On one smooth sheet the depth of
  // neighbouring rays differs by about footprint * tan(angle to the view); a jump three times
  // that plus OutlineOptions::minJump of the depth is a discontinuity (`weak`: plus
  // kWeakJump * minJump, the test an outline passes where it continues one found by the full
  // test). The slope is the facing side's: at an occlusion the far side may be grazing. Where
  // both sides are grazing, it is the steeper side's (two samples at one silhouette, whose
  // crossing towards the background draws it, differ by that much); a singular normal
  // (facing 0) explains any jump.
  bool differ(const Sample& a, const Sample& b, double pixels, bool weak = false) const {
    if (a.hit != b.hit) return true;
    if (!a.hit) return false;
    if (a.member != b.member) return true;
    const double hi = std::max(a.facing, b.facing);
    const double c = hi < o_.grazing ? std::min(a.facing, b.facing) : hi;
    if (!(c > 0.0)) return false;
    const double depth = std::min(a.t, b.t);
    const double footprint = pixels * pixelAngle_ * depth;
    const double jump = (weak ? kWeakJump : 1.0) * o_.minJump;
    return std::fabs(a.t - b.t) > 3.0 * footprint * std::sqrt(1.0 - c * c) / c + jump * depth;
  }

  // The crossing between samples a (at xa, ya) and b, bisected by the test that found it.
  Crossing refine(Sample a, double xa, double ya, Sample b, double xb, double yb, bool weak) const {
    for (int i = 0; i < o_.refinements; ++i) {
      const double xm = 0.5 * (xa + xb), ym = 0.5 * (ya + yb);
      const Sample m = cast(xm, ym);
      if (!differ(a, m, std::hypot(xm - xa, ym - ya), weak)) {
        a = m;
        xa = xm;
        ya = ym;
      } else {
        b = m;
        xb = xm;
        yb = ym;
      }
    }
    const Sample& near = !b.hit || (a.hit && a.t <= b.t) ? a : b;
    Crossing c;
    c.x = 0.5 * (xa + xb);
    c.y = 0.5 * (ya + yb);
    c.world = near.p;
    c.kind = near.facing < o_.grazing ? StrokeKind::Silhouette : StrokeKind::Boundary;
    c.strong = !weak;
    return c;
  }

 private:
  const Smurf& surface_;
  detail::ThreadLeases leases_{surface_};
  const Camera& camera_;
  const OutlineOptions& o_;
  double pixelAngle_ = 0.0;
  double diagonal_ = surface_.bounds().diagonal();
};

// The search grid: nx x ny samples over the picture at image positions xs x ys.
struct Grid {
  int nx = 0, ny = 0;
  std::vector<double> xs, ys;
  std::vector<Sample> samples;
  double x(int i) const { return xs[std::size_t(i)]; }
  double y(int j) const { return ys[std::size_t(j)]; }
  const Sample& at(int i, int j) const { return samples[std::size_t(j) * nx + i]; }
};

// Samples every about `spacing` pixels from edge to edge of the picture, cast here.
Grid castGrid(const OutlineFinder& finder, const Camera& camera, const OutlineOptions& o, bool radial) {
  Grid g;
  const double W = camera.width(), H = camera.height();
  g.nx = int(std::ceil(W / o.spacing)) + 1, g.ny = int(std::ceil(H / o.spacing)) + 1;
  for (int i = 0; i < g.nx; ++i) g.xs.push_back(double(i) * W / (g.nx - 1));
  for (int j = 0; j < g.ny; ++j) g.ys.push_back(double(j) * H / (g.ny - 1));
  g.samples.resize(std::size_t(g.nx) * g.ny);
  ParallelOptions po;
  po.threads = o.threads;
  parallelForPixels(g.nx, g.ny, [&](int i, int j) { g.samples[std::size_t(j) * g.nx + i] = finder.cast(g.x(i), g.y(j), radial); }, po);
  return g;
}

// The tone target's lattice (a ray through the centre of every other pixel) as the grid.
Grid latticeGrid(const detail::ToneTarget& target) {
  Grid g;
  g.nx = int(target.columns.size()), g.ny = int(target.rows.size());
  for (int c : target.columns) g.xs.push_back(c + 0.5);
  for (int r : target.rows) g.ys.push_back(r + 0.5);
  g.samples.resize(target.lattice.size());
  for (std::size_t k = 0; k < target.lattice.size(); ++k) {
    const auto& seen = target.lattice[k];
    Sample& s = g.samples[k];
    s.hit = seen.hit;
    s.t = seen.t;
    s.p = seen.p;
    s.facing = seen.facing;  // 0 at a singular point: as grazing
    s.member = seen.member;
  }
  return g;
}

// How the samples at the two ends of a grid edge differ: not at all, by the weak test only
// (an outline there continues one found elsewhere, hysteresis), or by the full test.
enum class Crossed : std::uint8_t { No, Weak, Strong };

// A crossing on the grid edge from sample (i, j) to its right (vertical false) or lower neighbour.
struct Candidate {
  int i, j;
  bool vertical;
  bool weak;
};

// The crossings of the grid's edges where `crossed` says, placed by `refine` (in parallel),
// linked square by square as in marching squares and chained into polylines. Weak crossings
// stay only between strong ones of their chain (hysteresis, as in Canny's edge detector: an
// outline whose depth jump dips below the full test stays whole instead of falling into
// dashes, and no outline grows from weak crossings alone). Chains are split where the kind changes (the junction point belongs to both runs;
// runs shorter than `minRun` pixels take their neighbour's kind first, detail::smoothKinds).
template <class CrossedTest, class Refine>
std::vector<Stroke> contourStrokes(const Grid& g, CrossedTest crossed, Refine refine, double minRun) {
  std::vector<Candidate> candidates;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      for (const bool vertical : {false, true}) {
        const int i2 = vertical ? i : i + 1, j2 = vertical ? j + 1 : j;
        if (i2 >= g.nx || j2 >= g.ny) continue;
        const Crossed c = crossed(i, j, i2, j2);
        if (c != Crossed::No) candidates.push_back({i, j, vertical, c == Crossed::Weak});
      }
    }
  }
  std::vector<std::optional<Crossing>> placed(candidates.size());
  detail::parallelChunks(candidates.size(), 1, 0, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const Candidate c = candidates[k];
      placed[k] = refine(c.i, c.j, c.vertical ? c.i : c.i + 1, c.vertical ? c.j + 1 : c.j, c.weak);
    }
  });
  std::vector<Crossing> crossings;
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> hId(g.samples.size(), kNone), vId(g.samples.size(), kNone);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (!placed[k]) continue;
    const auto& c = candidates[k];
    (c.vertical ? vId : hId)[std::size_t(c.j) * g.nx + c.i] = std::uint32_t(crossings.size());
    crossings.push_back(*placed[k]);
  }

  // Marching squares: link the crossings on the sides of each square of four samples.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> segments;
  auto dist = [&](std::uint32_t a, std::uint32_t b) {
    return std::hypot(crossings[a].x - crossings[b].x, crossings[a].y - crossings[b].y);
  };
  const int nx = g.nx;
  for (int j = 0; j + 1 < g.ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const std::size_t q = std::size_t(j) * nx + i;
      std::uint32_t side[4] = {hId[q], vId[q + 1], hId[q + nx], vId[q]};  // top, right, bottom, left
      std::uint32_t s[4];
      int n = 0;
      for (std::uint32_t id : side) {
        if (id != kNone) s[n++] = id;
      }
      if (n == 2) {
        segments.emplace_back(s[0], s[1]);
      } else if (n == 3) {  // a contour ends on another one: join the closest two
        int bi = 0;
        double best = 1e300;
        for (int a = 0; a < 3; ++a) {
          const double d = dist(s[a], s[(a + 1) % 3]);
          if (d < best) best = d, bi = a;
        }
        segments.emplace_back(s[bi], s[(bi + 1) % 3]);
      } else if (n == 4) {  // two contours pass: pair the sides so that they stay short
        if (dist(s[0], s[1]) + dist(s[2], s[3]) <= dist(s[0], s[3]) + dist(s[1], s[2])) {
          segments.emplace_back(s[0], s[1]);
          segments.emplace_back(s[2], s[3]);
        } else {
          segments.emplace_back(s[0], s[3]);
          segments.emplace_back(s[1], s[2]);
        }
      }
    }
  }

  std::vector<Stroke> out;
  std::vector<detail::Point2> points;
  std::vector<StrokeKind> kinds;
  for (auto chain : detail::chainEdges(segments)) {
    auto strong = [&](std::uint32_t id) { return crossings[id].strong; };
    if (std::none_of(chain.begin(), chain.end(), strong)) continue;
    if (chain.front() != chain.back()) {  // open: weak crossings kept only where they bridge
      chain.erase(std::find_if(chain.rbegin(), chain.rend(), strong).base(), chain.end());
      chain.erase(chain.begin(), std::find_if(chain.begin(), chain.end(), strong));
    }
    points.clear();
    kinds.clear();
    for (std::uint32_t id : chain) {
      points.emplace_back(crossings[id].x, crossings[id].y);
      kinds.push_back(crossings[id].kind);
    }
    detail::smoothKinds(points, kinds, minRun);
    Stroke run;
    for (std::size_t k = 0; k < chain.size(); ++k) {
      const Crossing& c = crossings[chain[k]];
      if (!run.points.empty() && kinds[k] != run.kind) {  // the new run starts at the last point
        const auto lastPoint = run.points.back();
        const Vec3 lastWorld = run.world.back();
        if (run.points.size() >= 2) out.push_back(run);
        run.points = {lastPoint};
        run.world = {lastWorld};
      }
      run.kind = kinds[k];
      run.points.emplace_back(c.x, c.y);
      run.world.push_back(c.world);
    }
    if (run.points.size() >= 2) out.push_back(std::move(run));
  }
  return out;
}

void checkOutlineOptions(const OutlineOptions& o) {
  if (!(o.spacing >= 0.25 && o.spacing <= 64.0) || o.refinements < 0 || o.refinements > 40 ||
      !(o.grazing > 0.0 && o.grazing < 1.0) || !(o.minJump >= 0.0) || !(o.minLength >= 0.0) || !(o.minLoopLength >= 0.0) ||
      !(o.joinGap >= 0.0 && o.joinGap <= 100.0) || !(o.suggestiveThreshold >= 0.0 && std::isfinite(o.suggestiveThreshold))) {
    throw InvalidArgument("OutlineOptions: spacing must lie in [0.25, 64] pixels, refinements in [0, 40], "
                          "grazing in (0, 1), minJump, minLength and minLoopLength >= 0, joinGap in [0, 100] pixels, "
                          "suggestiveThreshold finite and >= 0");
  }
}

}  // namespace

std::vector<Stroke> outlineStrokes(const Smurf& surface, const Camera& camera, const OutlineOptions& o) {
  return detail::outlineStrokes(surface, camera, o, nullptr);
}

std::vector<Stroke> detail::outlineStrokes(const Smurf& surface, const Camera& camera, const OutlineOptions& o,
                                           const ToneTarget* lattice) {
  checkOutlineOptions(o);
  if (!o.silhouettes && !o.boundaries) return {};
  const OutlineFinder finder(surface, camera, o);
  const bool reuse = lattice && !lattice->lattice.empty() && o.spacing == 2.0 && lattice->width == camera.width() &&
                     lattice->height == camera.height();
  const Grid g = reuse ? latticeGrid(*lattice) : castGrid(finder, camera, o, false);
  std::vector<Stroke> out = contourStrokes(
      g,
      [&](int i, int j, int i2, int j2) {
        const Sample &a = g.at(i, j), &b = g.at(i2, j2);
        const double pixels = std::hypot(g.x(i2) - g.x(i), g.y(j2) - g.y(j));
        return finder.differ(a, b, pixels) ? Crossed::Strong : finder.differ(a, b, pixels, true) ? Crossed::Weak : Crossed::No;
      },
      [&](int i, int j, int i2, int j2, bool weak) {
        return std::optional(finder.refine(g.at(i, j), g.x(i), g.y(j), g.at(i2, j2), g.x(i2), g.y(j2), weak));
      },
      o.minLength);
  // Pieces that continue one another joined; short outlines (bumps of a rough surface
  // occluding themselves) and small loops left out.
  detail::finishOutlines(out, o);
  return out;
}

std::vector<Stroke> suggestiveContourStrokes(const Smurf& surface, const Camera& camera, const OutlineOptions& o) {
  checkOutlineOptions(o);
  const OutlineFinder finder(surface, camera, o);
  const Grid g = castGrid(finder, camera, o, true);
  const double D = surface.bounds().diagonal(), threshold = o.suggestiveThreshold / (D * D);
  // The derivative of kappa_r along w at sample (i, j), world units: kappa_r's picture gradient
  // (central differences over the grid, one-sided at its edges and next to other sheets) times
  // the picture's displacement of a small step along w, over the step.
  auto derivative = [&](int i, int j) {
    const Sample& s = g.at(i, j);
    auto slope = [&](int di, int dj) {
      const int i0 = std::max(i - di, 0), j0 = std::max(j - dj, 0);
      const int i1 = std::min(i + di, g.nx - 1), j1 = std::min(j + dj, g.ny - 1);
      const Sample &a = g.at(i0, j0), &b = g.at(i1, j1);
      const double span = std::hypot(g.x(i1) - g.x(i0), g.y(j1) - g.y(j0));
      if (!(span > 0.0) || std::isnan(a.radial) || std::isnan(b.radial) || finder.differ(a, b, span)) return 0.0;
      return (b.radial - a.radial) / span;
    };
    const double gx = slope(1, 0), gy = slope(0, 1);
    const double step = 1e-3 * D;
    const auto p0 = camera.project(s.p), p1 = camera.project(s.p + step * s.w);
    if (!p0 || !p1) return 0.0;
    return (gx * (p1->first - p0->first) + gy * (p1->second - p0->second)) / step;
  };
  std::vector<Stroke> out = contourStrokes(
      g,
      [&](int i, int j, int i2, int j2) {
        const Sample &a = g.at(i, j), &b = g.at(i2, j2);
        return a.hit && b.hit && !std::isnan(a.radial) && !std::isnan(b.radial) && (a.radial < 0.0) != (b.radial < 0.0) &&
                       !finder.differ(a, b, std::hypot(g.x(i2) - g.x(i), g.y(j2) - g.y(j)))
                   ? Crossed::Strong
                   : Crossed::No;
      },
      [&](int i, int j, int i2, int j2, bool) -> std::optional<Crossing> {
        if (!(0.5 * (derivative(i, j) + derivative(i2, j2)) > threshold)) return std::nullopt;  // shrinking towards the eye
        return finder.refineRadial(g.at(i, j), g.x(i), g.y(j), g.at(i2, j2), g.x(i2), g.y(j2));
      },
      0.0);  // one kind
  detail::finishOutlines(out, o);
  return out;
}

}  // namespace smurf
