// Lines of curvature on meshes against closed forms (torus: meridians and parallels;
// cylinder: circles and straight rulings), on the real meshes, and the seed points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <cstdio>
#include <map>

#include "smurf/smurf.h"
#include "support/data_dir.h"

namespace smurf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Every point of a line lies in the plane of the triangle it is reported in.
double worstOffFace(const PolySmurf& s, const CurvatureLine& line) {
  double worst = 0.0;
  for (std::size_t i = 0; i < line.points.size(); ++i) {
    const auto& t = s.mesh().triangles[line.faces[i]];
    worst = std::max(worst, std::fabs(glm::dot(line.points[i] - s.mesh().positions[t[0]], s.faceNormal(line.faces[i]))));
  }
  return worst;
}

// The worst drift off the exact lines through 40 seeds: meridians (u fixed) and parallels
// (v fixed) of the torus R = 2, r = 1, with the paper's step scaled by `scale`.
std::pair<double, double> torusDrift(double scale, double& off) {
  const ReferenceMesh ref = reference::torus(128, 64);
  const auto s = PolySmurf::fromMesh(ref.mesh, ref.name);
  const auto seeds = seedPoints(*s, 40, 1, 5);
  EXPECT_GT(seeds.size(), 30u);
  double worstU = 0.0, worstV = 0.0;
  for (const SurfaceSample& p : seeds) {
    const double u0 = std::atan2(p.position.y, p.position.x);
    const double v0 = std::atan2(p.position.z, std::hypot(p.position.x, p.position.y) - 2.0);
    // Maximum curvature (1 / r): the meridian through the point, most of the way round.
    CurvatureLineOptions o;
    o.stepScale = scale;
    o.maxLength = 0.9 * 2 * kPi;
    const CurvatureLine meridian = traceCurvatureLine(*s, p.face, p.position, Vec3(0, 0, 1), o);
    EXPECT_EQ(meridian.stop, LineStop::Length);
    EXPECT_NEAR(meridian.length, o.maxLength, 1e-9);
    for (const Vec3& x : meridian.points) {
      double du = std::atan2(x.y, x.x) - u0;
      du -= 2 * kPi * std::round(du / (2 * kPi));
      worstU = std::max(worstU, std::fabs(du));
    }
    off = std::max(off, worstOffFace(*s, meridian));
    // Minimum curvature: the parallel (circle of fixed tube angle v).
    o.family = LineFamily::Min;
    o.maxLength = 3.0;
    const CurvatureLine parallel = traceCurvatureLine(*s, p.face, p.position, Vec3(-p.position.y, p.position.x, 0), o);
    EXPECT_EQ(parallel.stop, LineStop::Length);
    for (const Vec3& x : parallel.points) {
      double dv = std::atan2(x.z, std::hypot(x.x, x.y) - 2.0) - v0;
      dv -= 2 * kPi * std::round(dv / (2 * kPi));
      worstV = std::max(worstV, std::fabs(dv));
    }
    off = std::max(off, worstOffFace(*s, parallel));
  }
  return {worstU, worstV};
}

TEST(CurvatureLines, TorusMeridiansAndParallels) {
  double off = 0.0;
  const auto [u1, v1] = torusDrift(1.0, off);
  const auto [u4, v4] = torusDrift(0.25, off);
  std::printf("torus 128x64: meridians drift %.2e rad in u, parallels %.2e rad in v (paper's step); %.2e, %.2e at a "
              "quarter of it; off the faces %.1e\n", u1, v1, u4, v4, off);
  EXPECT_LT(u1, 4e-3);  // measured 2.6e-3: meridians follow the grid's edges
  // Parallels curve in the tangent plane: Euler steps (the paper's integrator) drift
  // outwards by O(step), on top of the discrete direction field's own error. Measured
  // 5.4e-2 rad at the paper's step and 2.5e-2 at a quarter of it (a 2.1-fold cut, not 4:
  // the rest is the field's); the bounds keep both from getting worse.
  EXPECT_LT(v1, 8e-2);
  EXPECT_LT(v4, v1 / 1.8);
  EXPECT_LT(off, 1e-12);  // never off the surface
}

// The turning limit (issue #18 item 2): the parallel over the top of the torus R = 2, r = 1 is
// a horizontal circle of radius 2 lying in its tangent planes, so its heading turns by its
// arc length / 2 radians; with maxTurning 90 degrees a line along it ends after pi (a quarter
// of the circle), on the mesh and through the generic interface alike, and without the
// limit it runs the whole way round.
TEST(CurvatureLines, EndBeforeTurningMoreThanTheLimit) {
  const ReferenceMesh ref = reference::torus(128, 64);
  const auto s = PolySmurf::fromMesh(ref.mesh, ref.name);
  const auto top = s->firstHit(Ray{Vec3(2, 0, 3), Vec3(0, 0, -1)});
  ASSERT_TRUE(top);
  CurvatureLineOptions o;
  o.family = LineFamily::Min;
  o.maxLength = 0.95 * 2 * kPi * 2.0;
  const CurvatureLine free = traceCurvatureLine(*s, top->hit().primitive, top->position(), Vec3(0, 1, 0), o);
  EXPECT_EQ(free.stop, LineStop::Length);
  o.maxTurning = 90.0;
  const CurvatureLine cut = traceCurvatureLine(*s, top->hit().primitive, top->position(), Vec3(0, 1, 0), o);
  EXPECT_EQ(cut.stop, LineStop::Turned);
  EXPECT_NEAR(cut.length, kPi, 0.1);  // within a step of the quarter circle
  const SurfaceCurvatureLine generic = traceCurvatureLine(static_cast<const Smurf&>(*s), *top, Vec3(0, 1, 0), 0.02, o);
  EXPECT_EQ(generic.stop, LineStop::Turned);
  EXPECT_NEAR(generic.length, kPi, 0.05);
  o.maxTurning = 0.0;
  EXPECT_THROW(traceCurvatureLine(*s, top->hit().primitive, top->position(), Vec3(0, 1, 0), o), InvalidArgument);
}

// The exact anisotropy |k1 - k2| / (|k1| + |k2|) = sqrt(H^2 - K) / H of the ellipsoid
// x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 at p brought radially onto it: K = 1 / (a^2 b^2 c^2 g^2),
// H = (a^2 + b^2 + c^2 - |q|^2) / (2 a^2 b^2 c^2 g^(3/2)) with g = x^2/a^4 + y^2/b^4 + z^2/c^4.
double ellipsoidAnisotropy(const Vec3& p, const Vec3& r) {
  const Vec3 q = p / std::sqrt(glm::dot(p / r, p / r));
  const double abc2 = r.x * r.x * r.y * r.y * r.z * r.z;
  const double g = glm::dot(q * q / (r * r), 1.0 / (r * r));
  const double K = 1.0 / (abc2 * g * g), H = (glm::dot(r, r) - glm::dot(q, q)) / (2.0 * abc2 * std::pow(g, 1.5));
  return std::sqrt(std::max(H * H - K, 0.0)) / H;
}

TEST(CurvatureLines, EndWhereTheFieldIsNearlyIsotropic) {
  // An ellipsoid 1 x 1.5 x 2.2 has four umbilics in its xz plane; around them the field is
  // nearly isotropic. Lines of maximum curvature from points all over it, with minAnisotropy
  // 0.1: those that end there end where the exact anisotropy has fallen to 0.1, and nowhere
  // before; without the option none ends so.
  const Vec3 radii(1.0, 1.5, 2.2);
  const auto mesh = PolySmurf::fromMesh(reference::ellipsoid(5, radii).mesh, "ellipsoid");
  const auto exact = AnaSmurf::ellipsoid(radii.x, radii.y, radii.z);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int meshEnded = 0, genericEnded = 0;
  double meshWorstEnd = 0.0, meshWorstBefore = 1.0, genericWorstEnd = 0.0, genericWorstBefore = 1.0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 d = glm::normalize(Vec3(U(rng), U(rng), U(rng)));
    const Ray ray{3.0 * d, -d};
    CurvatureLineOptions o;
    o.maxLength = 6.0;
    o.minAnisotropy = 0.1;
    if (const auto hit = mesh->firstHit(ray)) {
      const CurvatureLine line = traceCurvatureLine(*mesh, hit->hit().primitive, hit->position(), hit->curvature().dir1, o);
      if (line.stop == LineStop::Isotropic && line.points.size() > 1) {
        ++meshEnded;
        meshWorstEnd = std::max(meshWorstEnd, ellipsoidAnisotropy(line.points.back(), radii));
        for (std::size_t k = 0; k + 1 < line.points.size(); ++k) {
          meshWorstBefore = std::min(meshWorstBefore, ellipsoidAnisotropy(line.points[k], radii));
        }
      }
      CurvatureLineOptions off = o;
      off.minAnisotropy = 0.0;
      EXPECT_NE(traceCurvatureLine(*mesh, hit->hit().primitive, hit->position(), hit->curvature().dir1, off).stop,
                LineStop::Isotropic);
    }
    if (const auto hit = exact->firstHit(ray)) {
      const SurfaceCurvatureLine line = traceCurvatureLine(*exact, *hit, hit->curvature().dir1, 0.01, o);
      if (line.stop == LineStop::Isotropic && line.points.size() > 1) {
        ++genericEnded;
        genericWorstEnd = std::max(genericWorstEnd, ellipsoidAnisotropy(line.points.back(), radii));
        for (std::size_t k = 0; k + 1 < line.points.size(); ++k) {
          genericWorstBefore = std::min(genericWorstBefore, ellipsoidAnisotropy(line.points[k], radii));
        }
      }
    }
  }
  std::printf("isotropic ends (minAnisotropy 0.1): mesh %d lines, exact anisotropy at the end <= %.3f, before >= %.3f; "
              "analytic %d lines, at the end <= %.4f, before >= %.4f\n",
              meshEnded, meshWorstEnd, meshWorstBefore, genericEnded, genericWorstEnd, genericWorstBefore);
  EXPECT_GE(meshEnded, 5);  // 10 and 14 of the 300 today
  EXPECT_GE(genericEnded, 5);
  // The analytic surface's curvature is exact: it ends within a step of the threshold (0.1000
  // and 0.1004 today). The mesh's estimated field blended on the faces: 0.099 and 0.102.
  EXPECT_LT(genericWorstEnd, 0.1005);
  EXPECT_GT(genericWorstBefore, 0.099);
  EXPECT_LT(meshWorstEnd, 0.11);
  EXPECT_GT(meshWorstBefore, 0.09);
  CurvatureLineOptions bad;
  bad.minAnisotropy = 1.0;
  const auto hit = mesh->firstHit(Ray{Vec3(3, 0, 0), Vec3(-1, 0, 0)});
  ASSERT_TRUE(hit);
  EXPECT_THROW(traceCurvatureLine(*mesh, hit->hit().primitive, hit->position(), Vec3(0, 1, 0), bad), InvalidArgument);
}

TEST(CurvatureLines, CylinderCirclesAndRulingsEndAtTheBoundary) {
  // An open cylinder of radius 1 around z, 64 x 17 vertices, z in [0, 2], wound outward.
  TriangleMesh m;
  const int nu = 64, nz = 17;
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nu; ++i) m.positions.emplace_back(std::cos(2 * kPi * i / nu), std::sin(2 * kPi * i / nu), 2.0 * j / (nz - 1));
  for (int j = 0; j + 1 < nz; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = j * nu + i, b = j * nu + (i + 1) % nu, c = (j + 1) * nu + (i + 1) % nu, d = (j + 1) * nu + i;
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  const auto s = PolySmurf::fromMesh(m, "cylinder");
  const auto hit = s->firstHit(Ray{Vec3(3, 0.1, 1.0), Vec3(-1, 0, 0)});
  ASSERT_TRUE(hit);
  const Vec3 p = hit->position();
  CurvatureLineOptions o;
  o.maxLength = 0.95 * 2 * kPi;
  const CurvatureLine circle = traceCurvatureLine(*s, hit->hit().primitive, p, Vec3(0, 1, 0), o);
  EXPECT_EQ(circle.stop, LineStop::Length);
  double dz = 0.0;
  for (const Vec3& x : circle.points) dz = std::max(dz, std::fabs(x.z - p.z));
  EXPECT_LT(dz, 1e-3);
  // The rulings (k2 = 0) run straight up to the rim and stop there. The ray meets the cylinder
  // on a row of edges (z = 1), which the faces below and above both hold: a line started in
  // either face (the one below leads out through the edge at once) runs the same way.
  o.family = LineFamily::Min;
  o.maxLength = 5.0;
  std::vector<std::uint32_t> holding{hit->hit().primitive};
  for (int e = 0; e < 3; ++e) {
    const std::uint32_t g = s->topology().across(hit->hit().primitive, e);
    const auto h = g == MeshTopology::kNone ? std::nullopt : s->refineHit(Ray{Vec3(3, 0.1, 1.0), Vec3(-1, 0, 0)}, g);
    if (h && std::min({1.0 - h->u - h->v, h->u, h->v}) >= -1e-12) holding.push_back(g);
  }
  ASSERT_EQ(holding.size(), 2u);
  for (std::uint32_t face : holding) {
    const CurvatureLine up = traceCurvatureLine(*s, face, p, Vec3(0, 0, 1), o);
    EXPECT_EQ(up.stop, LineStop::Boundary) << face;
    EXPECT_NEAR(up.points.back().z, 2.0, 1e-9) << face;
    EXPECT_NEAR(up.length, 2.0 - p.z, 1e-3) << face;
    double angle = 0.0;
    for (const Vec3& x : up.points) angle = std::max(angle, std::fabs(std::atan2(x.y, x.x) - std::atan2(p.y, p.x)));
    EXPECT_LT(angle, 1e-3) << face;
  }
  EXPECT_THROW(traceCurvatureLine(*s, 1u << 30, p, Vec3(0, 0, 1), o), InvalidArgument);
}

TEST(CurvatureLines, RealMeshesNeverLeaveTheSurfaceOrStall) {  // every mesh in the data folder
  SMURF_REQUIRE_DATA("meshes");
  for (const char* name : {"bunny.ply", "elephant.off", "horse.ply", "lucy.ply", "ellipsoid.off"}) {
    const auto s = PolySmurf::load(testing::dataDir() / "meshes" / name);
    const auto seeds = seedPoints(*s, 300, 2, 7);
    std::map<LineStop, int> stops;
    double off = 0.0;
    for (const SurfaceSample& p : seeds) {
      for (LineFamily family : {LineFamily::Max, LineFamily::Min}) {
        CurvatureLineOptions o;
        o.family = family;
        o.maxLength = 0.2 * s->bounds().diagonal();
        const CurvatureLine line = traceCurvatureLine(*s, p.face, p.position, s->faceNormal(p.face) + Vec3(0.3, 0.2, 0.1), o);
        ++stops[line.stop];
        off = std::max(off, worstOffFace(*s, line) / s->bounds().diagonal());
      }
    }
    std::printf("%s: %zu seeds x 2 families: %d length, %d boundary, %d undefined, %d singular, %d stalled, %d step "
                "limit; off faces %.1e\n",
                name, seeds.size(), stops[LineStop::Length], stops[LineStop::Boundary], stops[LineStop::Undefined],
                stops[LineStop::Singular], stops[LineStop::Stalled], stops[LineStop::Steps], off);
    EXPECT_LT(off, 1e-12) << name;
    EXPECT_EQ(stops[LineStop::Steps], 0) << name;  // no line runs on for ever
    // Lines end at singular vertices of the field (Singular: lucy has 2) and where the field
    // points out of the fan of faces at a vertex (Undefined: a spike or fold; horse and lucy
    // have one each); otherwise they go on: handed round a vertex whose direction falls
    // between its faces' planes they leave along the nearest edge. Before that, 2, 3 and 18
    // lines stalled on the bunny, the elephant and the horse.
    EXPECT_EQ(stops[LineStop::Stalled], 0) << name;
    EXPECT_LE(stops[LineStop::Undefined] + stops[LineStop::Singular], 4) << name;
  }
}

TEST(CurvatureLines, AnySurfaceThroughStepFollowsTheExactLines) {
  // The analytic torus R = 1, r = 0.4: exact curvature and Smurf::step, so the meridians and
  // parallels are followed to the step's accuracy.
  const auto torus = AnaSmurf::torus(1.0, 0.4);
  const auto p = torus->firstHit(Ray{Vec3(3, 0.4, 0.2), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  const Vec3 x0 = p->position();
  const double u0 = std::atan2(x0.y, x0.x), v0 = std::atan2(x0.z, std::hypot(x0.x, x0.y) - 1.0);
  CurvatureLineOptions o;
  o.maxLength = 2.0;  // most of the meridian (2 pi 0.4 = 2.51)
  const SurfaceCurvatureLine meridian = traceCurvatureLine(*torus, *p, Vec3(0, 0, 1), 0.02, o);
  EXPECT_EQ(meridian.stop, LineStop::Length);
  EXPECT_NEAR(meridian.length, 2.0, 1e-12);
  double du = 0.0, off = 0.0;
  for (const Vec3& x : meridian.points) {
    du = std::max(du, std::fabs(std::atan2(x.y, x.x) - u0));
    off = std::max(off, std::fabs(std::hypot(std::hypot(x.x, x.y) - 1.0, x.z) - 0.4));
  }
  o.family = LineFamily::Min;
  const SurfaceCurvatureLine parallel = traceCurvatureLine(*torus, *p, Vec3(0, 1, 0), 0.02, o);
  EXPECT_EQ(parallel.stop, LineStop::Length);
  double dv = 0.0;
  for (const Vec3& x : parallel.points) {
    dv = std::max(dv, std::fabs(std::atan2(x.z, std::hypot(x.x, x.y) - 1.0) - v0));
    off = std::max(off, std::fabs(std::hypot(std::hypot(x.x, x.y) - 1.0, x.z) - 0.4));
  }
  std::printf("analytic torus: meridian drift %.2e rad, parallel drift %.2e rad, off the surface %.1e\n", du, dv, off);
  EXPECT_LT(du, 1e-6);
  EXPECT_LT(dv, 1e-6);  // measured 1.3e-7 with the midpoint rule (Euler drifted 1.8e-2)
  EXPECT_LT(off, 1e-9);
  EXPECT_THROW(traceCurvatureLine(*torus, *p, Vec3(0, 0, 1), 0.0, o), InvalidArgument);
  // Line art of the analytic torus: hatching strokes on the surface.
  const auto camera = Camera::framing(torus->bounds(), Vec3(-1, -1.3, -0.9), Vec3(0, 0, 1), 30.0, 300, 220);
  const auto strokes = lineArt(static_cast<const Smurf&>(*torus), camera);
  EXPECT_GT(strokes.size(), 50u);
  double worst = 0.0;
  for (const Stroke& st : strokes) {
    for (const Vec3& x : st.world) worst = std::max(worst, std::fabs(std::hypot(std::hypot(x.x, x.y) - 1.0, x.z) - 0.4));
  }
  EXPECT_LT(worst, 0.01);  // sampled between the polyline's points (chords of short steps)
}

// A line that reaches its length stops there: no last step of a rounding remainder (which
// repeated the last point and drew zero-length strokes), and no more than maxLength.
TEST(CurvatureLines, StopAtTheirLengthWithoutRepeatingAPoint) {
  const ReferenceMesh ref = reference::icosphere(4);
  const auto s = PolySmurf::fromMesh(ref.mesh, ref.name);
  const auto seeds = seedPoints(*s, 1500, 4, 7);
  std::size_t lines = 0, atLength = 0;
  double shortest = 1.0, longest = 0.0;
  for (double maxLength : {0.0123, 0.031, 0.047, 0.1}) {
    for (const SurfaceSample& p : seeds) {
      const Curvature& k = s->curvature().curvature[s->mesh().triangles[p.face][0]];
      for (LineFamily family : {LineFamily::Max, LineFamily::Min}) {
        CurvatureLineOptions o;
        o.family = family;
        o.maxLength = maxLength;
        const Vec3 heading = family == LineFamily::Max ? k.dir1 : k.dir2;
        for (const Vec3& h : {heading, -heading}) {
          const CurvatureLine line = traceCurvatureLine(*s, p.face, p.position, h, o);
          ++lines;
          atLength += line.stop == LineStop::Length;
          for (std::size_t i = 1; i < line.points.size(); ++i) {
            shortest = std::min(shortest, glm::length(line.points[i] - line.points[i - 1]) / maxLength);
          }
          longest = std::max(longest, line.length / maxLength);
        }
      }
    }
  }
  EXPECT_GT(atLength, lines * 9 / 10);
  EXPECT_GT(shortest, 1e-9) << "of maxLength: a step repeats a point";
  EXPECT_LE(longest, 1.0 + 1e-12);
}

TEST(SeedPoints, RespectCountCapAndSeed) {
  const ReferenceMesh ref = reference::icosphere(3);  // 1280 faces
  const auto s = PolySmurf::fromMesh(ref.mesh, ref.name);
  const auto a = seedPoints(*s, 5000, 10, 3);
  EXPECT_NEAR(double(a.size()), 5000.0, 150.0);  // stochastic rounding of ~3.9 per face
  const auto b = seedPoints(*s, 5000, 10, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].position, b[i].position);
  EXPECT_NE(seedPoints(*s, 5000, 10, 4)[0].position, a[0].position);
  // The cap binds: at most 2 per face however many are asked for.
  const auto capped = seedPoints(*s, 100000, 2, 3);
  std::map<std::uint32_t, int> perFace;
  for (const auto& p : capped) ++perFace[p.face];
  for (const auto& [f, n] : perFace) EXPECT_LE(n, 2);
  EXPECT_EQ(capped.size(), 2u * 1280u);
  // Inside their faces.
  for (const auto& p : a) {
    const auto& t = s->mesh().triangles[p.face];
    EXPECT_LT(std::fabs(glm::dot(p.position - s->mesh().positions[t[0]], s->faceNormal(p.face))), 1e-14);
  }
  EXPECT_THROW(seedPoints(*s, 10, 0), InvalidArgument);
}

}  // namespace
}  // namespace smurf
