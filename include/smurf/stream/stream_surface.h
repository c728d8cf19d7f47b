#pragma once
/// @file
/// Stream surfaces from a seed curve: an advancing front of streamlines (Hultquist 1992)
/// that inserts a streamline where neighbours drift apart or the front bends, seeded afresh
/// on the seed curve
/// (Garth et al. 2008), removes streamlines where the front converges and tears where
/// neighbours diverge around an obstacle or a critical point. A streamline that leaves the
/// field's domain ends at its exit point on the boundary (its vertex carries its own exit
/// time), and streamlines inserted beside it fill the surface up to the boundary. The result
/// is a watertight triangle mesh (no T-junctions) with the seed parameter s and the time t at
/// every vertex.

#include <cstddef>
#include <functional>
#include <vector>

#include "smurf/core/poly_data.h"
#include "smurf/mesh/mesh_io.h"
#include "smurf/stream/streamline.h"

namespace smurf {

/// A seed curve x(s), s in [0, 1].
struct SeedCurve {
  std::function<Vec3(double)> at;

  /// The straight segment from a (s = 0) to b (s = 1).
  static SeedCurve line(const Vec3& a, const Vec3& b);
  /// A polyline through `points` (at least 2), parameterised by arc length.
  static SeedCurve polyline(std::vector<Vec3> points);
};

struct StreamSurfaceOptions {
  /// Integration time of the surface (> 0; negative is not allowed: reverse the field).
  double maxTime = 1.0;
  /// Time between successive fronts (time lines); 0: adaptive, so that the fastest particle
  /// of each front moves about maxEdge to the next one (near-isotropic triangles), with at
  /// least 10 time lines over maxTime.
  double timeStep = 0.0;
  /// Streamlines started on the seed curve at t = 0, evenly in s (>= 2).
  int seeds = 32;
  /// A streamline is inserted between neighbours farther apart than this (world length);
  /// 0: 1.5 times the initial spacing of the seeds.
  double maxEdge = 0.0;
  /// A streamline is also inserted where the front bends by more than this many degrees at
  /// either end of a link (when the link is longer than 2 minEdge): curved fronts get more
  /// streamlines, straight ones keep the maxEdge spacing.
  double maxAngle = 20.0;
  /// A streamline is removed where it comes closer than this to both neighbours' line
  /// (and removing it leaves the gap below maxEdge); 0: maxEdge / 4.
  double minEdge = 0.0;
  /// Neighbours whose seed parameters differ by less than this and are still too far apart
  /// are not split further: the surface tears between them.
  double minSeedGap = 1e-7;
  /// Upper bound on streamlines alive at once (inserting beyond it tears instead).
  std::size_t maxStreamlines = 20000;
  IntegrationOptions integration;
};

/// A pre-integrated stream surface.
struct StreamSurface {
  TriangleMesh mesh;          ///< counter-clockwise seen from the side s x t points to
  std::vector<double> s, t;   ///< seed parameter and time of every vertex
  std::size_t inserted = 0;   ///< streamlines inserted between neighbours
  std::size_t removed = 0;    ///< streamlines removed where the front converged
  std::size_t tears = 0;      ///< front links torn (neighbours that could not be joined)
  std::size_t stopped = 0;    ///< streamlines ended early (left the domain, critical point)
};

/// The surface's mesh with the point arrays s (seed parameter) and t (time) for writeVtp /
/// writePly (ParaView, MeshLab).
PolyData streamSurfacePolyData(const StreamSurface& surface);

/// Builds the surface swept by the seed curve's points through `field` for maxTime.
/// Throws InvalidArgument for bad options or a seed curve that gives non-finite points.
StreamSurface buildStreamSurface(const VectVolData& field, const SeedCurve& seed,
                                 const StreamSurfaceOptions& options = {});

}  // namespace smurf
