#pragma once
/// @file
/// Discrete curvature of triangle meshes: three estimators of the per-vertex shape operator
/// and its interpolation inside faces.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "smurf/core/curvature.h"
#include "smurf/core/poly_data.h"
#include "smurf/mesh/mesh_io.h"
#include "smurf/mesh/mesh_topology.h"

namespace smurf {

/// How vertex curvature is estimated.
enum class CurvatureMethod {
  /// Rossl & Kobbelt 2000, Sect. 2.1: the one-ring parameterised by the discrete exponential
  /// map (edge lengths kept, angles scaled to sum to 2 pi, or pi at a boundary vertex), the
  /// second-order Taylor polynomial fitted to the neighbours' positions (least squares, or
  /// least norm below 5 neighbours, their Eq. 5), the first fundamental form taken as the
  /// identity and the second read off the fit. Fallback when the 5-column system is
  /// ill-conditioned or the ring is not ordered (a non-manifold vertex): heights over the
  /// vertex normal's tangent plane fitted with u^2, uv, v^2 only. One ring: the fast one.
  RosslKobbelt,
  /// Rusinkiewicz 2004: per face the second fundamental form fitted to the differences of
  /// the vertex normals along its edges; per vertex the faces' tensors rotated into the
  /// vertex frame and averaged with Voronoi (mixed) area weights.
  Rusinkiewicz,
  /// smurf's accurate estimator: a degree-4 polynomial height field over the tangent plane
  /// of the vertex normal, fitted by least squares to the 3-ring and passing through the
  /// vertex itself; the curvature is that of the fitted graph at the vertex, with its
  /// gradient taken into account (the frame need not be the exact tangent plane). Where the
  /// 3-ring has too few points or the fit is ill-conditioned (small meshes, boundaries),
  /// the degree drops to 3, then 2. The default.
  Jet,
};

/// "rk", "rusinkiewicz", "jet".
std::string_view curvatureMethodName(CurvatureMethod method);
/// The method named by curvatureMethodName (also "rossl-kobbelt"); InvalidArgument listing
/// the names otherwise.
CurvatureMethod parseCurvatureMethod(std::string_view name);

/// Per-vertex curvature of a mesh: each vertex's shape operator as a symmetric tensor in an
/// orthonormal tangent frame (frameU, normal x frameU), and its principal curvatures and
/// directions (smurf's signs: an outward-wound sphere has +1/r).
struct MeshCurvature {
  CurvatureMethod method = CurvatureMethod::Jet;
  std::vector<Vec3> normal;                   ///< the frame's unit normal (the estimator's)
  std::vector<Vec3> frameU;                   ///< the frame's first unit tangent
  std::vector<std::array<double, 3>> tensor;  ///< (s00, s01, s11) in (frameU, normal x frameU)
  std::vector<Curvature> curvature;
  std::vector<bool> boundary;  ///< on a boundary edge: a one-sided estimate
  std::vector<bool> defined;   ///< false for isolated vertices (no frame; curvature[v].defined
                               ///< is false too, its numbers NaN)
  std::size_t fallbacks = 0;   ///< vertices where the estimator used its fallback

  /// The curvature at barycentrics (u, v) of `face` (weights of its vertices 1 and 2) for
  /// the unit normal `n` there: the three vertex tensors rotated into n's tangent plane and
  /// blended (tensors, not directions, which have no consistent sign).
  Curvature interpolate(const TriangleMesh& mesh, std::uint32_t face, double u, double v,
                        const Vec3& n) const;
};

/// Estimates the curvature at every vertex. `vertexNormals` are unit outward normals (the
/// Phong normals of PolySmurf); the Jet and Rossl-Kobbelt estimators use them to orient their
/// own and as the fallback frame, Rusinkiewicz differentiates them.
MeshCurvature estimateCurvature(const TriangleMesh& mesh, const MeshTopology& topology,
                                const std::vector<Vec3>& vertexNormals, CurvatureMethod method);

/// The curvature field at a length scale: the vertex tensors averaged over their one-rings
/// (each neighbour's tensor rotated into the vertex's frame, Rusinkiewicz's way; neighbours
/// whose normal faces away left out), repeated so that the averaging spreads like a Gaussian
/// of standard deviation `scale` (world length; the passes are (scale / mean edge)^2 / 0.43,
/// at most 200 and at most 2.8e7 / vertices: a mesh of 10M vertices gets 2, a smaller scale
/// than asked). Normals and frames stay; principal curvatures and directions are those of
/// the averaged tensors. Scale 0 (or below about half a mean edge) returns the field as it
/// is. Line art draws along it so that strokes follow the shape at the scale of the drawing
/// rather than a scan's noise (Hertzmann & Zorin 2000, Sect. 4, smooth their direction
/// field for the same reason). Throws InvalidArgument for a negative or non-finite scale or
/// a field of another mesh.
MeshCurvature smoothCurvature(const TriangleMesh& mesh, const MeshTopology& topology, const MeshCurvature& field,
                              double scale);
/// The mean edge length of a mesh's triangles (0 for none).
double meanEdgeLength(const TriangleMesh& mesh);

/// Writes `curvature` as CSV, one row per vertex in order, under the header
/// `k1,k2,d1x,d1y,d1z,d2x,d2y,d2z,boundary` (boundary is 0 or 1; each number is the shortest
/// text that reads back as the same double). Undefined (isolated) vertices get `nan` in every
/// curvature column.
/// The file appears whole or not at all; FileError names it otherwise.
void writeCurvatureCsv(const MeshCurvature& curvature, const std::filesystem::path& path);
/// The mesh with its curvature as named point arrays, for writeVtp / writePly (ParaView,
/// MeshLab): Normals (3, the estimator's frame normal), k1, k2, mean, gaussian, d1 and d2 (3
/// each, the principal directions), defined and boundary (0 or 1). Undefined (isolated)
/// vertices get NaN in every curvature array. InvalidArgument for a field of another mesh.
PolyData curvaturePolyData(const TriangleMesh& mesh, const MeshCurvature& curvature);

}  // namespace smurf
