// Anti-aliased stroke rasterisation (see ink_raster.h).

#include "ink_raster.h"

#include <algorithm>
#include <cmath>

namespace smurf::detail {

InkRaster::InkRaster(int width, int height)
    : width_(width), height_(height), ink_(std::size_t(width) * height, 0.0f), shape_(ink_.size(), 0.0f) {}

double InkRaster::meanInk(double x, double y, int radius) const {
  const int cx = int(std::floor(x)), cy = int(std::floor(y));
  double sum = 0.0;
  int n = 0;
  for (int py = std::max(0, cy - radius); py <= std::min(height_ - 1, cy + radius); ++py) {
    for (int px = std::max(0, cx - radius); px <= std::min(width_ - 1, cx + radius); ++px) {
      sum += ink_[std::size_t(py) * width_ + px];
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

void InkRaster::draw(const std::vector<std::pair<double, double>>& points, double width,
                     const std::vector<double>* widths) {
  auto segment = [&](std::size_t i, std::size_t j) {
    const double ax = points[i].first, ay = points[i].second, bx = points[j].first, by = points[j].second;
    const double ha = 0.5 * width * (widths ? (*widths)[i] : 1.0), hb = 0.5 * width * (widths ? (*widths)[j] : 1.0);
    const double reach = std::max(ha, hb) + 1.0;
    const int x0 = std::max(0, int(std::floor(std::min(ax, bx) - reach)));
    const int x1 = std::min(width_ - 1, int(std::ceil(std::max(ax, bx) + reach)));
    const int y0 = std::max(0, int(std::floor(std::min(ay, by) - reach)));
    const int y1 = std::min(height_ - 1, int(std::ceil(std::max(ay, by) + reach)));
    const double dx = bx - ax, dy = by - ay, ll = dx * dx + dy * dy;
    for (int py = y0; py <= y1; ++py) {
      for (int px = x0; px <= x1; ++px) {
        const double cx = px + 0.5 - ax, cy = py + 0.5 - ay;
        const double s = ll > 0.0 ? std::clamp((cx * dx + cy * dy) / ll, 0.0, 1.0) : 0.0;
        const double d = std::hypot(cx - s * dx, cy - s * dy);
        const double h = ha + s * (hb - ha);
        // The pixel's extent [d - 1/2, d + 1/2] across the strip [-h, h].
        const double cover = std::min(d + 0.5, h) - std::max(d - 0.5, -h);
        if (cover <= 0.0) continue;
        const std::size_t k = std::size_t(py) * width_ + px;
        if (shape_[k] == 0.0f) touched_.push_back(std::uint32_t(k));
        shape_[k] = std::max(shape_[k], float(std::min(cover, 1.0)));
      }
    }
  };
  if (points.size() == 1) segment(0, 0);
  for (std::size_t i = 1; i < points.size(); ++i) segment(i - 1, i);
  for (std::uint32_t k : touched_) {
    ink_[k] = 1.0f - (1.0f - ink_[k]) * (1.0f - shape_[k]);
    shape_[k] = 0.0f;
  }
  touched_.clear();
}

}  // namespace smurf::detail
