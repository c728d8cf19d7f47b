#pragma once
// Anti-aliased stroke rasterisation onto an ink buffer (internal; see rasterize in line_art.h).

#include <cstdint>
#include <utility>
#include <vector>

namespace smurf::detail {

// Ink coverage per pixel in [0, 1] (0: white paper), row 0 at the top. A polyline is drawn as
// one shape: each pixel takes the largest coverage any of its segments gives it (the pixel's
// box filter across a strip `width` pixels wide, round caps), then the shape goes over the
// ink already there, 1 - (1 - ink)(1 - coverage), so overlapping strokes darken as ink does.
class InkRaster {
 public:
  InkRaster(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  double ink(int x, int y) const { return ink_[std::size_t(y) * width_ + x]; }
  // Mean ink over the pixels within `radius` (a square window) of (x, y), clipped.
  double meanInk(double x, double y, int radius) const;
  // Draws the polyline `points` (pixels) `width` pixels wide; widths[i], when given, scales
  // the width at point i (linear along each segment).
  void draw(const std::vector<std::pair<double, double>>& points, double width,
            const std::vector<double>* widths = nullptr);

 private:
  int width_, height_;
  std::vector<float> ink_, shape_;
  std::vector<std::uint32_t> touched_;
};

}  // namespace smurf::detail
