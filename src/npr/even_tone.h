#pragma once
// Tone-driven, evenly spaced hatching in image space (HatchPlacement::EvenTone; see
// EvenToneOptions in line_art.h): Jobard & Lefer's streamline placement with a separation in
// pixels that the target tone sets, per layer (the maximum direction first, the crossing
// minimum direction where one layer cannot reach the tone).

#include <functional>
#include <optional>
#include <vector>

#include "hatching.h"
#include "tone.h"
#include "smurf/npr/line_art.h"

namespace smurf::detail {

// A point to start hatching from, seen through a pixel: where it is, its principal
// directions (maximum, minimum; zero where undefined), and how to trace a line of curvature
// from it (the line's options as given, heading picking the direction and its sign).
// Half a stroke: the points of the line of curvature on the surface, and where they are drawn
// when that is elsewhere (a mesh's strokes drawn on its smoothed copy; empty: the points).
struct TracedHalf {
  std::vector<Vec3> points, drawn;
};
struct ToneSeed {
  Vec3 position;
  Vec3 direction[2];  ///< dir1 and dir2 there (LineFamily::Max, LineFamily::Min)
  /// The line of curvature from the seed along `heading`; called for both halves of a stroke at
  /// once, from two threads (so it keeps no state of its own between calls).
  std::function<TracedHalf(const Vec3& heading, const CurvatureLineOptions&)> trace;
};

// Where the two halves of a stroke are traced: on two threads (where there are two) pays where
// a half costs far more than handing work to another thread, as a generic surface's steps do
// (microseconds each); a mesh's halves cost about what the hand-off does (the bunny's tone
// hatching, 2 threads: 0.016 s with the halves on two, 0.0145 s on one).
enum class HalfTracing { OneThread, TwoThreads };

// The hatching strokes of EvenTone placement for the picture's `target` (toneTarget of the
// surface). seedAt(x, y): the seed seen through image position (x, y), or none (nothing there,
// a back face, no directions). Strokes are cut into their visible runs by `hatcher` (and
// tapered as it is asked to).
std::vector<Stroke> evenToneHatching(const Camera& camera, const LineArtOptions& o, const ToneTarget& target,
                                     const Hatcher& hatcher, HalfTracing halves,
                                     const std::function<std::optional<ToneSeed>(double, double)>& seedAt);

// The spacing in pixels of hatching layer `layer` (0: maximum direction, 1: the crossing
// minimum direction) where the tone curve asks for `ink`, for a pen `width` pixels wide;
// infinite where the layer is not drawn. `reach` >= 1 widens the spacing that is still drawn
// (the hysteresis of a stroke already running).
double layerSpacing(int layer, double ink, double width, const EvenToneOptions& e, bool crossHatching,
                    double reach = 1.0);

}  // namespace smurf::detail
