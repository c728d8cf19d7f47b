// smurf::fromOpenMesh / polySmurfFromOpenMesh: OpenMesh meshes made in code (quads, double and
// float points, deleted faces) against the same meshes given to smurf directly.

#include <gtest/gtest.h>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <smurf/mesh/openmesh_adapter.h>
#include <smurf/mesh/reference_meshes.h>
#include <smurf/smurf.h>

#include <cmath>
#include <limits>

namespace {

using smurf::Vec3;

struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using DoublePolyMesh = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;
using FloatTriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// The unit cube [0,1]^3 as six outward quads, one corner moved to a value no float holds.
DoublePolyMesh cube(double corner = 0.12345678901234567) {
  DoublePolyMesh m;
  DoublePolyMesh::VertexHandle v[8];
  for (int i = 0; i < 8; ++i) {
    v[i] = m.add_vertex(DoublePolyMesh::Point(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  }
  m.set_point(v[0], DoublePolyMesh::Point(-corner, 0, 0));
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) m.add_face(v[q[0]], v[q[1]], v[q[2]], v[q[3]]);
  return m;
}

TEST(OpenMeshAdapter, QuadsAreTriangulatedAndDoublePointsKeptExactly) {
  smurf::MeshReport report;
  const smurf::TriangleMesh t = smurf::fromOpenMesh(cube(), "cube", report);
  EXPECT_EQ(t.positions.size(), 8u);
  EXPECT_EQ(t.triangles.size(), 12u);
  EXPECT_EQ(report.faces, 6u);
  EXPECT_EQ(report.polygonsTriangulated, 6u);
  EXPECT_EQ(report.boundaryLoops, 0u);
  EXPECT_EQ(t.positions[0].x, -0.12345678901234567);  // bit for bit: no float on the way
  // Ray casting the surface: a ray along +z through the bottom and the top face.
  const auto s = smurf::polySmurfFromOpenMesh(cube(), "cube");
  const smurf::HitList hits = s->hitList(smurf::Ray{Vec3(0.5, 0.6, -1.0), Vec3(0, 0, 1)});
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits.at(0).t, 1.0, 1e-15);
  EXPECT_NEAR(hits.at(1).t, 2.0, 1e-15);
  EXPECT_EQ(s->faceNormal(hits.at(0).primitive), Vec3(0, 0, -1));  // the winding's outward side
  EXPECT_EQ(s->faceNormal(hits.at(1).primitive), Vec3(0, 0, 1));
}

TEST(OpenMeshAdapter, SameCurvatureAsTheMeshGivenDirectly) {
  const smurf::ReferenceMesh ref = smurf::reference::icosphere(3, 1.0, 0.3);
  FloatTriMesh om;
  std::vector<FloatTriMesh::VertexHandle> vh;
  for (const Vec3& p : ref.mesh.positions) vh.push_back(om.add_vertex(FloatTriMesh::Point(float(p.x), float(p.y), float(p.z))));
  for (const auto& f : ref.mesh.triangles) om.add_face(vh[f[0]], vh[f[1]], vh[f[2]]);
  // The float mesh's points, exactly as doubles, given to smurf directly. (Read back from
  // OpenMesh: GCC 12 at -O2 was seen to drop a double -> float -> double round trip through
  // glm's constructor in a vectorised loop, so the test does not round by itself.)
  smurf::TriangleMesh direct = ref.mesh;
  for (std::size_t v = 0; v < vh.size(); ++v) {
    const auto& p = om.point(vh[v]);
    direct.positions[v] = Vec3(p[0], p[1], p[2]);
  }
  const auto a = smurf::polySmurfFromOpenMesh(om, "icosphere");
  const auto b = smurf::PolySmurf::fromMesh(direct, "icosphere");
  ASSERT_EQ(a->mesh().positions.size(), b->mesh().positions.size());
  for (std::size_t v = 0; v < a->mesh().positions.size(); ++v) {
    ASSERT_EQ(a->mesh().positions[v], b->mesh().positions[v]) << "vertex " << v;
    ASSERT_EQ(a->vertexCurvatures()[v].k1, b->vertexCurvatures()[v].k1) << "vertex " << v;
    ASSERT_EQ(a->vertexCurvatures()[v].k2, b->vertexCurvatures()[v].k2) << "vertex " << v;
  }
}

TEST(OpenMeshAdapter, DeletedElementsAreSkippedAndTheHoleReported) {
  FloatTriMesh om;
  const smurf::ReferenceMesh ref = smurf::reference::icosphere(2);
  std::vector<FloatTriMesh::VertexHandle> vh;
  for (const Vec3& p : ref.mesh.positions) vh.push_back(om.add_vertex(FloatTriMesh::Point(float(p.x), float(p.y), float(p.z))));
  for (const auto& f : ref.mesh.triangles) om.add_face(vh[f[0]], vh[f[1]], vh[f[2]]);
  om.request_face_status();
  om.request_edge_status();
  om.request_vertex_status();
  om.delete_face(FloatTriMesh::FaceHandle(7), false);  // not garbage-collected: still indexed
  om.delete_vertex(vh[0], true);                       // its fan and the vertex itself
  smurf::MeshReport report;
  const smurf::TriangleMesh t = smurf::fromOpenMesh(om, "holes", report);
  EXPECT_EQ(t.positions.size(), ref.mesh.positions.size() - 1);
  EXPECT_EQ(t.triangles.size(), ref.mesh.triangles.size() - 1 - 5);  // vertex 0 has valence 5
  EXPECT_GE(report.boundaryLoops, 1u);
  for (const auto& f : t.triangles) {
    for (std::uint32_t v : f) ASSERT_LT(v, t.positions.size());
  }
}

TEST(OpenMeshAdapter, NonFinitePointIsAnErrorNamingTheMeshAndVertex) {
  DoublePolyMesh m = cube();
  m.set_point(DoublePolyMesh::VertexHandle(3), DoublePolyMesh::Point(0, std::numeric_limits<double>::quiet_NaN(), 0));
  smurf::MeshReport report;
  try {
    (void)smurf::fromOpenMesh(m, "my cube", report);
    FAIL() << "expected a FileError";
  } catch (const smurf::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("'my cube'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vertex 3"), std::string::npos) << e.what();
  }
}

}  // namespace
