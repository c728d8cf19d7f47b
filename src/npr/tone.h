#pragma once
// Line art's tone matching: hatching cut so that the picture's ink follows the shading.

#include <vector>

#include "smurf/npr/line_art.h"

namespace smurf::detail {

// What the picture's pixels see, for tone-driven hatching: the darkness of the surface at
// each pixel centre (0 where no surface is seen, or a singular point, or a culled back face)
// and the distance to it (infinite where no surface is seen), and how squarely it faces the
// eye, row by row.
struct ToneTarget {
  int width = 0, height = 0;
  std::vector<double> darkness;
  std::vector<double> depth;
  std::vector<double> facing;  // |n . view| (one-sided: n . view) where seen, else 0
  // What the rays of the lattice saw (empty for an exact target): the pixels columns x rows,
  // row by row; the outlines' search grid reuses them (outlineStrokes with a lattice).
  struct Seen {
    bool hit = false, defined = false;
    std::uint32_t member = 0;
    double t = 0.0, facing = 0.0;  // facing: |n . ray direction| (0 where no normal)
    Vec3 p{0.0}, n{0.0};
  };
  std::vector<int> columns, rows;
  std::vector<Seen> lattice;
};
// On the worker threads: a primary ray every other pixel along both axes, and a ray of its own
// for every pixel between them except where the four around it see one smooth sheet squarely
// (its depth and normal then bilinear between theirs, shaded along its own ray). `exact`: one
// ray per pixel.
ToneTarget toneTarget(const Smurf& surface, const Camera& camera, const LineArtOptions& o, bool twoSided,
                      bool exact = false);

// Tone matching: the picture's target ink per pixel is the darkness of the surface seen there
// (0 where no surface is seen, or only a culled back face). Hatching candidates are taken in
// a shuffled order and each is drawn only along the runs of points where the ink already on
// the paper, averaged over a small window, is below the target averaged over the same
// window; runs shorter than the shortest stroke kept are dropped. Outlines go first, so
// that the hatching makes up only what they leave.
void matchTone(const Smurf& surface, const Camera& camera, const LineArtOptions& o, bool twoSided,
               double strokeLength, std::vector<Stroke>& strokes);

}  // namespace smurf::detail
