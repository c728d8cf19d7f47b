// Stroke visibility (see visibility.h).

#include "visibility.h"

#include <algorithm>
#include <cmath>

namespace smurf::detail {

// Splits a world polyline into the runs of points visible from the camera, in pixels.
// Segments longer than a pixel are sampled at about one pixel. `widths` (one per point of
// `line`, or null) go with the points into the runs.
void visibleRuns(const Camera& camera, const Visibility& seen, const std::vector<Vec3>& line, StrokeKind kind,
                 std::vector<Stroke>& out, const std::vector<double>* widths, const std::vector<Vec3>* probes) {
  Stroke run{kind, {}, {}, {}};
  auto flush = [&] {
    if (run.points.size() >= 2) out.push_back(run);
    run.points.clear();
    run.world.clear();
    run.widths.clear();
  };
  auto visit = [&](const Vec3& p, double width, const Vec3& probe) {
    const auto px = camera.project(p);
    if (px && seen(p + probe, *px)) {
      run.points.push_back(*px);
      run.world.push_back(p);
      if (widths) run.widths.push_back(width);
    } else {
      flush();
    }
  };
  auto widthAt = [&](std::size_t i) { return widths ? (*widths)[i] : 1.0; };
  auto probeAt = [&](std::size_t i) { return probes ? (*probes)[i] : Vec3(0.0); };
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (i > 0) {
      const auto a = camera.project(line[i - 1]), b = camera.project(line[i]);
      const double pixels = a && b ? std::hypot(b->first - a->first, b->second - a->second) : 1.0;
      const int n = std::clamp(int(pixels), 1, 64);
      for (int k = 1; k < n; ++k) {
        const double f = double(k) / n;
        visit(line[i - 1] + f * (line[i] - line[i - 1]), widthAt(i - 1) + f * (widthAt(i) - widthAt(i - 1)),
              probeAt(i - 1) + f * (probeAt(i) - probeAt(i - 1)));
      }
    }
    visit(line[i], widthAt(i), probeAt(i));
  }
  flush();
}

}  // namespace smurf::detail
