#pragma once
/// @file
/// PolySmurf: triangle meshes (SMURF case 7), ray cast with Embree.

#include <filesystem>
#include <array>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "smurf/core/smurf.h"
#include "smurf/mesh/mesh_io.h"

namespace smurf {

/// How vertex normals weight the normals of the faces around a vertex.
enum class NormalWeighting { Angle, Area };

struct PolyOptions {
  NormalWeighting weighting = NormalWeighting::Angle;
  /// Report only hits on faces whose front (counter-clockwise side) faces the ray.
  bool backfaceCulling = false;
  /// Many real meshes are wound clockwise seen from outside (bunny, horse and elephant in the
  /// project's data are). When the signed volume enclosed by the faces is negative, flip
  /// every face so that normals point out and a convex part has positive curvature; the
  /// report's orientationFlipped says so. Off: the winding decides, as DESIGN.md states.
  bool orientOutward = true;
};

/// A triangle mesh. Inside is the side its face winding makes inside: faces are counter-
/// clockwise seen from outside, and the face normal (v1 - v0) x (v2 - v0) points out (a mesh
/// wound the other way round is flipped at load unless PolyOptions::orientOutward is off).
///
/// Ray casting runs on an Embree 3 scene built once at construction (robust mode; single
/// precision inside Embree). Every hit is re-evaluated in double precision: t from the
/// triangle's plane, barycentrics from that point. hitList reports every crossing sorted by
/// t, one Embree pass per hit; a ray through an edge or a vertex, which meets each triangle
/// there, counts once. A ray that only touches the mesh at a silhouette vertex or edge may or
/// may not report the touch (Embree decides in single precision). Hit.primitive is the triangle, (Hit.u, Hit.v) the barycentrics of vertices 1
/// and 2.
///
/// Normals: the Phong interpolation of vertex normals (angle- or area-weighted face normals).
/// Curvature: Rusinkiewicz 2004 — per face, the second fundamental form fitted to the vertex
/// normals' differences along the edges; per vertex, the faces' tensors rotated into the
/// vertex frame and weighted by Voronoi area (Meyer et al. 2003's mixed areas); inside a face,
/// the three vertex tensors rotated into the point's frame and blended with the barycentrics
/// (tensors, not directions, which have no consistent sign). Built once, on first use.
/// Per-point memory: vec[0] = face normal.
///
/// @warning step() on meshes is not implemented yet and throws smurf::Error saying so.
class PolySmurf : public Smurf {
 public:
  /// Reads, validates (see MeshReport) and builds a mesh surface.
  static std::shared_ptr<PolySmurf> load(const std::filesystem::path& meshFile,
                                         const PolyOptions& options = {});
  /// A mesh made in code (validated the same way; `name` is used in messages).
  static std::shared_ptr<PolySmurf> fromMesh(TriangleMesh mesh, const std::string& name,
                                             const PolyOptions& options = {});

  PolySmurf(TriangleMesh mesh, MeshReport report, std::string name, const PolyOptions& options);
  ~PolySmurf() override;

  Bounds bounds() const override { return bounds_; }
  const TriangleMesh& mesh() const { return mesh_; }
  const MeshReport& report() const { return report_; }
  const std::string& name() const { return name_; }
  const std::vector<Vec3>& vertexNormals() const { return vertexNormals_; }
  /// Per-vertex curvature (Rusinkiewicz 2004); built on first use, thread-safe.
  const std::vector<Curvature>& vertexCurvatures() const;
  /// True for vertices on a boundary edge (their estimate is one-sided).
  const std::vector<bool>& boundaryVertices() const;

  /// Unit outward normal of triangle f.
  Vec3 faceNormal(std::size_t f) const;
  /// The hit of `ray` with triangle `face` in double precision (t from its plane,
  /// barycentrics there), if t lies in (tMin, tMax) and the ray is not in its plane.
  std::optional<Hit> refineHit(const Ray& ray, std::uint32_t face) const;

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override;
  std::optional<Hit> intersectFirst(const Ray& ray) const override;
  void evaluate(const SmurfPoint& p, Quantities wanted) const override;
  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                      double distance) const override;

 private:
  struct Embree;
  std::optional<Hit> nearest(const Ray& ray, const std::vector<std::uint32_t>* skip, double minT) const;

  TriangleMesh mesh_;
  MeshReport report_;
  std::string name_;
  PolyOptions options_;
  Bounds bounds_;
  std::vector<Vec3> vertexNormals_;
  std::unique_ptr<Embree> embree_;
  // Curvature tensors per vertex in the frame (frameU_, n x frameU_), built once.
  void buildCurvature() const;
  mutable std::once_flag curvatureOnce_;
  mutable std::vector<Vec3> frameU_;
  mutable std::vector<std::array<double, 3>> tensor_;  // (ku, kuv, kv)
  mutable std::vector<Curvature> vertexCurvature_;
  mutable std::vector<bool> boundary_;
};

}  // namespace smurf
