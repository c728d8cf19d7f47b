// Stream surfaces and StreamSmurf against closed forms: the helicoid of a screw flow, the
// linear saddle flow, and a tear at a critical point on the seed's way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "smurf/smurf.h"
#include "support/sampled_flows.h"

namespace smurf {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLead = 0.2;  // screw flow v = (-y, x, kLead)

std::shared_ptr<VectVolData> screwField() {
  return VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(kLead)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 3)}, "screw");
}
// The helicoid swept by the radial seed line from (0.5, 0, 0) to (1.5, 0, 0).
Vec3 helicoid(double s, double t) {
  const double r = 0.5 + s;
  return Vec3(r * std::cos(t), r * std::sin(t), kLead * t);
}
Vec3 helicoidNormal(double s, double t) {  // v x dx/ds
  const Vec3 v(-(0.5 + s) * std::sin(t), (0.5 + s) * std::cos(t), kLead), xs(std::cos(t), std::sin(t), 0.0);
  return glm::normalize(glm::cross(v, xs));
}

// v = (x, -y, 0.3): neighbours separate like e^t along x; |x| > 3 leaves the domain.
std::shared_ptr<VectVolData> saddleField() {
  return VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{p.x, -p.y, T(0.3)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 2)}, "saddle");
}

// The StreamSmurf of that helicoid over one turn, from 16 seeds.
std::shared_ptr<StreamSmurf> helicoidSmurf(bool refineHits = true) {
  StreamSmurfOptions o;
  o.surface.maxTime = 2 * kPi;
  o.surface.seeds = 16;
  o.refineHits = refineHits;
  return StreamSmurf::create(screwField(), SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1.5, 0, 0)), o);
}

// Edges used once (boundary) and more than twice (non-manifold) of a mesh.
std::pair<int, int> edgeUse(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> use;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++use[std::minmax(t[k], t[(k + 1) % 3])];
  }
  int once = 0, more = 0;
  for (const auto& [e, n] : use) {
    once += n == 1;
    more += n > 2;
  }
  return {once, more};
}

TEST(StreamSurface, HelicoidIsAccurateAndWatertight) {
  const auto field = screwField();
  StreamSurfaceOptions o;
  o.maxTime = 2 * kPi;
  o.timeStep = 2 * kPi / 100;  // 100 fixed time lines (the default adapts them to the speed)
  o.seeds = 16;
  const StreamSurface s = buildStreamSurface(*field, SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1.5, 0, 0)), o);
  // A rigid screw motion: neighbours keep their distance, nothing is inserted or removed.
  EXPECT_EQ(s.inserted, 0u);
  EXPECT_EQ(s.removed, 0u);
  EXPECT_EQ(s.tears, 0u);
  EXPECT_EQ(s.stopped, 0u);
  EXPECT_EQ(s.mesh.positions.size(), 16u * 101u);
  EXPECT_EQ(s.mesh.triangles.size(), 2u * 15u * 100u);
  double worst = 0.0;
  for (std::size_t i = 0; i < s.mesh.positions.size(); ++i) {
    worst = std::max(worst, glm::length(s.mesh.positions[i] - helicoid(s.s[i], s.t[i])));
  }
  std::printf("helicoid: %zu triangles, max vertex error %.2e\n", s.mesh.triangles.size(), worst);
  EXPECT_LT(worst, 1e-8);  // Dormand-Prince at 1e-10 of the domain diagonal per step
  // Watertight: one boundary loop (the strip's rim), no edge used more than twice, and the
  // faces wound as v x dx/ds.
  const auto [once, more] = edgeUse(s.mesh);
  EXPECT_EQ(more, 0);
  EXPECT_EQ(once, 2 * 15 + 2 * 100);
  for (const auto& t : s.mesh.triangles) {
    const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
    const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
    const double sc = (s.s[t[0]] + s.s[t[1]] + s.s[t[2]]) / 3, tc = (s.t[t[0]] + s.t[t[1]] + s.t[t[2]]) / 3;
    EXPECT_GT(glm::dot(n, helicoidNormal(sc, tc)), 0.99);
  }
}

TEST(StreamSurface, SaddleFlowInsertsStreamlinesAndLosesThoseThatLeave) {
  const auto field = saddleField();
  StreamSurfaceOptions o;
  o.maxTime = 2.0;
  o.seeds = 9;
  const SeedCurve seed = SeedCurve::line(Vec3(-1, 1, 0), Vec3(1, 1, 0));
  const StreamSurface s = buildStreamSurface(*field, seed, o);
  EXPECT_GT(s.inserted, 10u);
  EXPECT_GT(s.stopped, 0u);
  EXPECT_EQ(s.tears, 0u);
  double worst = 0.0;
  for (std::size_t i = 0; i < s.mesh.positions.size(); ++i) {
    const Vec3 x0 = seed.at(s.s[i]);
    const Vec3 exact(x0.x * std::exp(s.t[i]), x0.y * std::exp(-s.t[i]), 0.3 * s.t[i]);
    worst = std::max(worst, glm::length(s.mesh.positions[i] - exact));
  }
  std::printf("saddle: %zu triangles, %zu inserted, %zu stopped, max vertex error %.2e\n", s.mesh.triangles.size(),
              s.inserted, s.stopped, worst);
  EXPECT_LT(worst, 1e-8);
  const auto [once, more] = edgeUse(s.mesh);
  EXPECT_EQ(more, 0);
  // Along every time line the neighbours stay within maxEdge (1.5 x the seed spacing 0.25).
  // (Vertices where a streamline left the domain, at |x| = 3, carry their own exit times.)
  std::map<double, std::vector<std::pair<double, Vec3>>> lines;
  for (std::size_t i = 0; i < s.mesh.positions.size(); ++i) {
    if (std::fabs(s.mesh.positions[i].x) < 3.0 - 1e-9) lines[s.t[i]].emplace_back(s.s[i], s.mesh.positions[i]);
  }
  double longest = 0.0;
  for (auto& [t, pts] : lines) {
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) longest = std::max(longest, glm::length(pts[k + 1].second - pts[k].second));
  }
  EXPECT_LE(longest, 1.5 * 0.25 + 1e-12);
}

// Issue #19 item 8: a particle whose step ended outside the domain was dropped with its whole
// step, so the surface stopped up to a front step short of the boundary (coverage 0.97 of the
// exact surface inside the domain, every uncovered point late in its streamline's time). Now
// the front keeps the exit point: rays along the exact normal through points of the exact
// saddle surface inside the domain all meet the stream surface there.
TEST(StreamSurface, SaddleSurfaceReachesTheDomainBoundary) {
  const auto field = saddleField();
  StreamSmurfOptions o;
  o.surface.maxTime = 2.0;
  o.surface.seeds = 9;
  const auto sm = StreamSmurf::create(field, SeedCurve::line(Vec3(-1, 1, 0), Vec3(1, 1, 0)), o);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int inside = 0, covered = 0, nearBoundary = 0;
  double worst = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const double s = U(rng), t = 2.0 * U(rng), x0 = -1.0 + 2.0 * s;
    const Vec3 p(x0 * std::exp(t), std::exp(-t), 0.3 * t);
    if (std::fabs(p.x) > 3.0 - 1e-3) continue;  // outside (or within a hair of) the domain
    ++inside;
    nearBoundary += std::fabs(p.x) > 2.5;
    const Vec3 xs(2.0 * std::exp(t), 0.0, 0.0), v(p.x, -p.y, 0.3);
    const Vec3 n = glm::normalize(glm::cross(v, xs));
    const auto hit = sm->firstHit(Ray{p + 0.05 * n, -n, 0.0, 0.1});
    if (!hit) {
      ADD_FAILURE() << "no hit at s " << s << " t " << t << " (x " << p.x << ")";
      continue;
    }
    ++covered;
    worst = std::max(worst, glm::length(hit->position() - p));
  }
  std::printf("saddle coverage %d of %d exact points (%d with |x| > 2.5), worst distance %.2e\n", covered, inside,
              nearBoundary, worst);
  EXPECT_GT(nearBoundary, 100);
  EXPECT_EQ(covered, inside);
  EXPECT_LT(worst, 1e-8);
}

TEST(StreamSurface, InsertsWhereTheFrontBends) {
  // v = (4 y^2, 0, 1): the seed segment x = 0, y in [0, 1] turns into the parabola x = 4 y^2 t
  // whose bends need streamlines although its links hardly stretch (maxEdge is out of play).
  const auto field = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{4.0 * p.y * p.y, T(0.0), T(1.0)};
  }, Bounds{Vec3(-1, -1, -1), Vec3(10, 2, 3)}, "shear");
  StreamSurfaceOptions o;
  o.maxTime = 1.0;
  o.seeds = 6;
  o.maxEdge = 100.0;
  o.minEdge = 0.01;
  o.timeStep = 0.1;
  o.maxAngle = 5.0;  // the parabola's bends between the 6 seeds reach 16 degrees at t = 1
  const SeedCurve seed = SeedCurve::line(Vec3(0, 0, 0), Vec3(0, 1, 0));
  const StreamSurface bent = buildStreamSurface(*field, seed, o);
  EXPECT_GT(bent.inserted, 5u);
  // The last time line: every bend below the limit (or its links too short to split).
  std::vector<std::pair<double, Vec3>> last;
  for (std::size_t i = 0; i < bent.mesh.positions.size(); ++i) {
    if (bent.t[i] == 1.0) last.emplace_back(bent.s[i], bent.mesh.positions[i]);
  }
  std::sort(last.begin(), last.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 1; k + 1 < last.size(); ++k) {
    const Vec3 a = last[k].second - last[k - 1].second, b = last[k + 1].second - last[k].second;
    const double angle = std::acos(std::clamp(glm::dot(a, b) / (glm::length(a) * glm::length(b)), -1.0, 1.0)) * 180 / kPi;
    if (glm::length(a) > 0.02 && glm::length(b) > 0.02) {
      EXPECT_LE(angle, 5.0 + 1e-9) << k;
    }
  }
  o.maxAngle = 180.0;  // off: the distance criterion alone
  EXPECT_EQ(buildStreamSurface(*field, seed, o).inserted, 0u);
}

TEST(StreamSurface, TearsAtACriticalPoint) {
  // v = (x, -y, 0) has a saddle point at the origin; the seed line y = 1 crosses its stable
  // manifold at s = 0.5. Streamlines near it slow down below minSpeed and stop: the surface
  // parts there, and no later triangle spans s = 0.5.
  const auto field = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{p.x, -p.y, T(0.0)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 1)}, "stagnation");
  StreamSurfaceOptions o;
  o.maxTime = 4.0;
  o.seeds = 17;
  o.integration.minSpeed = 0.1;
  const StreamSurface s = buildStreamSurface(*field, SeedCurve::line(Vec3(-1, 1, 0), Vec3(1, 1, 0)), o);
  std::printf("stagnation: %zu triangles, %zu inserted, %zu tears, %zu stopped\n", s.mesh.triangles.size(), s.inserted,
              s.tears, s.stopped);
  EXPECT_GT(s.tears, 0u);
  EXPECT_GT(s.stopped, 0u);
  int late = 0;
  for (const auto& t : s.mesh.triangles) {
    const double tmin = std::min({s.t[t[0]], s.t[t[1]], s.t[t[2]]});
    const double slo = std::min({s.s[t[0]], s.s[t[1]], s.s[t[2]]}), shi = std::max({s.s[t[0]], s.s[t[1]], s.s[t[2]]});
    if (tmin > 2.5) {
      ++late;
      EXPECT_FALSE(slo < 0.5 && shi > 0.5) << "a late triangle spans the separatrix";
    }
  }
  EXPECT_GT(late, 0);  // the two halves go on
  EXPECT_EQ(edgeUse(s.mesh).second, 0);
}

TEST(StreamSmurf, LazyBackStreamSurfaceHitsAgreeWithTheMesh) {
  const auto s = helicoidSmurf();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int agreed = 0, both = 0;
  for (int i = 0; i < 20; ++i) {
    // Slanted rays through the helicoid's region: several sheets, the first one counts.
    const Vec3 target(0.8 * U(rng), 0.8 * U(rng), 0.6 + 0.5 * U(rng));
    const Vec3 o3 = target + Vec3(2.5 * U(rng), 2.5 * U(rng), 3.0);
    const Ray ray{o3, glm::normalize(target - o3)};
    const auto mesh = s->firstHit(ray);
    const auto lazy = s->lazyFirstHit(ray, 400);
    ASSERT_EQ(bool(mesh), bool(lazy)) << "ray " << i;
    if (!mesh) continue;
    ++both;
    agreed += std::fabs(mesh->hit().t - lazy->hit().t) < 1e-8;
    const auto [ls, lt] = s->parameters(*lazy);
    EXPECT_LT(glm::length(lazy->position() - helicoid(ls, lt)), 1e-8);
  }
  EXPECT_GT(both, 5);
  EXPECT_EQ(agreed, both);
  EXPECT_THROW(s->lazyFirstHit(Ray{Vec3(0, 0, 5), Vec3(0, 0, -1)}, 1), InvalidArgument);
}

TEST(StreamSurface, BadInput) {
  const auto field = screwField();
  StreamSurfaceOptions o;
  o.maxTime = 0.0;
  EXPECT_THROW(buildStreamSurface(*field, SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1, 0, 0)), o), InvalidArgument);
  o.maxTime = 1.0;
  EXPECT_THROW(buildStreamSurface(*field, SeedCurve::line(Vec3(10, 0, 0), Vec3(11, 0, 0)), o), InvalidArgument);
  EXPECT_THROW(SeedCurve::polyline({Vec3(0.0)}), InvalidArgument);
  const SeedCurve poly = SeedCurve::polyline({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 3, 0)});
  EXPECT_EQ(poly.at(0.25), Vec3(1, 0, 0));  // arc length: 1 of 4
  EXPECT_EQ(poly.at(1.0), Vec3(1, 3, 0));
}

TEST(StreamSmurf, RefinedHitsLieOnTheTrueSurface) {
  const auto refined = helicoidSmurf(), coarse = helicoidSmurf(false);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(0.02, 0.98);
  double worstRefined = 0.0, worstCoarse = 0.0, worstNormal = 0.0, worstParam = 0.0;
  int hits = 0;
  for (int i = 0; i < 200; ++i) {
    // A ray along the exact normal through a point of the exact surface: it meets the
    // surface exactly there (the helicoid's sheets are 2 pi kLead = 1.26 apart in z).
    const double s = U(rng), t = U(rng) * 2 * kPi;
    const Vec3 p = helicoid(s, t), n = helicoidNormal(s, t);
    const Ray ray{p + 0.1 * n, -n, 0.0, 0.2};
    const auto a = refined->firstHit(ray);
    const auto b = coarse->firstHit(ray);
    ASSERT_TRUE(a && b) << "no hit at s " << s << " t " << t << ": a hole";
    ++hits;
    worstRefined = std::max(worstRefined, glm::length(a->position() - p));
    worstCoarse = std::max(worstCoarse, glm::length(b->position() - p));
    worstNormal = std::max(worstNormal, glm::length(a->normal() - n));
    const auto [ps, pt] = refined->parameters(*a);
    worstParam = std::max({worstParam, std::fabs(ps - s), std::fabs(pt - t)});
  }
  std::printf("StreamSmurf: %d hits, refined position error %.2e (mesh %.2e), normal %.2e, (s,t) %.2e\n", hits,
              worstRefined, worstCoarse, worstNormal, worstParam);
  EXPECT_LT(worstRefined, 1e-8);
  EXPECT_LT(worstNormal, 1e-8);  // v x dx/ds, dx/ds from the flow map's derivative
  EXPECT_LT(worstParam, 1e-8);
  EXPECT_GT(worstCoarse, 10 * worstRefined);  // the refinement does something
  // Refined queries spend their time in the flow, not in Embree: their mesh is built fast
  // (docs/benchmarks.md, "What StreamSmurf::create costs"); the mesh's own hits keep the
  // standard BVH.
  EXPECT_EQ(refined->mesh().options().bvhQuality, BvhQuality::Low);
  EXPECT_EQ(coarse->mesh().options().bvhQuality, BvhQuality::Medium);
  EXPECT_LT(worstCoarse, 0.01);
  // Curvature from the mesh estimator: the helicoid is minimal (k1 = -k2).
  const auto q = refined->firstHit(Ray{helicoid(0.5, 3.0) + 0.1 * helicoidNormal(0.5, 3.0), -helicoidNormal(0.5, 3.0), 0.0, 0.2});
  ASSERT_TRUE(q);
  const Curvature k = q->curvature();
  EXPECT_NEAR(k.k1 + k.k2, 0.0, 0.02 * k.k1);
  // Exact: |K| = c^2 / (r^2 + c^2)^2 at radius r = 1.
  EXPECT_NEAR(-k.k1 * k.k2, kLead * kLead / std::pow(1.0 + kLead * kLead, 2), 0.02);
  // Along the flow: the helix through the point, arc length sqrt(r^2 + c^2) per unit time.
  const auto [qs, qt] = refined->parameters(*q);
  const auto along = refined->stepAlongFlow(*q, 0.3);
  ASSERT_TRUE(along);
  const auto [as, at] = refined->parameters(*along);
  EXPECT_NEAR(as, qs, 1e-12);
  EXPECT_NEAR(at - qt, 0.3 / std::sqrt(1.0 + kLead * kLead), 1e-6);  // r = 1 at s = 0.5
  EXPECT_LT(glm::length(along->position() - helicoid(as, at)), 1e-8);
  EXPECT_GT(glm::dot(along->normal(), helicoidNormal(as, at)), 1.0 - 1e-9);
  EXPECT_FALSE(refined->stepAlongFlow(*q, 100.0));  // past the end time
  // Along the time line: the radial segment, so s moves by the distance itself.
  const auto across = refined->stepAlongTimeLine(*q, -0.25);
  ASSERT_TRUE(across);
  const auto [cs, ct] = refined->parameters(*across);
  EXPECT_NEAR(ct, qt, 1e-12);
  EXPECT_NEAR(cs, qs - 0.25, 1e-9);
  EXPECT_LT(glm::length(across->position() - helicoid(cs, ct)), 1e-8);
  EXPECT_FALSE(refined->stepAlongTimeLine(*q, 0.7));  // beyond the seed curve's end
  // A step stays on the surface.
  const auto st = refined->step(*q, Vec3(0, 0, 1), 0.2);
  ASSERT_TRUE(st);
  const auto [ss, tt] = refined->parameters(*st);
  EXPECT_LT(glm::length(st->position() - helicoid(ss, tt)), 2e-3);  // the mesh's chord error
}

// The normal v x dx/ds takes dx/ds from the flow map's derivative. On a curved seed in the screw
// flow, x(s, t) = Rz(t) seed(s) + (0, 0, kLead t), exact normals everywhere, the seed curve's
// ends included (a one-sided difference of streamlines there was 5.7e-6 off, a one-sided
// difference of the seed curve as much). On a sampled field, against the derivative integrated
// at 1e-13: 6.7e-10 at worst, now that steps end at the cells' faces (2.3e-4 with steps across
// them; central differences of streamlines were 2.7e-2 off). The bound leaves 15x room.
TEST(StreamSmurf, NormalsFromTheFlowMapsDerivative) {
  SeedCurve arc;
  arc.at = [](double s) { return Vec3(1.0 + 0.5 * s, 0.2 * std::sin(2.0 * s), 0.3 * s * s); };
  StreamSmurfOptions o;
  o.surface.maxTime = 5.0;
  o.surface.seeds = 16;
  const auto curved = StreamSmurf::create(screwField(), arc, o);
  double worst = 0.0;
  for (double s : {0.0, 1e-6, 0.3, 1.0 - 1e-6, 1.0}) {
    for (double t : {0.0, 0.5, 2.0, 5.0}) {
      const auto p = curved->pointAtParameters(s, t);
      ASSERT_TRUE(p) << "no point at s " << s << " t " << t;
      const Vec3 x = p->position(), v(-x.y, x.x, kLead);
      const Vec3 seed1(0.5, 0.4 * std::cos(2.0 * s), 0.6 * s);  // seed'(s), turned by Rz(t)
      const Vec3 xs(std::cos(t) * seed1.x - std::sin(t) * seed1.y, std::sin(t) * seed1.x + std::cos(t) * seed1.y, seed1.z);
      worst = std::max(worst, glm::length(glm::cross(p->normal(), glm::normalize(glm::cross(v, xs)))));
    }
  }
  EXPECT_LT(worst, 1e-8) << "curved seed: the normals' worst sine " << worst;

  // (-y + 0.1 x z, x, 0.2 + 0.05 y^2) on 33^3 samples: trilinear, its Jacobian jumps between
  // cells.
  const auto field = testing::curlField();
  const Vec3 a(0.4, 0.0, -1.5), b(1.4, 0.0, -1.5);
  o.surface.maxTime = 4.0;
  const auto sampled = StreamSmurf::create(field, SeedCurve::line(a, b), o);
  IntegrationOptions fine;
  fine.tolerance = 1e-13;
  std::vector<double> sines;
  for (const SmurfPoint& p : sampled->parameterGrid(100)) {
    const auto [s, t] = sampled->parameters(p);
    const FlowEndDerivative e = advectWithDerivative(*field, a + s * (b - a), b - a, t, fine);
    ASSERT_EQ(e.end.stop, StopReason::Time);
    const Vec3 n = glm::normalize(glm::cross(*field->value(p.position()), e.derivative));
    sines.push_back(glm::length(glm::cross(p.normal(), n)));
  }
  ASSERT_GT(sines.size(), 80u);
  std::sort(sines.begin(), sines.end());
  std::printf("sampled field: %zu normals, sine of the error: median %.2e, max %.2e\n", sines.size(),
              sines[sines.size() / 2], sines.back());
  EXPECT_LT(sines.back(), 1e-8);
}

// The crossings of a ray with the exact helicoid patch (s in [0, 1], t in [0, 2 pi]) over its
// interval: sign changes of the angle between the point's azimuth and z / kLead, bisected.
std::vector<double> exactHelicoidCrossings(const Ray& ray) {
  auto phi = [&](double l) {
    const Vec3 x = ray.at(l);
    return std::remainder(std::atan2(x.y, x.x) - x.z / kLead, 2 * kPi);
  };
  auto onPatch = [&](double l) {
    const Vec3 x = ray.at(l);
    const double r = std::hypot(x.x, x.y), t = x.z / kLead;
    return r > 0.5 && r < 1.5 && t > 0.0 && t < 2 * kPi;
  };
  std::vector<double> out;
  const int n = 99999;  // odd: the crossing at the interval's middle is not a sample
  double pl = ray.tMin, pv = phi(pl);
  for (int i = 1; i <= n; ++i) {
    const double l = ray.tMin + (ray.tMax - ray.tMin) * i / n, v = phi(l);
    if (pv * v < 0.0 && std::fabs(pv - v) < 1.0) {  // not the jump of the azimuth by 2 pi
      double a = pl, b = l;
      for (int k = 0; k < 80; ++k) (phi(a) * phi(0.5 * (a + b)) <= 0.0 ? b : a) = 0.5 * (a + b);
      if (onPatch(0.5 * (a + b))) out.push_back(0.5 * (a + b));
    }
    pl = l;
    pv = v;
  }
  return out;
}

// Issue #19 item 7: rays within 0.2-1 degree of the tangent plane through exact surface
// points. Before, Newton's method left the (s, t) range on some of them and the mesh hit came
// back unrefined (6 hits up to 1.3e-3 off the surface, nothing saying so), and 20 true
// crossings of 675 were missed. Now every hit lies on the true surface and is a true crossing, and the
// search along the ray finds all but a few of the crossings a grazing ray has (the others lie
// where the mesh has no hit near them: 11 of 675 on these rays).
TEST(StreamSmurf, GrazingRaysGetRefinedHitsOnly) {
  const auto sm = helicoidSmurf();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.05, 0.95);
  int hits = 0, crossings = 0, off = 0, spurious = 0, missed = 0;
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {
    const double s = U(rng), t = (0.1 + 0.8 * U(rng)) * 2 * kPi;
    const Vec3 p = helicoid(s, t), n = helicoidNormal(s, t);
    const Vec3 xs(std::cos(t), std::sin(t), 0.0), v = glm::normalize(glm::cross(n, xs));
    const double a = std::uniform_real_distribution<double>(0.0, 2 * kPi)(rng);
    const double alpha = std::uniform_real_distribution<double>(0.2, 1.0)(rng) * kPi / 180;
    const Vec3 d = glm::normalize(std::cos(alpha) * (std::cos(a) * xs + std::sin(a) * v) - std::sin(alpha) * n);
    const Ray ray{p - 0.3 * d, d, 0.0, 0.6};
    const HitList list = sm->hitList(ray);
    const std::vector<double> exact = exactHelicoidCrossings(ray);
    crossings += int(exact.size());
    // The first hit is the hit list's first (its own search, with the same near misses), to
    // the 1e-6 that the crossings are matched with below: 0.2 degrees from the tangent plane a
    // crossing's place along the ray is 300 times less certain than its distance to the surface.
    const auto first = sm->firstHit(ray);
    ASSERT_EQ(bool(first), !list.empty()) << "ray " << i;
    if (first) {
      EXPECT_NEAR(first->hit().t, list[0].t, 1e-6) << "ray " << i;
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      ++hits;
      const SmurfPoint q = sm->point(list, k);
      const auto [hs, ht] = sm->parameters(q);
      const double e = glm::length(q.position() - helicoid(hs, ht));
      worst = std::max(worst, e);
      off += e > 1e-8;
      EXPECT_TRUE(sm->isRefined(q));
      spurious += std::none_of(exact.begin(), exact.end(), [&](double l) { return std::fabs(l - list[k].t) < 1e-6; });
    }
    for (double l : exact) {
      bool found = false;
      for (std::size_t k = 0; k < list.size(); ++k) found = found || std::fabs(l - list[k].t) < 1e-6;
      missed += !found;
    }
  }
  std::printf("grazing rays: %d hits of %d true crossings, %d off the surface (worst %.2e), %d not true, %d missed\n",
              hits, crossings, off, worst, spurious, missed);
  EXPECT_EQ(off, 0);
  EXPECT_EQ(spurious, 0);
  // Every true crossing is found: 20 were missed with Newton's method from the mesh hits alone;
  // 11 with the search along the ray around hits that Newton could not place; 9 with the shell
  // (rays that meet no face); 0 with a dip search between samples of one sign (two crossings
  // closer than the samples), a refined grazing hit searched around, and the surface's edge
  // bisected (six other seeds of this generator: 0 of 4063 missed).
  EXPECT_EQ(missed, 0);
}

}  // namespace
}  // namespace smurf
