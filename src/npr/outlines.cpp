// Outlines of any surface in image space (see line_art.h: outlineStrokes).
//
// A grid of primary rays every `spacing` pixels; between two neighbouring samples an outline
// passes when they lie on different sheets (one ray misses, they hit different members of a
// set, or the depth jumps by more than the surface's slope explains). Each such crossing is
// bisected with further rays to a fraction of a pixel, and the crossings are linked square by
// square as in marching squares, then chained into polylines.


#include <algorithm>
#include <cmath>

#include "polyline.h"
#include "../core/parallel_chunks.h"
#include "../core/thread_leases.h"
#include "smurf/core/error.h"
#include "smurf/npr/line_art.h"
#include "smurf/render/parallel.h"

namespace smurf {
namespace {

struct Sample {
  bool hit = false;
  double t = 0.0;
  Vec3 p{0.0};
  double facing = 0.0;  // |n . towards the eye|
  std::uint32_t member = 0;
};

struct Crossing {
  double x = 0.0, y = 0.0;  // image position
  Vec3 world{0.0};          // the nearer side's surface point next to it
  StrokeKind kind = StrokeKind::Silhouette;
};

class OutlineFinder {
 public:
  OutlineFinder(const Smurf& surface, const Camera& camera, const OutlineOptions& o)
      : surface_(surface), camera_(camera), o_(o) {
    const Vec3 a = camera.ray(0.5 * camera.width(), 0.5 * camera.height()).direction;
    const Vec3 b = camera.ray(0.5 * camera.width() + 1.0, 0.5 * camera.height()).direction;
    pixelAngle_ = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
  }

  Sample cast(double x, double y) const {
    const Ray r = camera_.ray(x, y);
    Sample s;
    const auto p = leases_.local().firstHit(r);
    if (!p) return s;
    s.hit = true;
    s.t = p->hit().t;
    s.p = p->position();
    s.facing = p->normalDefined() ? std::fabs(glm::dot(p->normal(), r.direction)) : 0.0;  // singular: as grazing
    s.member = p->hit().member;
    return s;
  }

  // Do samples `pixels` apart lie on different sheets? On one smooth sheet the depth of
  // neighbouring rays differs by about footprint * tan(angle to the view); a jump three times
  // that plus OutlineOptions::minJump of the depth is a discontinuity. Two grazing samples count as one sheet:
  // both lie at the same silhouette, which the crossing towards the background draws.
  bool differ(const Sample& a, const Sample& b, double pixels) const {
    if (a.hit != b.hit) return true;
    if (!a.hit) return false;
    if (a.member != b.member) return true;
    const double c = std::max(a.facing, b.facing);
    if (c < o_.grazing) return false;
    const double depth = std::min(a.t, b.t);
    const double footprint = pixels * pixelAngle_ * depth;
    return std::fabs(a.t - b.t) > 3.0 * footprint * std::sqrt(1.0 - c * c) / c + o_.minJump * depth;
  }

  // The crossing between samples a (at xa, ya) and b, bisected.
  Crossing refine(Sample a, double xa, double ya, Sample b, double xb, double yb) const {
    for (int i = 0; i < o_.refinements; ++i) {
      const double xm = 0.5 * (xa + xb), ym = 0.5 * (ya + yb);
      const Sample m = cast(xm, ym);
      if (!differ(a, m, std::hypot(xm - xa, ym - ya))) {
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
    return c;
  }

 private:
  const Smurf& surface_;
  detail::ThreadLeases leases_{surface_};
  const Camera& camera_;
  const OutlineOptions& o_;
  double pixelAngle_ = 0.0;
};

}  // namespace

std::vector<Stroke> outlineStrokes(const Smurf& surface, const Camera& camera, const OutlineOptions& o) {
  if (!(o.spacing >= 0.25 && o.spacing <= 64.0) || o.refinements < 0 || o.refinements > 40 ||
      !(o.grazing > 0.0 && o.grazing < 1.0) || !(o.minJump >= 0.0) || !(o.minLength >= 0.0)) {
    throw InvalidArgument("OutlineOptions: spacing must lie in [0.25, 64] pixels, refinements in [0, 40], "
                          "grazing in (0, 1), minJump and minLength >= 0");
  }
  if (!o.silhouettes && !o.boundaries) return {};
  const OutlineFinder finder(surface, camera, o);
  const int W = camera.width(), H = camera.height();
  const int nx = int(std::ceil(W / o.spacing)) + 1, ny = int(std::ceil(H / o.spacing)) + 1;
  auto px = [&](int i) { return double(i) * W / (nx - 1); };
  auto py = [&](int j) { return double(j) * H / (ny - 1); };
  std::vector<Sample> grid(std::size_t(nx) * ny);
  ParallelOptions po;
  po.threads = o.threads;
  parallelForPixels(nx, ny, [&](int i, int j) { grid[std::size_t(j) * nx + i] = finder.cast(px(i), py(j)); }, po);
  auto at = [&](int i, int j) -> const Sample& { return grid[std::size_t(j) * nx + i]; };

  // Crossings on the grid's edges: horizontal edge (i, j)-(i+1, j) and vertical (i, j)-(i, j+1).
  struct Candidate {
    int i, j;
    bool vertical;
  };
  std::vector<Candidate> candidates;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx && finder.differ(at(i, j), at(i + 1, j), px(i + 1) - px(i))) candidates.push_back({i, j, false});
      if (j + 1 < ny && finder.differ(at(i, j), at(i, j + 1), py(j + 1) - py(j))) candidates.push_back({i, j, true});
    }
  }
  std::vector<Crossing> crossings(candidates.size());
  detail::parallelChunks(candidates.size(), 1, 0, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const auto [i, j, vertical] = candidates[k];
      const int i2 = vertical ? i : i + 1, j2 = vertical ? j + 1 : j;
      crossings[k] = finder.refine(at(i, j), px(i), py(j), at(i2, j2), px(i2), py(j2));
    }
  });
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> hId(grid.size(), kNone), vId(grid.size(), kNone);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const auto& c = candidates[k];
    (c.vertical ? vId : hId)[std::size_t(c.j) * nx + c.i] = std::uint32_t(k);
  }

  // Marching squares: link the crossings on the sides of each square of four samples.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> segments;
  auto dist = [&](std::uint32_t a, std::uint32_t b) {
    return std::hypot(crossings[a].x - crossings[b].x, crossings[a].y - crossings[b].y);
  };
  for (int j = 0; j + 1 < ny; ++j) {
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
      } else if (n == 3) {  // an outline ends on another one: join the closest two
        int bi = 0;
        double best = 1e300;
        for (int a = 0; a < 3; ++a) {
          const double d = dist(s[a], s[(a + 1) % 3]);
          if (d < best) best = d, bi = a;
        }
        segments.emplace_back(s[bi], s[(bi + 1) % 3]);
      } else if (n == 4) {  // two outlines pass: pair the sides so that they stay short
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

  // Polylines, split where the kind changes (the junction point belongs to both runs).
  std::vector<Stroke> out;
  for (const auto& chain : detail::chainEdges(segments)) {
    Stroke run;
    for (std::size_t k = 0; k < chain.size(); ++k) {
      const Crossing& c = crossings[chain[k]];
      if (!run.points.empty() && c.kind != run.kind) {  // the new run starts at the last point
        const auto lastPoint = run.points.back();
        const Vec3 lastWorld = run.world.back();
        if (run.points.size() >= 2) out.push_back(run);
        run.points = {lastPoint};
        run.world = {lastWorld};
      }
      run.kind = c.kind;
      run.points.emplace_back(c.x, c.y);
      run.world.push_back(c.world);
    }
    if (run.points.size() >= 2) out.push_back(std::move(run));
  }
  // Short outlines (bumps of a rough surface occluding themselves) are left out.
  std::erase_if(out, [&](const Stroke& st) {
    const bool wanted = st.kind == StrokeKind::Silhouette ? o.silhouettes : o.boundaries;
    return !wanted || detail::polylineLength(st.points) < o.minLength;
  });
  return out;
}

}  // namespace smurf
