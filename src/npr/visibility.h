#pragma once
// Line art's hidden-part removal (Rossl & Kobbelt, Sect. 4): whether a stroke point is seen,
// and a polyline cut into its visible runs.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "../core/thread_leases.h"
#include "smurf/npr/line_art.h"
#include "smurf/render/parallel.h"

namespace smurf::detail {

// Whether a stroke point is seen from the eye. Ray casting: a ray from the eye to the point
// meets no surface more than `tolerance` before it. The paper's depth buffer: one primary
// ray per pixel first; a point is seen when it is no farther than the surface at the four
// pixel centres around it (the farthest of them) plus `tolerance` (the paper's offset of the
// strokes towards the viewer).
class Visibility {
 public:
  Visibility(const Smurf& surface, const Camera& camera, const LineArtOptions& o)
      : leases_(surface), camera_(camera), tolerance_(2e-3 * surface.bounds().diagonal()),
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
    return seenInDepth(depth_, camera_.width(), camera_.height(), dist, px, tolerance_);
  }

  // The depth buffer's test: a point `dist` from the eye, seen at image position px, is seen
  // when it is no farther than the surface at the four pixel centres around it (the
  // farthest of them; `depth` row by row, infinite where nothing is seen) plus `tolerance`.
  static bool seenInDepth(const std::vector<double>& depth, int W, int H, double dist,
                          const std::pair<double, double>& px, double tolerance) {
    const int x0 = int(std::floor(px.first - 0.5)), y0 = int(std::floor(px.second - 0.5));
    double far = 0.0;
    for (int y = y0; y <= y0 + 1; ++y) {
      for (int x = x0; x <= x0 + 1; ++x) {
        far = std::max(far, depth[std::size_t(std::clamp(y, 0, H - 1)) * W + std::clamp(x, 0, W - 1)]);
      }
    }
    return dist <= far + tolerance;
  }

  double tolerance() const { return tolerance_; }

 private:
  detail::ThreadLeases leases_;  // the surface, one lease per worker thread
  const Camera& camera_;
  double tolerance_;
  bool buffered_;
  std::vector<double> depth_;
};

// Splits a world polyline into the runs of points visible from the camera, in pixels.
// Segments longer than a pixel are sampled at about one pixel. `widths` (one per point of
// `line`, or null) go with the points into the runs. `probes` (one offset per point, or null):
// each point's visibility is tested at the point plus its offset (a smooth silhouette's
// points, moved off the faces that stick out past them).
void visibleRuns(const Camera& camera, const Visibility& seen, const std::vector<Vec3>& line, StrokeKind kind,
                 std::vector<Stroke>& out, const std::vector<double>* widths = nullptr,
                 const std::vector<Vec3>* probes = nullptr);

}  // namespace smurf::detail
