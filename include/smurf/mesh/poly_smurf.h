#pragma once
/// @file
/// PolySmurf: triangle meshes (SMURF case 7), ray cast with Embree.

#include <filesystem>
#include <memory>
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
};

/// A triangle mesh. Inside is the side its face winding makes inside: faces are counter-
/// clockwise seen from outside, and the face normal (v1 - v0) x (v2 - v0) points out.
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
/// Per-point memory: vec[0] = face normal.
///
/// @warning Curvature and step() on meshes are not implemented yet: asking a mesh point for
/// its curvature, or stepping on a mesh, throws smurf::Error saying so.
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
};

}  // namespace smurf
