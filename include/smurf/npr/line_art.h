#pragma once
/// @file
/// Line-art illustrations of meshes (Rossl & Kobbelt 2000, Sect. 3): hatching strokes along
/// lines of curvature whose drawn length follows the shading, silhouette and boundary
/// strokes, hidden parts removed by ray casting, written as SVG (plotter-ready polylines in
/// millimetres, one group per stroke kind) or rasterised to an image.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "smurf/npr/curvature_lines.h"
#include "smurf/render/camera.h"
#include "smurf/render/image.h"

namespace smurf {

enum class StrokeKind { Hatching, Silhouette, Boundary };

/// A visible polyline in image coordinates (pixels, y down) with its kind, and the surface
/// points it was projected from.
struct Stroke {
  StrokeKind kind = StrokeKind::Hatching;
  std::vector<std::pair<double, double>> points;
  std::vector<Vec3> world;
};

struct LineArtOptions {
  std::size_t seeds = 6000;     ///< hatching strokes asked for (seed points by area)
  std::size_t maxPerFace = 2;   ///< seed points per triangle at most
  std::uint64_t seed = 1;       ///< the random seed of the seed points
  /// Longest hatching stroke (world length; 0: 4% of the mesh's bounding-box diagonal),
  /// drawn in both directions from its seed point.
  double strokeLength = 0.0;
  /// Where the light comes from (world direction towards the light; 0: the eye's, a
  /// headlight). Tone = diffuse illumination n . l.
  Vec3 light{0.0};
  /// The paper's convex combination: darkness = (1 - w) (1 - tone) + w (1 - |n . view|), so
  /// that strokes grow towards the silhouette.
  double silhouetteWeight = 0.3;
  /// Strokes whose drawn length falls below this fraction of strokeLength are left out
  /// (the paper's truncation of short strokes).
  double minFraction = 0.15;
  /// Back-face culling of seeds with the paper's small positive threshold: a seed is used
  /// when n . (towards the eye) > this.
  double backfaceThreshold = 0.05;
  bool crossHatching = true;    ///< also strokes along the minimum direction in dark regions
  /// Evenly spaced placement (after Jobard & Lefer): > 0 is the separation in world length.
  /// A seed closer than it to an accepted stroke of the same family is skipped, and a stroke
  /// stops where it comes within half of it of another stroke, so strokes neither clump nor
  /// cross. 0: the paper's random placement.
  double separation = 0.0;
  bool silhouettes = true;      ///< silhouette edges as their own strokes
  bool boundaries = true;       ///< mesh boundary edges as their own strokes
};

/// The visible strokes of `mesh` as seen by `camera`. Visibility: every stroke point is
/// tested by a ray from the eye (visible when the first hit lies within 0.2% of the mesh
/// size of it), and strokes are split where they become hidden.
std::vector<Stroke> lineArt(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& options = {});

/// The same hatching on any surface through the generic interface (an iso-surface, an
/// analytic or a stream surface): seeds from the view (a jittered grid of primary rays, about
/// `options.seeds` of them), lines of curvature from SmurfPoint::curvature advanced with
/// Smurf::step, both sides of the surface seen, hidden parts cut by ray casting. No
/// silhouette or boundary strokes on this path (they need a mesh's edges); a PolySmurf
/// passed as itself takes the mesh path above.
std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const LineArtOptions& options = {});

/// Writes strokes as SVG: width x height pixels mapped to `millimetresPerPixel`, polylines
/// with round caps, `strokeWidth` in millimetres (silhouettes and boundaries 1.8 times as
/// wide), one <g> per kind, and the strokes of each kind ordered greedily so that the pen
/// travels little between them. Whole or not at all.
void writeSvg(const std::vector<Stroke>& strokes, int width, int height, const std::filesystem::path& path,
              double millimetresPerPixel = 0.25, double strokeWidth = 0.25);

/// Rasterises strokes onto white with anti-aliased lines `width` pixels wide.
Image rasterize(const std::vector<Stroke>& strokes, int width, int height, double strokeWidthPixels = 1.0);

}  // namespace smurf
