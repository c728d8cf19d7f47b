#pragma once
/// @file
/// Lines of curvature on triangle meshes (Rossl & Kobbelt 2000, Sect. 2.2) and the seed
/// points they start from (Sect. 3.1): the first part of the line-art module.

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "smurf/core/poly_data.h"
#include "smurf/mesh/poly_smurf.h"

namespace smurf {

/// Which principal direction a line follows.
enum class LineFamily {
  Max,  ///< along dir1 (maximum curvature): the paper's hatching direction
  Min   ///< along dir2 (minimum curvature): for cross-hatching
};

/// Why a traced line ended.
enum class LineStop {
  Length,     ///< reached maxLength
  Boundary,   ///< reached a boundary (or non-manifold) edge of the mesh
  Undefined,  ///< entered a triangle without defined directions (three boundary vertices,
              ///< isolated vertices) or where the direction is normal to the face
  Stalled,    ///< made no progress (a direction field that turns back on itself)
  Singular,   ///< reached a singular vertex of the field (its directions flip once round
              ///< the vertex's ring: an umbilic), where lines of curvature end
  Steps,      ///< maxSteps used up
  Blocked,    ///< CurvatureLineOptions::blocked said so (e.g. too close to another line)
  Turned,     ///< turned by more than CurvatureLineOptions::maxTurning (a curl, a loop)
  Isotropic   ///< reached a nearly isotropic part of the field (CurvatureLineOptions::minAnisotropy)
};

struct CurvatureLineOptions {
  LineFamily family = LineFamily::Max;
  double maxLength = 1.0;     ///< world length of the line
  /// Scales the paper's step (its Eq. 15, from the triangle's circumference and the spread
  /// of its three directions); smaller is more accurate and slower.
  double stepScale = 1.0;
  std::size_t maxSteps = 100000;
  /// When set, the line ends before a point for which this returns true (evenly spaced
  /// placement stops lines that come too close to others).
  std::function<bool(const Vec3&)> blocked;
  /// Generic surfaces: at an umbilic (no principal direction; a sphere is one everywhere) go
  /// straight on (the current heading brought into the tangent plane) instead of ending
  /// there. Hatching uses it so that round parts get strokes too.
  bool throughUmbilics = false;
  /// Meshes: the curvature field whose directions the line follows (for example
  /// smoothCurvature of the mesh's); null: the mesh's own (PolySmurf::curvature). It must
  /// belong to the mesh traced on; it is not copied.
  const MeshCurvature* field = nullptr;
  /// Surfaces other than meshes: the curvature field whose directions the line follows (for
  /// example Smurf::curvatureAtScale's); empty: each point's own (SmurfPoint::curvature).
  CurvatureField curvature;
  /// The line ends before its heading has turned by more than this many degrees in all,
  /// measured in the tangent plane with its sign (a line that curls round or follows noise
  /// back and forth ends; one that wiggles about a straight course does not). Infinite: no
  /// limit.
  double maxTurning = std::numeric_limits<double>::infinity();
  /// The line ends (LineStop::Isotropic) before a point where the field is nearly isotropic:
  /// |k1 - k2| < minAnisotropy (|k1| + |k2|), where its directions say little and turn fast
  /// (round parts, and noise on a flat one). On meshes from the vertices' values blended on
  /// the face; on other surfaces at each step, where throughUmbilics goes straight on there
  /// instead, as at an umbilic. 0: only at umbilics.
  double minAnisotropy = 0.0;
  /// Surfaces other than meshes: the tolerance of each Smurf::step (its error per unit of
  /// curve length). Line art takes 1e-5 (a 2-pixel step's end within 2e-5 px).
  double stepTolerance = Smurf::kStepTolerance;
};

/// A polyline on the mesh: every point lies in the triangle faces[i] (in its plane).
struct CurvatureLine {
  std::vector<Vec3> points;
  std::vector<std::uint32_t> faces;
  double length = 0.0;
  LineStop stop = LineStop::Length;
};

/// Lines of curvature as polylines for writeVtp / writePly, with the point arrays line (the
/// index in `lines`) and arc_length (world length from the line's start). Lines of fewer than 2
/// points are left out.
PolyData curvatureLinePolyData(const std::vector<CurvatureLine>& lines);

/// Traces the line of curvature from `start`, a point of face `face`, leaving in the
/// direction of the principal direction closest to `heading` (the sign is chosen by it).
/// Directions are the mesh's vertex curvature directions (PolySmurf::curvature, or
/// options.field), oriented
/// at each triangle along the current direction of travel, interpolated with barycentric
/// coordinates, projected into the triangle's plane and integrated by Euler steps (the
/// paper's Eq. 14); where a step leaves the triangle the line goes on from the crossing
/// into the neighbour across that edge (the crossing nearest the start when two
/// coordinates turn negative, which also decides near-vertex crossings). Boundary vertices
/// do not contribute their directions, and a triangle with three of them ends the line.
/// Throws InvalidArgument for a face out of range or bad options.
CurvatureLine traceCurvatureLine(const PolySmurf& mesh, std::uint32_t face, const Vec3& start,
                                 const Vec3& heading, const CurvatureLineOptions& options = {});

/// A line of curvature on any surface through the generic interface: from `start`, steps of
/// `step` world length along the principal direction of `family` (the one closer to
/// `heading` at the start, then the one closer to the previous step), steered by the
/// direction half a step on (the midpoint rule: second order, where the paper's Euler steps
/// drift off lines that are not normal sections), each taken by Smurf::step (the
/// surface-curve traversal), so every point lies on the surface. Ends at
/// maxLength, where step() is empty (the surface's domain ends), where |k1 - k2| falls below
/// 1e-6 of |k1| + |k2| (an umbilic: no principal direction; unless throughUmbilics), or at
/// maxSteps.
/// Throws InvalidArgument for a non-positive step or length.
struct SurfaceCurvatureLine {
  std::vector<Vec3> points;
  double length = 0.0;
  LineStop stop = LineStop::Length;
};
SurfaceCurvatureLine traceCurvatureLine(const Smurf& surface, const SmurfPoint& start, const Vec3& heading,
                                        double step, const CurvatureLineOptions& options = {});

/// A point on a mesh face.
struct SurfaceSample {
  std::uint32_t face = 0;
  Vec3 position{0.0};
};

/// About `count` points spread over the mesh by area (the paper's Sect. 3.1), at most
/// `maxPerFace` in any one triangle, uniformly inside each triangle; the same `seed` gives
/// the same points on every platform.
std::vector<SurfaceSample> seedPoints(const PolySmurf& mesh, std::size_t count, std::size_t maxPerFace = 4,
                                      std::uint64_t seed = 1);
/// The same with the expected count of triangle f proportional to area(f) * faceWeights[f]
/// (one finite weight >= 0 per triangle; `count` is the expected total). Throws
/// InvalidArgument for a wrong number of weights or a bad weight.
std::vector<SurfaceSample> seedPoints(const PolySmurf& mesh, std::size_t count, std::size_t maxPerFace,
                                      std::uint64_t seed, const std::vector<double>& faceWeights);

}  // namespace smurf
