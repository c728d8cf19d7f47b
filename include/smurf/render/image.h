#pragma once
/// @file
/// RGB images and their output through OpenImageIO.

#include <filesystem>
#include <vector>

#include "smurf/core/vec.h"

namespace smurf {

/// A linear-light or display RGB image, float per channel, row 0 at the top.
class Image {
 public:
  /// A width x height image filled with `fill`. Throws InvalidArgument for sizes below 1 or
  /// above 32768 per side.
  Image(int width, int height, const Vec3& fill = Vec3(0.0));

  int width() const { return width_; }
  int height() const { return height_; }
  Vec3 at(int x, int y) const;
  void set(int x, int y, const Vec3& rgb);
  /// Copies `other` into this image with its top-left corner at (x, y), clipped.
  void paste(const Image& other, int x, int y);
  /// Blends `rgb` into pixel (x, y) with opacity `alpha` in [0, 1]; ignores pixels outside.
  void blend(int x, int y, const Vec3& rgb, double alpha);
  /// An anti-aliased line from (x0, y0) to (x1, y1) in pixel coordinates, `width` pixels
  /// wide (splatted samples every quarter pixel).
  void drawLine(double x0, double y0, double x1, double y1, const Vec3& rgb, double width = 1.0);

  /// The interleaved RGB floats, row by row.
  const std::vector<float>& data() const { return data_; }

 private:
  int width_, height_;
  std::vector<float> data_;
};

/// Writes `image` to `path`; the format follows the extension. PNG (.png: 8-bit RGB) is
/// written by smurf itself; the others (.exr, .tif, .jpg, ...) through OpenImageIO, which in
/// the shared build lives in the module libsmurf_oiio.so installed next to libsmurf_render and
/// loaded on the first such image read or written (its 260 libraries took 0.24 s to load).
/// 8-bit formats get values clamped to [0, 1] and rounded to the nearest of 256 levels (NaN
/// as 0); .exr keeps the floats (as half). The
/// file is written under a temporary name in the same folder and renamed when complete, so
/// a failed write never leaves a half file. Throws FileError naming the path and the
/// problem.
void writeImage(const Image& image, const std::filesystem::path& path);

/// Reads an image written by writeImage (or any RGB(A) file OpenImageIO reads) for tests and
/// tools. Throws FileError naming the path and the problem.
Image readImage(const std::filesystem::path& path);

}  // namespace smurf
