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
#include "smurf/mesh/mesh_curvature.h"
#include "smurf/mesh/mesh_geometry.h"
#include "smurf/mesh/mesh_io.h"
#include "smurf/mesh/mesh_topology.h"

namespace smurf {

namespace detail {
struct CandidateFaces;  // one ray's candidate faces (src/mesh/embree_scene.h)
}

/// How Embree builds a mesh's bounding volume hierarchy (its RTCBuildQuality). Medium is
/// Embree's standard SAH builder; Low its Morton-code builder, which builds the hierarchy about
/// 3x faster (the whole PolySmurf 1.4-1.5x on the bunny and lucy) for rays that cost up to 12%
/// more (docs/benchmarks.md, "Mesh ray casting"): the choice where a mesh is made often and queried
/// little, or where each query costs far more than its traversal (StreamSmurf's refined hits
/// build theirs with it). Embree's High (spatial splits) is not offered: it may report a face
/// more than once to the filter through which PolySmurf collects a ray's candidate faces.
enum class BvhQuality { Low, Medium };

struct PolyOptions {
  NormalWeighting weighting = NormalWeighting::Angle;
  /// Report only hits on faces whose front (counter-clockwise side) faces the ray.
  bool backfaceCulling = false;
  /// Many real meshes are wound clockwise seen from outside (bunny and horse in the
  /// project's data are). When they clearly enclose a negative volume (isInwardWound: holes
  /// may be present, an open sheet is left alone), flip every face so that normals point out
  /// and a convex part has positive curvature; the report's orientationFlipped says so.
  /// Off: the winding decides, as DESIGN.md states.
  bool orientOutward = true;
  /// The vertex curvature estimator (see CurvatureMethod).
  CurvatureMethod curvature = CurvatureMethod::Jet;
  /// Embree's robust traversal (RTC_SCENE_FLAG_ROBUST), which does not let a ray slip
  /// between the faces of an edge or a vertex in single precision. Off, Embree's default
  /// traversal runs faster (docs/benchmarks.md, mesh_bench) and loses more crossings at edges
  /// and vertices: on a closed mesh the checks below find them again (at the price of a
  /// careful pass for those rays); on an open mesh a lost crossing stays lost (measured in
  /// tests/mesh/mesh_test.cpp, PolySmurf.HitListsAgainstBruteForce*). Every hit that is
  /// reported is re-evaluated in double precision either way.
  bool robust = true;
  /// The BVH's build quality (see BvhQuality).
  BvhQuality bvhQuality = BvhQuality::Medium;
};

/// A triangle mesh. Inside is the side its face winding makes inside: faces are counter-
/// clockwise seen from outside, and the face normal (v1 - v0) x (v2 - v0) points out (a mesh
/// wound the other way round is flipped at load unless PolyOptions::orientOutward is off).
///
/// Ray casting runs on an Embree 3 scene built once at construction (robust mode unless
/// PolyOptions::robust is off; single precision inside Embree). Every hit is re-evaluated in
/// double precision: t from the plane of the triangle that holds the point (Embree's face, or the neighbour across an edge where
/// the float traversal reported the face next to it), barycentrics from that point. hitList
/// reports every crossing sorted by t (one traversal recording every candidate; a careful pass per hit where the crossings do
/// not alternate between entering and leaving); a ray through an edge or a vertex, which
/// meets each triangle there, counts once, on the face there that holds the point best (the
/// largest smallest barycentric; the lower index on a tie), whichever face Embree's traversal
/// reported. On a closed mesh (no boundary, no non-manifold
/// edge) a crossing Embree's single-precision traversal loses at a vertex is found again:
/// crossings that do not alternate, or a first crossing that leaves although the ray starts
/// outside, send the ray to a double-precision test of the faces around the candidates (so a
/// ray whose first crossing leaves a closed mesh costs one more traversal: the backward ray
/// that tells inside from outside). A ray that only touches the mesh at a silhouette vertex
/// or edge may or may not report the touch (Embree decides in single precision).
/// Hit.primitive is the triangle, (Hit.u, Hit.v) the barycentrics of vertices 1 and 2.
///
/// Normals: the Phong interpolation of vertex normals (angle- or area-weighted face normals).
/// Curvature: per vertex by PolyOptions::curvature (a degree-4 jet fit by default, see
/// CurvatureMethod); inside a face, the three vertex tensors rotated into the point's frame
/// and blended with the barycentrics (tensors, not directions, which have no consistent
/// sign). Built once, on first use.
///
/// step(): the plane through the point spanned by its normal and the direction cuts the mesh
/// in a polyline; the walk follows it across edges into neighbouring faces until the length
/// is reached, and is empty when it reaches a boundary (or non-manifold) edge first.
/// Points keep no per-point record beyond the hit (face and barycentrics).
class PolySmurf : public Smurf {
 public:
  /// Reads, validates (see MeshReport) and builds a mesh surface.
  static std::shared_ptr<PolySmurf> load(const std::filesystem::path& meshFile,
                                         const PolyOptions& options = {});
  /// A mesh made in code (validated the same way; `name` is used in messages).
  static std::shared_ptr<PolySmurf> fromMesh(TriangleMesh mesh, const std::string& name,
                                             const PolyOptions& options = {});

  /// A mesh that validateMesh already checked, with its report (skips validating again).
  static std::shared_ptr<PolySmurf> fromValidatedMesh(TriangleMesh mesh, MeshReport report,
                                                      const std::string& name,
                                                      const PolyOptions& options = {});
  /// Use load() or fromMesh(); the Key keeps every PolySmurf in a shared_ptr.
  PolySmurf(Key, TriangleMesh mesh, MeshReport report, std::string name, const PolyOptions& options);
  /// (Internal: load and fromMesh) The same, with the vertex-face rows validation made.
  PolySmurf(Key, TriangleMesh mesh, MeshReport report, std::string name, const PolyOptions& options,
            detail::VertexFaceRows&& rows);
  ~PolySmurf() override;

  Bounds bounds() const override { return bounds_; }
  const TriangleMesh& mesh() const { return mesh_; }
  const MeshReport& report() const { return report_; }
  const std::string& name() const { return name_; }
  std::string describe() const override { return "PolySmurf '" + name_ + "'"; }
  const PolySmurf* asMesh() const override { return this; }
  const std::vector<Vec3>& vertexNormals() const { return vertexNormals_; }
  const MeshTopology& topology() const { return topology_; }
  const PolyOptions& options() const { return options_; }
  /// Per-vertex curvature by PolyOptions::curvature; built on first use, thread-safe.
  const MeshCurvature& curvature() const;
  const std::vector<Curvature>& vertexCurvatures() const { return curvature().curvature; }
  /// True for vertices on a boundary edge (their estimate is one-sided).
  const std::vector<bool>& boundaryVertices() const { return topology_.boundaryVertices(); }

  /// Unit outward normal of triangle f.
  Vec3 faceNormal(std::size_t f) const;
  /// True when a ray along `direction` meets triangle f from its front (outer) side.
  bool facesRay(std::uint32_t f, const Vec3& direction) const;
  /// The hit of `ray` with triangle `face` in double precision (t from its plane,
  /// barycentrics there), if t lies in (tMin, tMax) and the ray is not in its plane.
  std::optional<Hit> refineHit(const Ray& ray, std::uint32_t face) const;

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override;
  std::optional<Hit> intersectFirst(const Ray& ray) const override;
  void intersectFirstMany(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const override;
  void intersectAllMany(std::span<const Ray> rays, std::span<std::vector<Hit>> out) const override;
  void evaluate(const SmurfPoint& p, Quantities wanted) const override;
  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                      double distance, double tolerance) const override;

 private:
  struct Embree;
  bool refineInto(const Ray& ray, std::uint32_t face, Hit& h, double& facing) const;  // refineHit's work
  bool containingHit(const Ray& ray, std::uint32_t face, Hit& h, double& facing) const;  // refineInto on the face holding the point
  void walkToContaining(const Ray& ray, Hit& h, double& facing) const;  // containingHit's walk
  void canonicalFace(const Ray& ray, Hit& h, double& facing, double inside) const;  // and at edges
  std::optional<Hit> nearest(const Ray& ray, const std::vector<std::uint32_t>* skip, double minT) const;
  void hitsByPasses(const Ray& ray, std::vector<Hit>& out) const;
  bool mergeCrossing(Hit& last, const Hit& h, double tol) const;
  bool sameCrossing(const Hit& last, const Hit& h, double tol) const;
  static bool holdsBetter(const Hit& h, const Hit& g);
  void addCrossing(const Hit& h, double tol, std::vector<Hit>& out, std::size_t first) const;
  double crossingTolerance(const Ray& ray) const;
  void allCandidates(const Ray& ray, std::vector<Hit>& all) const;
  void traverseRecording(const Ray& ray, detail::CandidateFaces& faces) const;
  void traverseRecordingPacket(const Ray* rays, std::size_t width, detail::CandidateFaces* faces) const;
  void crossingsFrom(const Ray& ray, const detail::CandidateFaces& faces, std::vector<Hit>& out) const;
  void prefetchCorners(std::uint32_t face, bool normals) const;
  void buildScene();  // the Embree scene of mesh_ (in the constructor)
  bool crossingsAlternate(const Ray& ray, const std::vector<Hit>& out, std::size_t first) const;
  std::optional<bool> startsInside(const Ray& ray) const;
  std::optional<Hit> finishFirst(const Ray& ray, bool embreeHit, std::uint32_t face) const;
  bool leavesFromOutside(const Ray& ray, bool entering) const;
  void rescueCrossings(const Ray& ray, std::vector<Hit>& out, std::size_t first) const;

  TriangleMesh mesh_;
  MeshReport report_;
  std::string name_;
  PolyOptions options_;
  Bounds bounds_;
  double diagonal_ = 0.0;  ///< bounds_.diagonal(), the mesh size the tolerances scale with
  std::vector<Vec3> vertexNormals_;
  std::unique_ptr<Embree> embree_;
  MeshTopology topology_;
  bool closed_ = false;  ///< no boundary and no non-manifold edge: crossings alternate
  mutable std::once_flag curvatureOnce_;
  mutable MeshCurvature curvature_;
};

}  // namespace smurf
