#pragma once
/// @file
/// Colour scales for signed quantities (curvature) and a legend drawn into images.

#include <string>

#include "smurf/render/image.h"

namespace smurf {

/// Moreland's "cool to warm" diverging scale (blue - white - red): s in [-1, 1] maps blue
/// at -1, near-white at 0, red at +1; values outside are clamped. Display RGB.
Vec3 divergingColor(double s);

/// A sequential scale for unsigned quantities (a stream surface's time): s in [0, 1] from
/// dark blue through teal and green to yellow, monotone in lightness; clamped outside.
Vec3 sequentialColor(double s);

/// Draws a horizontal colour bar of the diverging scale at the bottom of `image`, labelled
/// with -limit, 0 and +limit (a built-in pixel font, so no font files are needed) and a
/// short title such as "mean curvature".
void drawDivergingLegend(Image& image, double limit, const std::string& title);

/// Draws `text` (digits, most lowercase letters, '.', '-', '+', '(', ')', ':', ' ') with the
/// built-in 5x7 pixel font (characters it lacks are left blank),
/// top-left corner at (x, y), each font pixel `scale` image pixels wide.
void drawText(Image& image, int x, int y, const std::string& text, const Vec3& color,
              int scale = 2);

}  // namespace smurf
