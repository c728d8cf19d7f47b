// Contours of a mesh as zero sets of per-vertex scalars, linear over each face: the smooth
// silhouette (n . (eye - x) with the vertex normals) and suggestive contours (DeCarlo et al.
// 2003: the radial curvature's zeros where it grows towards the viewer).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "smurf/mesh/mesh_curvature.h"
#include "smurf/mesh/poly_smurf.h"
#include "smurf/render/camera.h"

namespace smurf::detail {

// A point of a zero set: on the edge from vertex a to b, the fraction f of the way.
struct EdgePoint {
  Vec3 position;
  std::uint32_t a, b;
  double f;
};

// The zero set of g (one value per vertex), linear over each face: one point on every edge
// whose ends differ in sign (zero counts as positive, so every face it crosses has exactly
// two such edges), joined face by face into polylines (closed ones end where they start).
// Faces for which use(face) is false, or where g is NaN at a vertex, are left out.
std::vector<std::vector<EdgePoint>> meshZeroSet(const TriangleMesh& m, const std::vector<double>& g,
                                                const std::function<bool(std::uint32_t)>& use);

// A contour polyline on the mesh, with an offset per point at which its visibility is tested
// (empty: at the points themselves).
struct ContourLine {
  std::vector<Vec3> points;
  std::vector<Vec3> probes;
};

// The smooth silhouette: the zero set of n . (eye - x) with the mesh's (Phong) vertex normals.
// It runs across the faces, where the faces next to it may stick out past it towards the
// eye: each point's visibility is probed out along its normal by four times its edge's
// chordGap, past those faces and no farther.
std::vector<ContourLine> smoothSilhouettes(const PolySmurf& mesh, const Camera& camera);

// Radial curvature at each vertex: the normal curvature of `field` along w, the direction to
// the eye projected onto the tangent plane (DeCarlo et al. 2003, Sect. 2). Where w vanishes
// (the eye straight along the normal) the mean curvature, which keeps such a vertex off
// the zero set unless the surface is flat-saddled there; NaN where the field is undefined
// (such faces have no contour).
std::vector<double> radialCurvature(const PolySmurf& mesh, const MeshCurvature& field, const Camera& camera);

// Suggestive contours: the zero set of the radial curvature on front-facing faces where its
// derivative along w exceeds minDerivative / D^2 (D: the bounds' diagonal; DeCarlo et al.'s
// threshold on D_w kappa_r, which drops the zeros of a nearly flat field).
std::vector<ContourLine> suggestiveContours(const PolySmurf& mesh, const MeshCurvature& field, const Camera& camera,
                                            double minDerivative);

}  // namespace smurf::detail
