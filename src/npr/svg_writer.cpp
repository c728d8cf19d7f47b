// The SVG writer of line art (see writeSvg in line_art.h): strokes grouped by kind, in an
// order that keeps the pen's travel short, each polyline simplified.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>

#include "../core/atomic_write.h"
#include "polyline.h"
#include "stroke_style.h"
#include "smurf/core/error.h"
#include "smurf/npr/line_art.h"

namespace smurf {

void writeSvg(const std::vector<Stroke>& strokes, int width, int height, const std::filesystem::path& path,
              double millimetresPerPixel, double strokeWidth, double simplifyPixels, double minLengthMillimetres) {
  if (width < 1 || height < 1 || !(millimetresPerPixel > 0.0) || !(strokeWidth > 0.0) || !(simplifyPixels >= 0.0) ||
      !(minLengthMillimetres >= 0.0)) {
    throw InvalidArgument("writeSvg: the size, millimetresPerPixel and strokeWidth must be positive, simplifyPixels and "
                          "minLengthMillimetres >= 0");
  }
  const double minLength = minLengthMillimetres / millimetresPerPixel;  // pixels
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
    const char* names[4] = {"hatching", "silhouettes", "boundaries", "suggestive"};
    for (int kind = 0; kind < 4; ++kind) {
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
      if (kind == int(StrokeKind::Suggestive) && mine.empty()) continue;  // that group only when drawn
      const double w = strokeWidth * detail::kindWidth(StrokeKind(kind)) / millimetresPerPixel;
      out << "<g id=\"" << names[kind] << "\" fill=\"none\" stroke=\"black\" stroke-width=\"" << num(w)
          << "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
      std::vector<detail::Point2> polyline;
      auto emit = [&] {
        const std::vector<detail::Point2> simple = detail::simplify(polyline, simplifyPixels);
        polyline.clear();
        if (simple.empty() || detail::polylineLength(simple) < minLength) return;
        out << "<polyline points=\"";
        std::pair<double, double> last{1e300, 1e300};
        bool firstPoint = true;
        for (const auto& p : simple) {
          const double x = std::round(p.first * 100.0) / 100.0, y = std::round(p.second * 100.0) / 100.0;
          if (x == last.first && y == last.second) continue;  // no zero-length segments
          out << (firstPoint ? "" : " ") << num(x) << ',' << num(y);
          last = {x, y};
          firstPoint = false;
        }
        out << "\"/>\n";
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

}  // namespace smurf
