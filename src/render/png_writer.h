#pragma once
// PNG files written by smurf itself (internal): 8-bit RGB, zlib's deflate, no OpenImageIO. A
// picture is the library's most common output, and loading OpenImageIO's module for it took
// 0.24 s of every `smurf render` (its 260 shared libraries), more than rendering a 1024^2
// mesh picture. Other formats still go through the module.

#include <filesystem>
#include <string>

namespace smurf::detail {

// The 8-bit value PNG stores for a colour channel: the level nearest to v clamped to [0, 1]
// (v * 255 in double, which is exact, then rounded; OpenImageIO's float arithmetic can round a
// value within 1e-7 of a half-way point the other way); NaN as 0.
unsigned char pngLevel(float v);

// Writes the width x height picture `rgb` (3 floats a pixel, rows from the top) to `path` as
// an 8-bit RGB PNG. False, with `error` saying why, when the file cannot be written.
bool writePng(const std::filesystem::path& path, int width, int height, const float* rgb, std::string& error);

}  // namespace smurf::detail
