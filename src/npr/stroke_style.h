#pragma once
// How wide each kind of stroke is drawn, for the SVG writer and the rasteriser alike.

#include "smurf/npr/line_art.h"

namespace smurf::detail {

// Outlines are drawn wider than hatching (in SVG and raster alike), suggestive contours between.
inline double kindWidth(StrokeKind kind) {
  return kind == StrokeKind::Hatching ? 1.0 : kind == StrokeKind::Suggestive ? 1.4 : 1.8;
}

}  // namespace smurf::detail
