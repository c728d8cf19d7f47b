#pragma once
// Image-space outlines (internal): outlineStrokes with the search grid taken from a tone
// target's lattice when the picture has one.

#include <vector>

#include "smurf/npr/line_art.h"
#include "tone.h"

namespace smurf::detail {

// outlineStrokes (line_art.h). With `lattice` (a tone target of this camera's picture, not
// exact) and OutlineOptions::spacing 2, its rays, through the centre of every other pixel,
// are the search grid instead of a grid of its own from edge to edge.
std::vector<Stroke> outlineStrokes(const Smurf& surface, const Camera& camera, const OutlineOptions& o,
                                   const ToneTarget* lattice);

}  // namespace smurf::detail
