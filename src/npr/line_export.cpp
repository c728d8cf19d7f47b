// Strokes and curvature lines as PolyData (see strokePolyData and curvatureLinePolyData).

#include <cmath>

#include "smurf/npr/curvature_lines.h"
#include "smurf/npr/line_art.h"

namespace smurf {

namespace {

// Appends a polyline of `points` to `out` as one line; returns its first point's index.
std::uint32_t addLine(PolyData& out, const std::vector<Vec3>& points) {
  const auto first = std::uint32_t(out.points.size());
  std::vector<std::uint32_t> line(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) line[k] = first + std::uint32_t(k);
  out.points.insert(out.points.end(), points.begin(), points.end());
  out.lines.push_back(std::move(line));
  return first;
}

}  // namespace

PolyData strokePolyData(const std::vector<Stroke>& strokes) {
  PolyData out;
  std::vector<double> kind, width, image, stroke;
  for (std::size_t s = 0; s < strokes.size(); ++s) {
    const Stroke& st = strokes[s];
    if (st.points.size() < 2) continue;
    std::vector<Vec3> points = st.world;
    if (points.size() != st.points.size()) {  // no surface points: the picture's plane
      points.clear();
      for (const auto& [x, y] : st.points) points.emplace_back(x, y, 0.0);
    }
    addLine(out, points);
    for (std::size_t k = 0; k < st.points.size(); ++k) {
      kind.push_back(double(int(st.kind)));
      width.push_back(k < st.widths.size() ? st.widths[k] : 1.0);
      image.push_back(st.points[k].first);
      image.push_back(st.points[k].second);
      stroke.push_back(double(s));
    }
  }
  out.addArray("kind", 1, std::move(kind));
  out.addArray("width", 1, std::move(width));
  out.addArray("image", 2, std::move(image));
  out.addArray("stroke", 1, std::move(stroke));
  return out;
}

PolyData curvatureLinePolyData(const std::vector<CurvatureLine>& lines) {
  PolyData out;
  std::vector<double> index, arc;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const auto& points = lines[l].points;
    if (points.size() < 2) continue;
    addLine(out, points);
    double s = 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (k) s += glm::length(points[k] - points[k - 1]);
      index.push_back(double(l));
      arc.push_back(s);
    }
  }
  out.addArray("line", 1, std::move(index));
  out.addArray("arc_length", 1, std::move(arc));
  return out;
}

}  // namespace smurf
