// Mesh topology, reference meshes and the three curvature estimators against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>
#include <string>
#include <sstream>
#include <fstream>
#include <filesystem>
#include <cstdio>
#include <limits>
#include <random>

#include "math/least_squares.h"
#include "mesh/height_fit.h"
#include "mesh/vertex_faces.h"
#include "smurf/smurf.h"

namespace smurf {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(LeastSquares, OverdeterminedUnderdeterminedAndRankDeficient) {
  detail::LeastSquares ls;
  std::vector<double> X;
  // Fit y = 1 + 2 x through four points exactly (columns 1, x; column-major).
  const std::vector<double> A = {1, 1, 1, 1, 0, 1, 2, 3}, B = {1, 3, 5, 7};
  ASSERT_TRUE(ls.solve(A, 4, 2, B, 1, X, 1e-12));
  EXPECT_NEAR(X[0], 1.0, 1e-14);
  EXPECT_NEAR(X[1], 2.0, 1e-14);
  // Least norm: x + y + 2 z = 6 -> (1, 1, 2).
  ASSERT_TRUE(ls.solve({1, 1, 2}, 1, 3, {6}, 1, X, 1e-12));
  EXPECT_NEAR(X[0], 1.0, 1e-14);
  EXPECT_NEAR(X[1], 1.0, 1e-14);
  EXPECT_NEAR(X[2], 2.0, 1e-14);
  // Two identical columns: rank deficient, refused.
  EXPECT_FALSE(ls.solve({1, 2, 3, 1, 2, 3}, 3, 2, {1, 2, 3}, 1, X, 1e-10));
  // Normal equations: the same fit as above, G = A^T A, r = A^T B (row-major).
  double G[4] = {4, 6, 6, 14}, r[2] = {16, 34};
  ASSERT_TRUE(detail::solveNormalEquations<2>(G, r, 1e-12));
  EXPECT_NEAR(r[0], 1.0, 1e-13);
  EXPECT_NEAR(r[1], 2.0, 1e-13);
  double S[4] = {1, 1, 1, 1}, s[2] = {1, 1};
  EXPECT_FALSE(detail::solveNormalEquations<2>(S, s, 1e-8));
}

// The normal equations' solver is invariant to the scale of the fit's columns: its pivot
// test is relative to the diagonal, i.e. that of the unit-diagonal matrix (an absolute test
// fails here). Columns scaled by up to 1e8, 1 and 1e-8 solve as well as unscaled ones; two
// nearly dependent columns are refused at any scale; `wanted` solves only the trailing
// unknowns.
TEST(LeastSquares, NormalEquationsAreScaleInvariantAndSolveTheTrailingUnknowns) {
  const double A[3][3] = {{4, 1, 0.5}, {1, 3, 0.25}, {0.5, 0.25, 2}};  // SPD, well conditioned
  const double x[3] = {1.5, -2, 0.75};
  for (double spread : {1.0, 1e4, 1e8}) {  // at 1e8 the last diagonal is 2e-16 < rcond^2
    const double d[3] = {spread, 1.0, 1.0 / spread};
    double G[9], r[3] = {0, 0, 0};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) G[i * 3 + j] = d[i] * A[i][j] * d[j];
    }
    // G (x / d) = D A x: the unknowns of the scaled system are x_i / d_i.
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r[i] += G[i * 3 + j] * x[j] / d[j];
    }
    double all[3] = {r[0], r[1], r[2]}, G2[9];
    std::copy(G, G + 9, G2);
    ASSERT_TRUE(detail::solveNormalEquations<3>(G, all, 1e-6)) << "spread " << spread;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(all[i] * d[i], x[i], 1e-13) << i << ", spread " << spread;
    double last[3] = {r[0], r[1], r[2]};
    ASSERT_TRUE(detail::solveNormalEquations<3>(G2, last, 1e-6, 1));
    EXPECT_EQ(last[2], all[2]);  // the same operations on the trailing unknown
    // Columns 0 and 1 made nearly equal (cosine 1 - 1e-12): refused at rcond 1e-4.
    double S[9], s[3] = {1, 1, 1};
    const double B[3][3] = {{1, 1 - 1e-12, 0.1}, {1 - 1e-12, 1, 0.1}, {0.1, 0.1, 1}};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) S[i * 3 + j] = d[i] * B[i][j] * d[j];
    }
    EXPECT_FALSE(detail::solveNormalEquations<3>(S, s, 1e-4)) << "spread " << spread;
  }
}

// Four systems in the lanes of Lanes solve exactly as each does alone (bit for bit, the
// trailing unknowns and the failure of an ill-conditioned one), and a lane that fails does
// not disturb the others.
TEST(LeastSquares, NormalEquationsInLanesSolveAsEachSystemAlone) {
  constexpr int n = 14;
  std::mt19937 rng(11);
  std::normal_distribution<double> N;
  int failed = 0;
  for (int trial = 0; trial < 50; ++trial) {
    double G[4][n * n], r[4][n];
    for (int l = 0; l < 4; ++l) {
      double A[2 * n][n];  // G = A^T A of a random tall matrix: SPD
      for (auto& row : A) {
        for (double& a : row) a = N(rng);
      }
      if (l == trial % 4 && trial % 3 == 0) {
        for (int i = 0; i < 2 * n; ++i) A[i][5] = A[i][9] * (1.0 + 1e-13);  // nearly dependent
      }
      for (int i = 0; i < n; ++i) {
        r[l][i] = N(rng);
        for (int j = 0; j < n; ++j) {
          G[l][i * n + j] = 0.0;
          for (int k = 0; k < 2 * n; ++k) G[l][i * n + j] += A[k][i] * A[k][j];
        }
      }
    }
    detail::Lanes GL[n * n], rL[n];
    for (int i = 0; i < n * n; ++i) GL[i] = detail::Lanes{G[0][i], G[1][i], G[2][i], G[3][i]};
    for (int i = 0; i < n; ++i) rL[i] = detail::Lanes{r[0][i], r[1][i], r[2][i], r[3][i]};
    detail::LaneMask ok;
    const bool any = detail::solveNormalEquations<n, 1, detail::Lanes>(GL, rL, 1e-7, 5, &ok);
    bool anyAlone = false;
    for (int l = 0; l < 4; ++l) {
      const bool alone = detail::solveNormalEquations<n>(G[l], r[l], 1e-7, 5);
      anyAlone |= alone;
      failed += !alone;
      EXPECT_EQ(ok[l] != 0, alone) << "trial " << trial << ", lane " << l;
      if (!alone) continue;
      for (int i = n - 5; i < n; ++i) EXPECT_EQ(rL[i][l], r[l][i]) << "trial " << trial << ", lane " << l;
    }
    EXPECT_EQ(any, anyAlone);
  }
  EXPECT_EQ(failed, 17);  // the nearly dependent systems, and only they
}

TEST(MeshTopology, RingsAcrossAndBoundaries) {
  const ReferenceMesh sphere = reference::icosphere(2);
  const MeshTopology t(sphere.mesh);
  int valence5 = 0;
  for (std::uint32_t v = 0; v < t.vertexCount(); ++v) {
    ASSERT_TRUE(t.ringOrdered(v));
    EXPECT_FALSE(t.boundary(v));
    const auto ring = t.ring(v);
    ASSERT_EQ(ring.size(), t.faces(v).size());
    valence5 += ring.size() == 5;
    // Counter-clockwise around the outward normal: consecutive neighbours turn positively.
    const Vec3 p = sphere.mesh.positions[v];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Vec3 a = sphere.mesh.positions[ring[k]] - p, b = sphere.mesh.positions[ring[(k + 1) % ring.size()]] - p;
      EXPECT_GT(glm::dot(glm::cross(a, b), p), 0.0);
    }
  }
  EXPECT_EQ(valence5, 12);
  for (std::uint32_t f = 0; f < t.faceCount(); ++f) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t g = t.across(f, e);
      ASSERT_NE(g, MeshTopology::kNone);
      bool back = false;
      for (int k = 0; k < 3; ++k) back |= t.across(g, k) == f;
      EXPECT_TRUE(back);
    }
  }
  // k-rings of a regular torus grid: 1 + 6 + 12 + 18 vertices.
  const MeshTopology torus(reference::torus(32, 16).mesh);
  std::vector<std::uint32_t> ring, mark(torus.vertexCount(), 0);
  torus.kRing(40, 3, ring, mark, 1);
  EXPECT_EQ(ring.size(), 37u);
  EXPECT_EQ(ring[0], 40u);
  torus.kRing(40, 1, ring, mark, 2);
  EXPECT_EQ(ring.size(), 7u);
  // An open grid: the 4 (n - 1) boundary vertices, corner rings start and end on the boundary.
  const int n = 9;
  const MeshTopology sheet(reference::saddle(n).mesh);
  int boundary = 0;
  for (std::uint32_t v = 0; v < sheet.vertexCount(); ++v) boundary += sheet.boundary(v);
  EXPECT_EQ(boundary, 4 * (n - 1));
  EXPECT_TRUE(sheet.ringOrdered(0));
  EXPECT_EQ(sheet.faces(0).size() + 1, sheet.ring(0).size());
  int open = 0;
  for (std::uint32_t f = 0; f < sheet.faceCount(); ++f) {
    for (int e = 0; e < 3; ++e) open += sheet.across(f, e) == MeshTopology::kNone;
  }
  EXPECT_EQ(open, 4 * (n - 1));
  // A bow tie (two triangles sharing only vertex 0): vertex 0 is not ordered, both fans kept.
  TriangleMesh bow;
  bow.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  bow.triangles = {{0, 1, 2}, {0, 3, 4}};
  const MeshTopology bt(bow);
  EXPECT_FALSE(bt.ringOrdered(0));
  EXPECT_EQ(bt.ring(0).size(), 4u);
}

// The face across each edge and the boundary flags as their definitions say, checked face by
// face against a search over all faces, on a sheet of several chunks of vertices with a fin (an
// edge of three faces), a hole, and a face that uses a vertex twice; and the same topology on
// one thread or two.
TEST(MeshTopology, AcrossAndBoundariesByDefinitionOnAnyThreadCount) {
  TriangleMesh m = reference::saddle(92).mesh;  // 8464 vertices: two chunks of 8192
  const auto nv = std::uint32_t(m.positions.size());
  m.positions.push_back({0.0, 0.0, 5.0});
  m.triangles.push_back({m.triangles[500][0], m.triangles[500][1], nv});  // a fin on face 500's edge 0
  m.triangles.push_back({0, 0, 1});  // a face using vertex 0 twice, on the sheet's boundary edge (0, 1)
  m.triangles.erase(m.triangles.begin() + 3000);  // a hole
  auto count = [](const std::array<std::uint32_t, 3>& t, std::uint32_t v) {
    return int(t[0] == v) + int(t[1] == v) + int(t[2] == v);
  };
  setMaxThreads(1);
  const MeshTopology one(m);
  setMaxThreads(2);
  const MeshTopology two(m);
  setMaxThreads(0);
  std::vector<bool> boundary(m.positions.size(), false);
  int fins = 0, open = 0;
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = m.triangles[f][e], b = m.triangles[f][(e + 1) % 3];
      // The faces around a (each as often as it uses a) that also use b, f itself left out.
      int others = 0;
      std::uint32_t other = MeshTopology::kNone;
      for (std::uint32_t g = 0; g < m.triangles.size(); ++g) {
        if (g == f || count(m.triangles[g], b) == 0) continue;
        others += count(m.triangles[g], a);
        if (count(m.triangles[g], a) > 0) other = g;
      }
      const std::uint32_t want = others == 1 ? other : MeshTopology::kNone;
      ASSERT_EQ(one.across(f, e), want) << "face " << f << ", edge " << e;
      ASSERT_EQ(two.across(f, e), want) << "face " << f << ", edge " << e << ", two threads";
      if (others == 0) boundary[a] = boundary[b] = true;
      open += others == 0;
      fins += others >= 2;
    }
  }
  EXPECT_GE(fins, 3);  // the fin's edge from each of its three faces (and the doubled vertex's)
  EXPECT_NE(one.across(std::uint32_t(m.triangles.size() - 1), 1), MeshTopology::kNone);  // (0, 1): one other face
  EXPECT_GE(open, 4 * 91 + 3);  // the sheet's edge and the hole's
  EXPECT_EQ(one.boundaryVertices(), boundary);
  EXPECT_EQ(two.boundaryVertices(), boundary);
  for (std::uint32_t v = 0; v < m.positions.size(); ++v) {
    ASSERT_EQ(one.ringOrdered(v), two.ringOrdered(v));
    const auto r1 = one.ring(v), r2 = two.ring(v);
    ASSERT_TRUE(std::equal(r1.begin(), r1.end(), r2.begin(), r2.end())) << "vertex " << v;
  }
}

// Every vertex's faces in face order, each as often as the face uses the vertex, on one thread
// and on two (where the faces are counted and filed in blocks on each thread), by definition.
TEST(VertexFaceRows, EveryVertexsFacesInOrderOnAnyThreadCount) {
  const std::uint32_t nv = 9000;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::uint32_t> vertex(0, nv - 10);  // the last 9 vertices: no face
  for (int f = 0; f < 70000; ++f) faces.push_back({vertex(rng), vertex(rng), vertex(rng)});
  faces[123] = {7, 7, 8};  // a face using vertex 7 twice
  faces[40000] = {7, 9, 7};
  std::vector<std::vector<std::uint32_t>> want(nv);
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    for (std::uint32_t v : faces[f]) want[v].push_back(f);
  }
  for (int threads : {1, 2}) {
    setMaxThreads(threads);
    std::vector<std::uint32_t> start{99}, list{1, 2, 3};  // replaced, whatever they held
    detail::vertexFaceRows(faces, nv, start, list);
    ASSERT_EQ(start.size(), nv + 1u) << threads;
    EXPECT_EQ(start[0], 0u);
    ASSERT_EQ(list.size(), 3 * faces.size()) << threads;
    for (std::uint32_t v = 0; v < nv; ++v) {
      const std::vector<std::uint32_t> row(list.begin() + start[v], list.begin() + start[v + 1]);
      ASSERT_EQ(row, want[v]) << "vertex " << v << ", " << threads << " threads";
    }
  }
  setMaxThreads(0);
}

TEST(ReferenceMeshes, OnTheSurfaceWithKnownCurvature) {
  const ReferenceMesh t = reference::torus(64, 32, 2.0, 1.0, 0.3, 7);
  for (const Vec3& p : t.mesh.positions) {
    const double rho = std::hypot(p.x, p.y);
    EXPECT_NEAR(std::hypot(rho - 2.0, p.z), 1.0, 1e-14);
  }
  EXPECT_EQ(t.name, "torus 64x32 jitter 0.3");
  EXPECT_EQ(reference::torus(64, 32, 2.0, 1.0, 0.3, 7).mesh.positions, t.mesh.positions);  // repeatable
  EXPECT_NE(reference::torus(64, 32, 2.0, 1.0, 0.3, 8).mesh.positions, t.mesh.positions);
  EXPECT_NEAR(t.maxAbsCurvature, 1.0, 1e-14);  // the meridian circles
  // Regular torus vertex 0 is on the outer equator: k1 = 1 / r, k2 = 1 / (R + r).
  const ReferenceMesh r = reference::torus(8, 8);
  EXPECT_NEAR(r.curvature[0].k1, 1.0, 1e-14);
  EXPECT_NEAR(r.curvature[0].k2, 1.0 / 3.0, 1e-14);
  EXPECT_NEAR(std::fabs(r.curvature[0].dir1.z), 1.0, 1e-14);  // along the meridian
  // Ellipsoid (1, 2, 3): on the surface, Gaussian curvature 1 / (a b c)^2 / |p / radii^2|^4.
  const ReferenceMesh e = reference::ellipsoid(2);
  for (std::size_t i = 0; i < e.mesh.positions.size(); ++i) {
    const Vec3 p = e.mesh.positions[i];
    EXPECT_NEAR(p.x * p.x + p.y * p.y / 4 + p.z * p.z / 9, 1.0, 1e-14);
    const double q = p.x * p.x + p.y * p.y / 16 + p.z * p.z / 81;
    EXPECT_NEAR(e.curvature[i].gaussian(), 1.0 / (36.0 * q * q), 1e-13);
    EXPECT_GE(e.curvature[i].k2, 0.0);
  }
  const ReferenceMesh s = reference::saddle(5);
  EXPECT_NEAR(s.curvature[12].k1, 1.0, 1e-14);  // the centre: k = +-1 along y and x
  EXPECT_NEAR(s.curvature[12].k2, -1.0, 1e-14);
  EXPECT_NEAR(std::fabs(s.curvature[12].dir1.y), 1.0, 1e-14);
  const ReferenceMesh sphere = reference::icosphere(3, 2.0, 0.3);
  for (std::size_t i = 0; i < sphere.mesh.positions.size(); ++i) {
    EXPECT_NEAR(glm::length(sphere.mesh.positions[i]), 2.0, 1e-14);
    EXPECT_NEAR(sphere.curvature[i].k1, 0.5, 1e-14);
  }
  EXPECT_THROW(reference::torus(64, 32, 1.0, 2.0), InvalidArgument);
  EXPECT_THROW(reference::icosphere(3, 1.0, 0.7), InvalidArgument);
  EXPECT_THROW(reference::saddle(1), InvalidArgument);
}

struct Accuracy {
  double rms = 0.0, max = 0.0;
};

Accuracy accuracy(const ReferenceMesh& ref, CurvatureMethod method) {
  PolyOptions o;
  o.curvature = method;
  const auto s = PolySmurf::fromMesh(ref.mesh, ref.name, o);
  const auto& k = s->vertexCurvatures();
  Accuracy a;
  double se = 0.0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    EXPECT_TRUE(std::isfinite(k[i].k1) && std::isfinite(k[i].k2));
    const double e1 = (k[i].k1 - ref.curvature[i].k1) / ref.maxAbsCurvature;
    const double e2 = (k[i].k2 - ref.curvature[i].k2) / ref.maxAbsCurvature;
    se += e1 * e1 + e2 * e2;
    a.max = std::max({a.max, std::fabs(e1), std::fabs(e2)});
  }
  a.rms = std::sqrt(se / (2.0 * double(k.size())));
  std::printf("%-28s %-13s k RMS %.3e max %.3e\n", ref.name.c_str(),
              std::string(curvatureMethodName(method)).c_str(), a.rms, a.max);
  return a;
}

// The bounds below are about 1.3x what bench/mesh_curvature_bench measured (printed here
// too); the orders are the measured convergence rates less about 0.3.
TEST(MeshCurvature, JetFitIsFourthOrderAndBeatsThePeersTolerances) {
  const Accuracy t64 = accuracy(reference::torus(64, 32, 2, 1, 0.3), CurvatureMethod::Jet);
  const Accuracy t128 = accuracy(reference::torus(128, 64, 2, 1, 0.3), CurvatureMethod::Jet);
  EXPECT_LT(t64.rms, 9.5e-3);   // measured 7.2e-3 (CGAL degree 4 on the 3-ring: 8.4e-3)
  EXPECT_LT(t128.rms, 7.3e-4);  // measured 5.6e-4 (CGAL degree 4: 7.3e-4)
  EXPECT_GT(std::log2(t64.rms / t128.rms), 3.3);
  const Accuracy sphere = accuracy(reference::icosphere(4, 1.0, 0.3), CurvatureMethod::Jet);
  EXPECT_LT(sphere.rms, 2.2e-4);  // measured 1.7e-4
  const Accuracy ell = accuracy(reference::ellipsoid(4, Vec3(1, 2, 3), 0.3), CurvatureMethod::Jet);
  EXPECT_LT(ell.rms, 1.6e-3);  // measured 1.2e-3
  // The open saddle: boundary vertices get one-sided (widened) fits, finite and close.
  const Accuracy saddle = accuracy(reference::saddle(33, 1.0, 0.3), CurvatureMethod::Jet);
  EXPECT_LT(saddle.rms, 1.3e-3);  // measured 9.9e-4
  EXPECT_LT(saddle.max, 3.1e-2);  // measured 2.4e-2, at a corner
}

TEST(MeshCurvature, RosslKobbeltOnRegularAndIrregularMeshes) {
  // On a sphere the exponential map of the 1-ring is exact (chord heights are |q|^2 / 2r):
  // rounding only.
  EXPECT_LT(accuracy(reference::icosphere(3, 1.0, 0.3), CurvatureMethod::RosslKobbelt).max, 1e-12);
  const Accuracy r64 = accuracy(reference::torus(64, 32), CurvatureMethod::RosslKobbelt);
  const Accuracy r128 = accuracy(reference::torus(128, 64), CurvatureMethod::RosslKobbelt);
  EXPECT_LT(r128.rms, 1.1e-3);  // measured 8.6e-4
  EXPECT_GT(std::log2(r64.rms / r128.rms), 1.6);  // measured 1.95 on regular grids
  // Irregular: first order (the identity first fundamental form is only first-order right).
  const Accuracy j64 = accuracy(reference::torus(64, 32, 2, 1, 0.3), CurvatureMethod::RosslKobbelt);
  const Accuracy j128 = accuracy(reference::torus(128, 64, 2, 1, 0.3), CurvatureMethod::RosslKobbelt);
  EXPECT_LT(j128.rms, 1.1e-2);  // measured 8.4e-3 (CGAL degree 2 on the 2-ring: 1.3e-2)
  EXPECT_GT(std::log2(j64.rms / j128.rms), 0.7);
  const Accuracy saddle = accuracy(reference::saddle(33), CurvatureMethod::RosslKobbelt);
  EXPECT_LT(saddle.rms, 1.2e-2);  // measured 9.1e-3
}

TEST(MeshCurvature, RusinkiewiczOnRegularMeshes) {
  const Accuracy t = accuracy(reference::torus(128, 64), CurvatureMethod::Rusinkiewicz);
  EXPECT_LT(t.rms, 1.4e-3);  // measured 1.1e-3
  const Accuracy s = accuracy(reference::icosphere(4), CurvatureMethod::Rusinkiewicz);
  EXPECT_LT(s.rms, 1.2e-2);  // measured 9.4e-3
}

TEST(MeshCurvature, DirectionsSignsAndFacesInterior) {
  const ReferenceMesh ref = reference::torus(128, 64, 2, 1, 0.3);
  for (CurvatureMethod m : {CurvatureMethod::Jet, CurvatureMethod::RosslKobbelt, CurvatureMethod::Rusinkiewicz}) {
    PolyOptions o;
    o.curvature = m;
    const auto s = PolySmurf::fromMesh(ref.mesh, ref.name, o);
    const MeshCurvature& c = s->curvature();
    EXPECT_EQ(c.method, m);
    double worst = 0.0;
    for (std::size_t i = 0; i < ref.mesh.positions.size(); ++i) {
      const Curvature& k = c.curvature[i];
      // Right-handed frame with the estimator's normal, close to the exact normal.
      EXPECT_NEAR(glm::dot(glm::cross(k.dir1, k.dir2), c.normal[i]), 1.0, 1e-9);
      // Within 3 degrees of the exact normal (angle-weighted vertex normals on this jittered
      // mesh are off by up to 2.7 degrees; the jet's own normal by far less).
      EXPECT_GT(glm::dot(c.normal[i], ref.normal[i]), std::cos(3.0 * kPi / 180));
      worst = std::max(worst, std::acos(std::min(1.0, std::fabs(glm::dot(k.dir1, ref.curvature[i].dir1)))));
    }
    // Measured worst k1 direction errors: jet 0.19, rk 2.6, Rusinkiewicz 6.3 degrees.
    const double bound = m == CurvatureMethod::Jet ? 0.3 : m == CurvatureMethod::RosslKobbelt ? 3.5 : 8.0;
    EXPECT_LT(worst * 180 / kPi, bound) << curvatureMethodName(m);
    // Inside a face: blended tensors, still close to the exact values at the hit.
    const auto p = s->firstHit(Ray{Vec3(5.0, 0.3, 0.2), Vec3(-1, 0, 0)});  // near the outer equator
    ASSERT_TRUE(p);
    const Vec3 x = p->position();
    const double v = std::atan2(x.z, std::hypot(x.x, x.y) - 2.0);
    const double tol = m == CurvatureMethod::Jet ? 2e-3 : 5e-2;  // jet: fourth order
    EXPECT_NEAR(p->curvature().k1, 1.0, tol) << curvatureMethodName(m);
    EXPECT_NEAR(p->curvature().k2, std::cos(v) / (2.0 + std::cos(v)), tol) << curvatureMethodName(m);
  }
}

TEST(MeshCurvature, BoundaryIsolatedAndBadInput) {
  TriangleMesh m = reference::saddle(9).mesh;
  m.positions.push_back(Vec3(5, 5, 5));  // isolated
  const MeshTopology topo(m);
  std::vector<Vec3> normals(m.positions.size(), Vec3(0, 0, 1));
  normals.back() = Vec3(0.0);
  for (CurvatureMethod method : {CurvatureMethod::Jet, CurvatureMethod::RosslKobbelt, CurvatureMethod::Rusinkiewicz}) {
    const MeshCurvature c = estimateCurvature(m, topo, normals, method);
    EXPECT_FALSE(c.defined.back());
    EXPECT_FALSE(c.curvature.back().defined);  // undefined, not a flat zero
    EXPECT_TRUE(std::isnan(c.curvature.back().k1) && std::isnan(c.curvature.back().dir2.z));
    EXPECT_TRUE(c.boundary[0]);
    EXPECT_FALSE(c.boundary[40]);  // the centre of the 9 x 9 grid
    for (std::size_t i = 0; i + 1 < m.positions.size(); ++i) {
      EXPECT_TRUE(c.defined[i]);
      EXPECT_TRUE(c.curvature[i].defined);
      EXPECT_TRUE(std::isfinite(c.curvature[i].k1) && std::isfinite(c.curvature[i].k2)) << i;
    }
  }
  EXPECT_THROW(estimateCurvature(m, topo, {}, CurvatureMethod::Jet), InvalidArgument);
  EXPECT_EQ(parseCurvatureMethod("rk"), CurvatureMethod::RosslKobbelt);
  EXPECT_EQ(parseCurvatureMethod("rossl-kobbelt"), CurvatureMethod::RosslKobbelt);
  EXPECT_EQ(parseCurvatureMethod(curvatureMethodName(CurvatureMethod::Jet)), CurvatureMethod::Jet);
  try {
    parseCurvatureMethod("cubic");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'cubic'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("rusinkiewicz"), std::string::npos);
  }
}

// The fast height fits (moments over four points at once, four fits in the lanes of one
// LDL^T, the AVX2 build where the processor has it) against the plain reference, point by
// point: random neighbourhoods of quartic height fields with noise, every degree. Rounding
// differs (the sums run in another order), so the coefficients agree to 1e-9 of their scale
// (the systems' condition numbers reach about 1e5); the lanes equal heightFit(4) bit for bit.
// writeCurvatureCsv formats its rows on every core, runs of 1024 vertices, 8 runs at a time:
// 140,000 vertices (18 windows, the last of one short run) come back row by row in vertex
// order, every number exactly (the shortest round-trip text), undefined vertices as NaN and the boundary flag
// last.
TEST(MeshCurvature, CsvRowsComeBackInOrderAndExactly) {
  MeshCurvature c;
  const std::size_t n = 140000;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (std::size_t v = 0; v < n; ++v) {
    Curvature k;
    k.k1 = U(rng) * 1e3, k.k2 = U(rng) * 1e-3;
    k.dir1 = Vec3(U(rng), U(rng), U(rng)), k.dir2 = Vec3(U(rng), U(rng), double(v));
    k.defined = v % 997 != 5;
    c.curvature.push_back(k);
    c.boundary.push_back(v % 3 == 0);
  }
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "smurf_curvature_rows.csv";
  writeCurvatureCsv(c, path);
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "k1,k2,d1x,d1y,d1z,d2x,d2y,d2z,boundary");
  std::size_t rows = 0, wrong = 0;
  while (std::getline(in, line)) {
    const std::size_t v = rows++;
    if (v >= n) break;
    const Curvature& k = c.curvature[v];
    std::istringstream fields(line);
    std::string f;
    std::vector<double> got;
    while (std::getline(fields, f, ',')) got.push_back(std::strtod(f.c_str(), nullptr));
    const double want[9] = {k.k1, k.k2, k.dir1.x, k.dir1.y, k.dir1.z, k.dir2.x, k.dir2.y, k.dir2.z, c.boundary[v] ? 1.0 : 0.0};
    bool ok = got.size() == 9 && got[8] == want[8];
    for (int i = 0; ok && i < 8; ++i) ok = k.defined ? got[i] == want[i] : std::isnan(got[i]);
    if (!ok && ++wrong < 4) ADD_FAILURE() << "row of vertex " << v << ": " << line;
  }
  std::filesystem::remove(path);
  EXPECT_EQ(rows, n);
  EXPECT_EQ(wrong, 0u);
}

TEST(HeightFit, FastPathsMatchThePlainReference) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> columns;
  int compared = 0, inLanes = 0;
  detail::JetLanes lanes{};
  double laneH[detail::kLanes], aloneX[detail::kLanes][5];
  for (int trial = 0; trial < 200; ++trial) {
    const int degree = 2 + trial % 3;
    const int count = detail::fitColumns(degree) + 3 + int(rng() % 40);
    const Vec3 n = glm::normalize(Vec3(U(rng), U(rng), U(rng)));
    const Vec3 e1 = anyPerpendicular(n), e2 = glm::cross(n, e1);
    const double c[6] = {U(rng), U(rng), U(rng), U(rng), 0.3 * U(rng), 0.3 * U(rng)};
    std::vector<Vec3> q;
    for (int i = 0; i < count; ++i) {
      const double x = 0.2 * U(rng), y = 0.2 * U(rng);
      const double z = c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x * x * x * y + c[4] * x + c[5] * y + 1e-4 * U(rng);
      q.push_back(x * e1 + y * e2 + z * n);
    }
    const detail::Neighbours around{q.data()};
    double fast[5], ref[5], hFast = 0.0, hRef = 0.0;
    const bool okFast = detail::heightFit(degree, around, count, e1, e2, n, columns, fast, hFast);
    const bool okRef = detail::heightFitReference(degree, around, count, e1, e2, n, ref, hRef);
    ASSERT_EQ(okFast, okRef) << trial;
    if (!okFast) continue;
    ++compared;
    EXPECT_NEAR(hFast, hRef, 1e-15 * hRef) << trial;
    double scale = 0.0;
    for (double v : ref) scale = std::max(scale, std::fabs(v));
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(fast[k], ref[k], 1e-9 * scale) << "trial " << trial << " coefficient " << k;
    if (degree == 4 && count >= 2 * detail::kJetColumns) {
      const int lane = inLanes++ % detail::kLanes;
      detail::jetGramLane(around, count, e1, e2, n, columns, lanes, lane, laneH[lane]);
      std::copy(fast, fast + 5, aloneX[lane]);
      if (lane == detail::kLanes - 1) {
        detail::jetSolveLanes(lanes);
        for (int l = 0; l < detail::kLanes; ++l) {
          ASSERT_TRUE(lanes.ok[l]);
          for (int k = 0; k < 5; ++k) EXPECT_EQ(lanes.R[detail::kJetColumns - 5 + k][l], aloneX[l][k]);
        }
      }
    }
  }
  EXPECT_GT(compared, 150);
  EXPECT_GE(inLanes, 16);
}

// Smoothing of the curvature field (issue #18 item 1): the RMS of max(|k1 - k1'|, |k2 - k2'|)
// over the defined vertices, relative to maxK, and the RMS angle (degrees, mod 180) between
// the maximum directions where both fields have k1 - k2 > 0.2 maxK.
struct FieldDifference {
  double k = 0.0, degrees = 0.0;
};
FieldDifference difference(const std::vector<Curvature>& a, const std::vector<Curvature>& b, double maxK) {
  double sk = 0.0, sd = 0.0;
  std::size_t nk = 0, nd = 0;
  for (std::size_t v = 0; v < a.size(); ++v) {
    if (!a[v].defined || !b[v].defined) continue;
    const double e = std::max(std::fabs(a[v].k1 - b[v].k1), std::fabs(a[v].k2 - b[v].k2)) / maxK;
    sk += e * e;
    ++nk;
    if (a[v].k1 - a[v].k2 > 0.2 * maxK && b[v].k1 - b[v].k2 > 0.2 * maxK) {
      const double c = std::min(1.0, std::fabs(glm::dot(glm::normalize(a[v].dir1), glm::normalize(b[v].dir1))));
      sd += std::pow(std::acos(c) * 180.0 / kPi, 2);
      ++nd;
    }
  }
  return {std::sqrt(sk / double(std::max<std::size_t>(nk, 1))), std::sqrt(sd / double(std::max<std::size_t>(nd, 1)))};
}

TEST(SmoothCurvature, ConvergesToTheFieldAsTheScaleShrinks) {
  const ReferenceMesh t = reference::torus(96, 48, 2.0, 1.0, 0.3, 3);
  const auto mesh = PolySmurf::fromMesh(t.mesh, "torus");
  const MeshCurvature& raw = mesh->curvature();
  const double e = meanEdgeLength(mesh->mesh());
  // Scale 0, and scales below the spread of one pass, give the field bit for bit.
  for (double scale : {0.0, 0.3 * e}) {
    const MeshCurvature same = smoothCurvature(mesh->mesh(), mesh->topology(), raw, scale);
    EXPECT_EQ(same.tensor, raw.tensor) << "scale " << scale;
  }
  double previous = std::numeric_limits<double>::infinity();
  for (double f : {8.0, 4.0, 2.0, 1.0}) {
    const MeshCurvature s = smoothCurvature(mesh->mesh(), mesh->topology(), raw, f * e);
    const FieldDifference d = difference(s.curvature, raw.curvature, t.maxAbsCurvature);
    std::printf("torus: scale %.0f edges, field moved by k %.2e, directions %.3f deg\n", f, d.k, d.degrees);
    // Halving the scale moves the field at least 1.8 times less (a Gaussian's bias goes
    // like its variance: 4 times; 2.8-3.5 here, where the finest scales are a few passes).
    EXPECT_LT(d.k, previous / 1.8);
    EXPECT_GT(d.k, 0.0);
    previous = d.k;
  }
  EXPECT_LT(previous, 0.012);  // 1.1% of max |k| at one mean edge
  EXPECT_THROW(smoothCurvature(mesh->mesh(), mesh->topology(), raw, -1.0), InvalidArgument);
  EXPECT_THROW(smoothCurvature(mesh->mesh(), mesh->topology(), raw, std::nan("")), InvalidArgument);
}

// One pass is the same arithmetic whether each neighbour's frame map is found in the pass
// (one or two passes) or once for all of them (three or more): two passes twice are four
// passes at once, bit for bit. (A scale s gives round(s^2 / (0.43 e^2)) passes.)
TEST(SmoothCurvature, FrameMapsKeptAcrossPassesChangeNothing) {
  const ReferenceMesh t = reference::torus(64, 32, 2.0, 1.0, 0.3, 4);
  const auto mesh = PolySmurf::fromMesh(t.mesh, "torus");
  const double e = meanEdgeLength(mesh->mesh());
  const double two = std::sqrt(2.0 * 0.43) * e, four = std::sqrt(4.0 * 0.43) * e;
  const MeshCurvature once = smoothCurvature(mesh->mesh(), mesh->topology(), mesh->curvature(), two);
  const MeshCurvature twice = smoothCurvature(mesh->mesh(), mesh->topology(), once, two);
  const MeshCurvature atOnce = smoothCurvature(mesh->mesh(), mesh->topology(), mesh->curvature(), four);
  EXPECT_NE(once.tensor, mesh->curvature().tensor);
  EXPECT_EQ(twice.tensor, atOnce.tensor);
}

// On a smooth field the smoothing keeps the directions (the ellipsoid's closed form: 0.01 ->
// 0.5 degrees at 3 mean edges) and biases the curvatures by the averaging (1.7e-4 -> 2.5e-2 of
// max |k|: the smoothing is not exact there); on a noisy one it removes the noise: the same
// ellipsoid with every vertex moved along its normal by up to a tenth of the mean edge
// (40.9 -> 2.6 degrees, 0.59 -> 0.025).
TEST(SmoothCurvature, KeepsASmoothFieldAndRemovesNoise) {
  const ReferenceMesh clean = reference::ellipsoid(5, Vec3(1, 2, 3), 0.3, 5);
  ReferenceMesh noisy = clean;
  const double e = meanEdgeLength(clean.mesh);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-0.1, 0.1);
  for (std::size_t v = 0; v < noisy.mesh.positions.size(); ++v) noisy.mesh.positions[v] += U(rng) * e * clean.normal[v];
  for (const ReferenceMesh* m : {&clean, static_cast<const ReferenceMesh*>(&noisy)}) {
    const auto mesh = PolySmurf::fromMesh(m->mesh, m == &clean ? "clean" : "noisy");
    const FieldDifference before = difference(mesh->curvature().curvature, clean.curvature, clean.maxAbsCurvature);
    const MeshCurvature s = smoothCurvature(mesh->mesh(), mesh->topology(), mesh->curvature(), 3.0 * e);
    const FieldDifference after = difference(s.curvature, clean.curvature, clean.maxAbsCurvature);
    std::printf("ellipsoid %s: error k %.2e -> %.2e, directions %.2f -> %.2f deg (3 edges)\n",
                m == &clean ? "clean" : "noisy", before.k, after.k, before.degrees, after.degrees);
    if (m == &clean) {
      EXPECT_LT(after.k, 0.04);
      EXPECT_LT(after.degrees, before.degrees + 1.0);
    } else {
      EXPECT_LT(after.k, 0.1 * before.k);
      EXPECT_LT(after.degrees, 0.1 * before.degrees);
    }
  }
}

}  // namespace
}  // namespace smurf
