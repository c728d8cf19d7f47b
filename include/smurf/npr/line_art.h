#pragma once
/// @file
/// Line-art illustrations of meshes (Rossl & Kobbelt 2000, Sect. 3): hatching strokes along
/// lines of curvature whose drawn length follows the shading, silhouette and boundary
/// strokes, hidden parts removed by ray casting, written as SVG (plotter-ready polylines in
/// millimetres, one group per stroke kind) or rasterised to an image.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "smurf/npr/curvature_lines.h"
#include "smurf/render/camera.h"
#include "smurf/render/image.h"

namespace smurf {

enum class StrokeKind { Hatching, Silhouette, Boundary, Suggestive };

/// A visible polyline in image coordinates (pixels, y down) with its kind, and the surface
/// points it was projected from.
struct Stroke {
  StrokeKind kind = StrokeKind::Hatching;
  std::vector<std::pair<double, double>> points;
  std::vector<Vec3> world;
  /// Width factor per point (empty: 1 everywhere), for strokes that taper or swell.
  std::vector<double> widths;
};

/// How line art decides which parts of strokes are seen.
enum class StrokeVisibility {
  RayCast,      ///< a ray from the eye to every stroke point (exact to the tolerance)
  DepthBuffer,  ///< the paper's two passes: the surface's depth per pixel first (one primary
                ///< ray each), then stroke points against it, offset towards the viewer
};

/// Outlines: which kinds are drawn, and how outlineStrokes and suggestiveContourStrokes (the
/// generic path, any surface) find them. Meshes take theirs from the mesh itself
/// (smoothSilhouettes, suggestive, the open edges) and use only the flags, the threshold,
/// joinGap, minLength and minLoopLength.
struct OutlineOptions {
  bool silhouettes = true;  ///< silhouettes as their own strokes
  bool boundaries = true;   ///< boundaries (open edges; where members of a set meet)
  /// Meshes: the silhouette as the zero set of n . (eye - x) with the vertex normals, linear
  /// over each face (a smooth curve across the faces). False: the mesh edges where a front-
  /// and a back-facing face meet (a zig-zag chain of edges on a fine or bumpy mesh).
  bool smoothSilhouettes = true;
  /// Suggestive contours (DeCarlo et al. 2003), the zeros of the radial curvature (the normal
  /// curvature towards the eye) where it grows towards the eye, drawn as StrokeKind::Suggestive:
  /// on meshes over the faces (front-facing ones), from the field the hatching follows; on
  /// every other surface in image space (suggestiveContourStrokes).
  bool suggestive = false;
  /// Suggestive contours only where the radial curvature's derivative along the view, times
  /// the square of the bounds' diagonal, exceeds this (0: every zero where it grows).
  double suggestiveThreshold = 2.0;
  /// Pixels between the primary rays of the search grid. Tone-driven line art at 2 reuses the
  /// rays of its tone target (through the centres of every other pixel) as the grid.
  double spacing = 2.0;
  int refinements = 6;      ///< bisections of each crossing (6: 1/32 of the spacing)
  /// A crossing whose nearer side has |n . view| below this is a silhouette; otherwise it is
  /// a boundary (the edge of an open surface, or where two members of a set meet).
  double grazing = 0.35;
  /// Depth jumps smaller than this fraction of the depth are no outline (on top of what the
  /// surface's slope explains), so that a rough surface's small self-occlusions stay quiet.
  /// Image-space outlines keep a hysteresis: between two stretches of one outline that pass
  /// this test, jumps down to 0.4 of it continue the outline instead of cutting it.
  double minJump = 0.01;
  /// Outline pieces whose ends lie within this many pixels and continue one another (turning
  /// by less than 60 degrees there) are joined into one, before short ones are left out.
  double joinGap = 3.0;
  /// Outlines shorter than this many pixels (3 mm in the default SVG) are left out. Image-space
  /// outlines: along one outline, a run of crossings of one kind (silhouette, boundary) shorter
  /// than this takes the kind of its longer neighbour first, so that a kind flickering at the
  /// grazing threshold does not cut the outline into dashes.
  double minLength = 12.0;
  /// Outlines that close on themselves (their ends within joinGap of each other) and are
  /// shorter than this many pixels (5 mm in the default SVG: a ring 1.6 mm across, drawn
  /// with a 0.45 mm pen) are left out: the rims of specks and pores of a scan's or a CT's
  /// noise, a blot on paper. Longer loops and open outlines keep minLength. 0: only minLength.
  double minLoopLength = 20.0;
  int threads = 0;         ///< worker threads for the ray casts; 0: all cores
};

/// Stage 1, where hatching strokes start (the paper's Sect. 3.1).
struct SeedOptions {
  std::size_t count = 6000;     ///< hatching strokes asked for (seed points by area)
  std::size_t maxPerFace = 2;   ///< seed points per triangle at most (mesh path)
  std::uint64_t randomSeed = 1; ///< the random seed of the seed points
  /// Back-face culling of seeds with the paper's small positive threshold: a seed is used
  /// when n . (towards the eye) > this.
  double backfaceThreshold = 0.05;
  /// The paper's curvature-thresholded density increase (mesh path): triangles where the
  /// largest |k| of a corner times the bounding-box diagonal exceeds this get
  /// `curvatureBoost` times the seed density (the other triangles keep theirs). 0: off.
  double curvatureThreshold = 0.0;
  double curvatureBoost = 3.0;
  /// Distance-dependent density (mesh path): a seed at distance d from the eye is kept with
  /// probability min(1, (d0 / d)^(2 distanceFalloff)), d0 the eye's distance to the centre of
  /// the bounds; 1 keeps the density of strokes on the picture about even near and far.
  /// 0: off (even on the surface, the paper's default). The generic path seeds in the
  /// picture, which is even on the picture already.
  double distanceFalloff = 0.0;
  /// Evenly spaced placement (after Jobard & Lefer): > 0 is the separation in world length.
  /// On meshes new lines start one separation to either side of the lines already drawn
  /// (every separation along them), the random seeds only where no line has reached; on
  /// other surfaces the seeds are the view's. A seed closer than the separation to a stroke
  /// of the same family is skipped, and a stroke stops where it comes within half of it of
  /// another, so strokes neither clump nor cross. Traced one after another. 0: the paper's
  /// random placement.
  double separation = 0.0;
};

/// Stage 2, the hatching strokes traced from each seed (Sect. 3.2).
struct HatchingOptions {
  /// Longest hatching stroke (world length; 0: 4% of the surface's bounding-box diagonal),
  /// drawn in both directions from its seed point.
  double strokeLength = 0.0;
  bool crossHatching = true;  ///< also strokes along the minimum direction in dark regions
  /// Strokes whose drawn length falls below this fraction of strokeLength are left out
  /// (the paper's truncation of short strokes).
  double minFraction = 0.15;
  /// The scale, in pixels of the picture, at which the curvature field the strokes follow is
  /// taken, back-projected onto the surface at the distance of its bounds' centre as the
  /// standard deviation of a Gaussian; then strokes follow the shape at the scale of the
  /// drawing rather than a scan's or a CT's noise. Meshes: the mesh's field smoothed
  /// (smoothCurvature). Other surfaces: Smurf::curvatureAtScale where the family has it
  /// (iso-surfaces of sampled volumes: derivatives of the volume blurred by that Gaussian),
  /// the geometry (hits, outlines) still the surface's own. < 0 (the default): twice the
  /// spacing of seeds.count strokes spread over the whole picture, 2 sqrt(width height /
  /// count) (21 px at 800 x 800 and 6000 strokes); for EvenTone placement its maxSpacing.
  /// 0: the estimator's own field. (traceCandidates, which has no view, uses the
  /// estimator's own field.)
  double fieldScale = -1.0;
  /// Each half of a hatching stroke (traced from its seed either way) ends before it has
  /// turned by more than this many degrees (CurvatureLineOptions::maxTurning): curls and
  /// loops where the field is unreliable are cut. Infinite: no limit.
  double maxTurning = 90.0;
  /// Strokes end where the field is nearly isotropic, |k1 - k2| < minAnisotropy (|k1| + |k2|)
  /// (CurvatureLineOptions::minAnisotropy; on surfaces other than meshes they go straight on
  /// there instead). 0: only at umbilics.
  double minAnisotropy = 0.0;
  /// Meshes, tone-driven hatching (HatchPlacement::EvenTone): passes of Taubin's smoothing
  /// (lambda 0.5, mu -0.53) of the copy of the mesh the strokes are drawn on. The strokes are
  /// traced on the mesh itself (with the field at the drawing's scale) and drawn at the same
  /// faces and barycentric coordinates of the smoothed copy, so that the bumps of a scan along
  /// the line of sight do not bend them; their visibility is tested on the mesh. 0: drawn
  /// where they are traced. < 0 (the default): from the view, as many passes as carry the
  /// filter about 8 pixels across the picture ((8 px / mean edge length)^2, at most 20): none
  /// for a mesh whose edges are 8 px or longer in the picture, 6-10 for a scan of 50k
  /// triangles at 1000 x 1000.
  int drawSmoothing = -1;
};

/// How hatching strokes are placed and how much of each is drawn.
enum class HatchPlacement {
  /// The paper's length rule: seeds spread at random (or evenly in world length,
  /// SeedOptions::separation), each stroke drawn for a length proportional to the darkness at
  /// its seed, cross strokes where it passes 1/2, short ones dropped (HatchingOptions).
  LengthRule,
  /// Full-length strokes from the same seeds, drawn only where the ink on the paper (outlines
  /// first), averaged over a (2 window + 1)^2 pixel window, lies below the darkness there by
  /// more than half of what one more stroke through the window adds. Costs one primary ray
  /// per pixel.
  ToneMatching,
  /// Tone-driven, evenly spaced hatching in image space (EvenToneOptions): Jobard & Lefer's
  /// streamline placement with a separation in pixels that the target tone sets, long strokes
  /// that run until they near a neighbour, a second, crossing layer only where one layer
  /// cannot reach the tone. Costs a primary ray every other pixel along both axes (and one for
  /// each pixel in between where the picture is not one smooth sheet); strokes are traced one
  /// after another.
  EvenTone,
};

/// Tone-driven, evenly spaced hatching (HatchPlacement::EvenTone). The target ink per pixel
/// is the tone curve of the darkness: 0 (paper white) up to `white`, rising linearly to
/// `ceiling` at darkness 1. One layer of lines of the pen's width w at spacing d covers w / d,
/// so the first layer (along `family`) is spaced w / ink, but no closer than minSpacing; where
/// that cannot reach the ink, the other principal direction's layer crosses it
/// (cross-hatching), spaced for the rest. Tones a layer would space wider than maxSpacing
/// leave it out.
///
/// Placement: a new stroke starts only where no stroke of its layer lies within
/// `seedFactor` times the spacing there (seeds tried one spacing to either side of every
/// stroke drawn, every spacing along it, then on a grid over the picture) and runs both ways
/// until it comes within `testFactor` times the spacing of another stroke of its layer,
/// leaves the picture, goes out of sight (the depth buffer) or nearly edge-on (minFacing),
/// turns by the hatching's maxTurning, or reaches a tone that spaces it wider than twice
/// maxSpacing (the decision's hysteresis). Strokes shorter than minPixels are not drawn; pieces
/// whose ends meet are joined.
struct EvenToneOptions {
  /// The principal direction the first layer follows. Min (the default): along the form, the
  /// direction the surface bends least in (along limbs, folds and drapery), whose long lines
  /// bend least in the picture: on the scans of docs/benchmarks.md ("Line art: stroke quality
  /// on every dataset") their turning per 10 px is 4.0-6.7 degrees against 8.3-10.4 across it. Max:
  /// across the form, the cross-contour lines of the paper's length rule.
  LineFamily family = LineFamily::Min;
  double white = 0.15;     ///< darkness up to which the paper stays white
  double ceiling = 0.5;    ///< the ink the curve asks for at darkness 1
  double minSpacing = 3.0;   ///< pixels: the closest strokes of one layer are drawn
  double maxSpacing = 24.0;  ///< pixels: the widest spacing drawn
  double seedFactor = 0.85;  ///< a stroke starts this many spacings from its neighbours or more
  double testFactor = 0.5;   ///< a stroke ends this many spacings before a neighbour
  /// Strokes end where the surface turns away from the view, |n . v| below this: there the
  /// outline draws the form, and lines of curvature bend sharply in the picture.
  double minFacing = 0.15;
  double minPixels = 12.0;   ///< strokes shorter than this many pixels are left out
  double maxPixels = 250.0;  ///< the longest stroke, in pixels (both halves)
  double stepPixels = 2.0;   ///< surfaces other than meshes: the tracing step in pixels
};

/// The ink EvenTone's tone curve asks for at `darkness`: 0 up to e.white, then rising
/// linearly to e.ceiling at darkness 1.
double toneCurve(double darkness, const EvenToneOptions& e);

/// Stage 3, how dark the picture is where (Sect. 3.3), and how the strokes follow it.
struct ToneOptions {
  /// Where the light comes from (world direction towards the light; 0: the eye's, a
  /// headlight). Tone = diffuse illumination n . l.
  Vec3 light{0.0};
  /// The paper's convex combination: darkness = (1 - w) (1 - tone) + w (1 - |n . view|), so
  /// that strokes grow towards the silhouette.
  double silhouetteWeight = 0.3;
  /// How hatching follows the darkness (see HatchPlacement; the tone benchmark in
  /// docs/benchmarks.md measures each).
  HatchPlacement placement = HatchPlacement::LengthRule;
  int window = 5;  ///< ToneMatching's window radius in pixels
  EvenToneOptions even;  ///< HatchPlacement::EvenTone
};

/// The pen the picture will be drawn with.
struct PenOptions {
  /// Stroke width in pixels (what tone matching counts ink with; the SVG's millimetres over
  /// its millimetres per pixel).
  double widthPixels = 1.0;
  /// Hatching strokes taper to this fraction of their width at both ends (over the outer
  /// quarter of their length on each side: Stroke::widths); 1: even width. Raster output
  /// only (SVG polylines keep one width).
  double taper = 1.0;
};

/// Line art's options, one group per stage: seeds, hatching, tone, hidden-part removal,
/// outlines, the pen.
struct LineArtOptions {
  SeedOptions seeds;
  HatchingOptions hatching;
  ToneOptions tone;
  /// Hidden-part removal (both cut strokes where they become hidden, for SVG and pictures).
  StrokeVisibility visibility = StrokeVisibility::RayCast;
  OutlineOptions outlines;
  PenOptions pen;
  /// Worker threads for tracing (0: all cores). The strokes come out in seed order, the same
  /// for any number of threads; evenly spaced placement traces one stroke after another.
  int threads = 0;
  /// A progress bar on stderr (terminal only, after half a second).
  bool progress = false;
};

/// Throws InvalidArgument naming the first field of `options` out of its range (what every
/// lineArt call checks first), so that a program can check options before it reads a surface.
void checkLineArtOptions(const LineArtOptions& options);

/// Candidate strokes (the paper's Sect. 3.2): from every seed point, the lines of curvature
/// of the maximum (and, with cross-hatching, the minimum) direction traced both ways up to
/// half the longest stroke each. They do not depend on the view: traced once, they serve
/// every picture of the mesh (lineArt with candidates only shades, cuts and culls).
struct CandidateStroke {
  SurfaceSample seed;
  std::vector<Vec3> line[2];          ///< [0] maximum, [1] minimum direction (may be empty)
  std::size_t centre[2] = {0, 0};     ///< the seed's index in each line
};
struct StrokeCandidates {
  std::vector<CandidateStroke> strokes;
  double strokeLength = 0.0;  ///< the longest stroke, world length
};
/// Traces the candidates for `options` (its seeds' count, maxPerFace, randomSeed and
/// curvature boost; the hatching's strokeLength and crossHatching; threads); on the worker
/// threads, in seed order.
StrokeCandidates traceCandidates(const PolySmurf& mesh, const LineArtOptions& options = {});
/// One view from precomputed candidates: each stroke cut to its drawn length around its seed
/// (the same rule, culling, distance falloff, visibility, outlines and tone matching as
/// lineArt above). Throws InvalidArgument for evenly spaced placement (its strokes depend on
/// each other and are traced per view) or candidates traced with other options.
std::vector<Stroke> lineArt(const PolySmurf& mesh, const StrokeCandidates& candidates, const Camera& camera,
                            const LineArtOptions& options = {});

/// The seed points lineArt starts its hatching strokes from on a mesh: options.seeds.count
/// of them by area (seedPoints), with the curvature-thresholded increase and the distance
/// falloff applied; before back-face culling.
std::vector<SurfaceSample> lineArtSeeds(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& options = {});

/// The visible hatching strokes and outlines of any surface as seen by `camera`: the one
/// entry for every family, whatever static type the caller holds.
///
/// A mesh (Smurf::asMesh, a PolySmurf) takes the paper's mesh path: seeds by area on the
/// faces (lineArtSeeds), lines of curvature traced across triangles on the vertex curvature
/// field, silhouette and boundary edges of the mesh. Visibility (options.visibility): every
/// stroke point is tested by a ray from the eye (visible when the first hit lies within 0.2%
/// of the mesh size of it), or against a depth buffer with that offset; strokes are split
/// where they become hidden.
///
/// Every other surface (an iso-surface, an analytic or a stream surface, a set) takes the
/// generic path: seeds from the view (a jittered grid of primary rays, about
/// `options.seeds.count` of them), lines of curvature from SmurfPoint::curvature advanced with Smurf::step, both
/// sides of the surface seen, hidden parts cut by ray casting; outlines from outlineStrokes.
std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const LineArtOptions& options = {});

/// The generic path from caller-given seed points, for example from the surface's own
/// parameterisation (Smurf::parameterGrid, StreamSmurf::pointAtParameters on an (s, t)
/// grid). Throws InvalidArgument for a seed the surface does not own (Smurf::owns).
std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const std::vector<SmurfPoint>& seeds,
                            const LineArtOptions& options = {});

/// The visible outlines of any surface, found in image space: primary rays on a grid every
/// `spacing` pixels, a crossing wherever two neighbouring rays see different sheets (one
/// misses, they hit different members of a SmurfSet, or the depth jumps by more than three
/// times what the surface's slope explains), each crossing bisected with further rays to
/// 1/2^refinements of the spacing and linked to its neighbours as in marching squares.
/// Silhouettes (the nearer side grazes the view) and boundaries (open edges, members
/// meeting) come as separate kinds; `world` holds the nearer side's surface points.
/// Outlines narrower than the spacing can be missed.
std::vector<Stroke> outlineStrokes(const Smurf& surface, const Camera& camera, const OutlineOptions& options = {});

/// Suggestive contours of any surface (DeCarlo et al. 2003), found in image space on the
/// search grid of outlineStrokes (options.spacing, refinements): where the radial curvature
/// (the normal curvature towards the eye, the normal turned to face it) changes sign between
/// neighbouring samples of one sheet, bisected with further rays, kept where it grows towards
/// the eye faster than options.suggestiveThreshold over the bounds' diagonal squared. Kind
/// StrokeKind::Suggestive; seen by construction (each point is a primary ray's hit).
std::vector<Stroke> suggestiveContourStrokes(const Smurf& surface, const Camera& camera,
                                             const OutlineOptions& options = {});

/// The strokes as polylines for writeVtp / writePly (ParaView, Blender): each stroke's surface
/// points (or, for a stroke without them, its picture points at z = 0) with the point arrays
/// kind (0 hatching, 1 silhouette, 2 boundary, 3 suggestive contour), width (the stroke's width factor), image (2:
/// pixel x, y) and stroke (its index in `strokes`). Strokes of fewer than 2 points are left
/// out.
PolyData strokePolyData(const std::vector<Stroke>& strokes);

/// Writes strokes as SVG: width x height pixels mapped to `millimetresPerPixel`, polylines
/// with round caps, `strokeWidth` in millimetres (silhouettes and boundaries 1.8 times as
/// wide, suggestive contours 1.4; Stroke::widths are not kept), one <g> per kind: ids
/// hatching, silhouettes, boundaries (always) and suggestive (when drawn). Within a kind the strokes are
/// ordered greedily so that the pen travels little between them, a stroke that starts where
/// the previous one ended continues its polyline, and each polyline is simplified
/// (Douglas-Peucker) so that no dropped point lies farther than `simplifyPixels` from it.
/// Polylines shorter than `minLengthMillimetres` (after joining) are left out: a plotter
/// draws them as blots. Whole or not at all.
void writeSvg(const std::vector<Stroke>& strokes, int width, int height, const std::filesystem::path& path,
              double millimetresPerPixel = 0.25, double strokeWidth = 0.25, double simplifyPixels = 0.05,
              double minLengthMillimetres = 0.0);

/// How closely a drawing's ink follows the tone it was drawn for (toneError).
struct ToneError {
  double meanAbsolute = 0.0;  ///< mean |ink - target| over the tiles
  double bias = 0.0;          ///< mean ink - target (negative: too light)
  int tiles = 0;              ///< tiles wholly on the surface
  /// Per tenth of the target (bin b: tiles whose target lies in [b/10, (b+1)/10)): the tiles
  /// and their mean ink and mean target (0 where a bin has none).
  std::array<int, 10> binTiles{};
  std::array<double, 10> binInk{}, binTarget{};
};

/// The tone error of `strokes` drawn by lineArt(surface, camera, options): rasterised with
/// the pen's width (rasterize), the ink of every `tile` x `tile` pixel tile that lies wholly
/// on the surface against the tile's mean target ink. The target is the darkness that
/// `options.tone` gives the surface seen through each pixel's centre (one primary ray per
/// pixel), through EvenTone's tone curve (toneCurve) for HatchPlacement::EvenTone. Throws
/// InvalidArgument for a tile size below 1.
ToneError toneError(const Smurf& surface, const Camera& camera, const std::vector<Stroke>& strokes,
                    const LineArtOptions& options, int tile = 16);

/// Rasterises strokes onto white: anti-aliased polylines `strokeWidthPixels` wide (outlines
/// 1.8 times as wide, Stroke::widths scaling them point by point). Each pixel's ink is the
/// box-filtered coverage of the strip, one stroke over another as ink darkens paper, so the
/// picture's ink coverage is what the strokes cover (the tone benchmark measures it).
Image rasterize(const std::vector<Stroke>& strokes, int width, int height, double strokeWidthPixels = 1.0);

}  // namespace smurf
