// Rays with extreme numbers on every surface family (issue #19, item 1): far origins, direction
// scales from 1e-300 to 1e300 (a denormal one included), open and far-behind starts. Each gives
// the answers of the same ray with ordinary numbers (hits, normals, curvature) and those answers
// match the surface's closed form, or a clear InvalidArgument where double precision cannot
// place the ray near the surface at all; never a wrong answer, a NaN or an abort.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "smurf/smurf.h"

namespace smurf {
namespace {

constexpr double kLead = 0.2;  // screw flow v = (-y, x, kLead): its stream surfaces are helicoids

// What the closed form says at a surface point: the largest of its distance from the surface and
// its normal's error (the exact normal up to sign where the family's side is its own), and the
// exact principal curvatures there when the family's estimate should match them to rounding.
struct Exact {
  double error = 0.0;
  bool hasCurvature = false;
  double k1 = 0.0, k2 = 0.0;
};
using ClosedForm = std::function<Exact(const SmurfPoint&)>;

// `side`: +1 for the outward normal, -1 for an iso-surface whose inside holds the higher values.
Exact sphereAt(const SmurfPoint& p, bool curvature, double side = 1.0) {
  const Vec3 x = p.position();
  return {std::max(std::fabs(glm::length(x) - 1.0), glm::length(p.normal() - side * glm::normalize(x))), curvature, 1.0, 1.0};
}

Exact torusAt(const SmurfPoint& p, double R, double r) {
  const Vec3 x = p.position();
  const double rho = std::hypot(x.x, x.y);
  const Vec3 centre = R * Vec3(x.x / rho, x.y / rho, 0.0);
  const double cosV = (rho - R) / r;
  const double ring = cosV / (R + r * cosV);  // the curvature around the z axis
  return {std::max(std::fabs(glm::length(x - centre) - r), glm::length(p.normal() - (x - centre) / r)), true,
          std::max(1.0 / r, ring), std::min(1.0 / r, ring)};
}

Exact helicoidAt(const SmurfPoint& p) {
  const Vec3 x = p.position();
  const double r = std::hypot(x.x, x.y), theta = x.z / kLead;
  const Vec3 on(r * std::cos(theta), r * std::sin(theta), x.z);
  const Vec3 v(-r * std::sin(theta), r * std::cos(theta), kLead), radial(std::cos(theta), std::sin(theta), 0.0);
  const Vec3 n = glm::normalize(glm::cross(v, radial));
  const double normalError = std::min(glm::length(p.normal() - n), glm::length(p.normal() + n));
  return {std::max(glm::length(x - on), normalError)};
}

struct Case {
  std::string name;
  std::shared_ptr<const Smurf> surface;
  Ray base;         // a ray with ordinary numbers that meets the surface
  ClosedForm exact;
  double tolerance; // of the closed form at the base ray's hits (the family's own accuracy)
};

std::shared_ptr<const Smurf> isoSphere() {
  Grid g;
  g.size = {17, 17, 17};
  g.spacing = Vec3(0.25);
  g.origin = Vec3(-2.0);
  std::vector<float> v(g.sampleCount());
  for (int k = 0; k < 17; ++k)
    for (int j = 0; j < 17; ++j)
      for (int i = 0; i < 17; ++i) {
        const Vec3 x = g.toWorld(Vec3(i, j, k));
        v[g.index(i, j, k)] = float(glm::dot(x, x));
      }
  IsoOptions o;
  o.kernel = Kernel::CatmullRom;
  return IsoSmurf::create(std::make_shared<SampledScalVolData>(g, std::move(v), "r2"), 1.0, o);
}

std::shared_ptr<const Smurf> helicoid() {
  const auto screw = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(kLead)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 3)}, "screw");
  StreamSmurfOptions o;
  o.surface.maxTime = 6.283185307179586;
  o.surface.seeds = 16;
  return StreamSmurf::create(screw, SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1.5, 0, 0)), o);
}

std::vector<Case> cases() {
  // Directions with few mantissa bits, so that scaling them by powers of two down to the
  // denormals keeps them exact (the line stays the same).
  const Vec3 across(1.0, 0.03125, 0.015625);
  const Vec3 up(0.03125, 0.015625, 1.0);
  const auto sphereExact = [](const SmurfPoint& p) { return sphereAt(p, true); };
  std::vector<Case> c;
  c.push_back({"implicit sphere", AnaSmurf::sphere(Vec3(0.0), 1.0), Ray{Vec3(-3, 0.1, 0.05), across}, sphereExact, 1e-12});
  c.push_back({"implicit torus", AnaSmurf::torus(1.0, 0.4), Ray{Vec3(-3, 0.1, 0.05), across},
               [](const SmurfPoint& p) { return torusAt(p, 1.0, 0.4); }, 1e-9});
  c.push_back({"tangle cube", AnaSmurf::tangleCube(), Ray{Vec3(-4, 1.6, 0.05), across},
               [](const SmurfPoint& p) {
                 const Vec3 x = p.position();
                 auto f = [](double a) { return a * a * a * a - 5 * a * a; };
                 auto df = [](double a) { return 4 * a * a * a - 10 * a; };
                 const Vec3 g(df(x.x), df(x.y), df(x.z));
                 return Exact{std::max(std::fabs(f(x.x) + f(x.y) + f(x.z) + 11.8) / glm::length(g),
                                       glm::length(p.normal() - glm::normalize(g)))};
               }, 1e-9});
  c.push_back({"parametric sphere", AnaSmurf::parametricSphere(Vec3(0.0), 1.0), Ray{Vec3(-3, 0.1, 0.05), across}, sphereExact, 1e-9});
  c.push_back({"parametric torus", AnaSmurf::parametricTorus(1.0, 0.4), Ray{Vec3(-3, 0.1, 0.05), across},
               [](const SmurfPoint& p) { return torusAt(p, 1.0, 0.4); }, 1e-8});
  // Catmull-Rom reproduces the sampled quadratic up to the float samples' rounding.
  c.push_back({"iso-surface", isoSphere(), Ray{Vec3(-3, 0.1, 0.05), across},
               [](const SmurfPoint& p) { return sphereAt(p, false, -1.0); }, 1e-5});
  // The mesh: its hits lie on its faces (checked against the base ray's faces below); its
  // normals are Phong normals, within 5e-3 of the sphere's at level 4.
  c.push_back({"mesh", PolySmurf::fromMesh(reference::icosphere(4).mesh, "icosphere"),
               Ray{Vec3(-3, 0.1, 0.05), across}, [](const SmurfPoint& p) { return sphereAt(p, false); }, 5e-3});
  c.push_back({"stream surface", helicoid(), Ray{Vec3(-1, 0.05, -1), up}, helicoidAt, 1e-6});
  c.push_back({"set", SmurfSet::create({{AnaSmurf::sphere(Vec3(0.0), 1.0), "sphere"},
                                         {AnaSmurf::sphere(Vec3(3, 0, 0), 1.0), "other"}}),
               Ray{Vec3(-3, 0.1, 0.05), across}, [](const SmurfPoint& p) {
                 const Vec3 x = p.position();
                 const Vec3 centre = x.x > 1.5 ? Vec3(3, 0, 0) : Vec3(0.0);
                 return Exact{std::max(std::fabs(glm::length(x - centre) - 1.0),
                                       glm::length(p.normal() - glm::normalize(x - centre))),
                              true, 1.0, 1.0};
               }, 1e-12});
  return c;
}

// The answers at each hit of a list: t, member, face, position, normal, curvature.
struct Answer {
  Hit hit;
  Vec3 position, normal;
  Curvature k;
};

std::vector<Answer> answers(const Smurf& s, const Ray& ray) {
  const HitList hits = s.hitList(ray);
  std::vector<Answer> out;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const SmurfPoint p = s.point(hits, i);
    out.push_back({hits[i], p.position(), p.normal(), p.curvature()});
  }
  return out;
}

// The answers to `ray` are those of the base ray: t mapped by tOf, everything else within
// `tolerance` (world units; curvature relative to its size). firstHit agrees with the list.
void expectSame(const Case& c, const std::vector<Answer>& base, const Ray& ray, const std::function<double(double)>& tOf,
                double tolerance, const std::string& what) {
  SCOPED_TRACE(c.name + ", " + what);
  const std::vector<Answer> got = answers(*c.surface, ray);
  ASSERT_EQ(got.size(), base.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const Answer &g = got[i], &b = base[i];
    EXPECT_NEAR(g.hit.t, tOf(b.hit.t), tolerance * std::fabs(tOf(1.0) - tOf(0.0)) + 4e-16 * std::fabs(tOf(b.hit.t))) << i;
    EXPECT_EQ(g.hit.member, b.hit.member) << i;
    if (c.surface->asMesh()) {
      EXPECT_EQ(g.hit.primitive, b.hit.primitive) << i;
    }
    EXPECT_LT(glm::length(g.position - b.position), tolerance) << i;
    EXPECT_LT(glm::length(g.normal - b.normal), tolerance) << i;
    const double kScale = std::fabs(b.k.k1) + std::fabs(b.k.k2);
    EXPECT_NEAR(g.k.k1, b.k.k1, tolerance * kScale) << i;
    EXPECT_NEAR(g.k.k2, b.k.k2, tolerance * kScale) << i;
    // Against the closed form at the point itself: as exact as at the base ray's hits, whatever
    // the ray's numbers (the position is found near the surface, not at o + t d far away).
    const Exact e = c.exact(c.surface->point(c.surface->hitList(ray), i));
    EXPECT_LT(e.error, c.tolerance) << i;
  }
  const auto first = c.surface->firstHit(ray);
  ASSERT_EQ(first.has_value(), !got.empty());
  if (first) {
    EXPECT_EQ(first->hit().t, got[0].hit.t);
    EXPECT_EQ(first->position(), got[0].position);
  }
  std::vector<std::optional<SmurfPoint>> batch(3);
  c.surface->firstHits(std::vector<Ray>(3, ray), batch);
  for (const auto& p : batch) {
    ASSERT_EQ(p.has_value(), !got.empty());
    if (p) {
      EXPECT_EQ(p->hit().t, got[0].hit.t);
    }
  }
}

TEST(ExtremeRays, EveryFamilyAnswersFarStartsAndDirectionScalesAsOrdinaryRays) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Answer> base = answers(*c.surface, c.base);
    ASSERT_FALSE(base.empty());
    for (const Answer& a : base) {  // the base itself against the closed form
      const Exact e = c.exact(c.surface->point(c.surface->hitList(c.base), &a - base.data()));
      EXPECT_LT(e.error, c.tolerance);
      if (e.hasCurvature) {
        EXPECT_NEAR(a.k.k1, e.k1, 1e-6 * (std::fabs(e.k1) + 1));
        EXPECT_NEAR(a.k.k2, e.k2, 1e-6 * (std::fabs(e.k2) + 1));
      }
    }
    const Vec3& o = c.base.origin;
    const Vec3& d = c.base.direction;
    // Far starts along the same line: the start is known to about 1e-16 of its distance, so
    // the answers agree to a few units of that (the hits themselves stay on the surface).
    for (double far : {1e3, 1e6, 1e9, 1e11}) {
      expectSame(c, base, Ray{o - far * d, d}, [far](double t) { return t + far; }, 1e-9 + 16e-16 * far * glm::length(d),
                 "start " + std::to_string(far) + " back");
    }
    // Direction scales, one whose smaller components are denormal included: the same line.
    for (double scale : {0x1p-1020, 1e-300, 1e-30, 1e-8, 1e8, 1e30, 1e300}) {
      expectSame(c, base, Ray{o, scale * d}, [scale](double t) { return t / scale; }, 1e-9,
                 "direction scaled by " + std::to_string(scale));
    }
    // Open and far-behind starts: a ray from beyond the surface meets it behind its origin.
    for (double tMin : {-std::numeric_limits<double>::infinity(), -1e18, -20.0}) {
      expectSame(c, base, Ray{o + 20.0 * d, d, tMin}, [](double t) { return t - 20.0; }, 1e-9,
                 "tMin " + std::to_string(tMin));
    }
    // A start and a direction both extreme.
    expectSame(c, base, Ray{o - 1e6 * d, 1e-200 * d}, [](double t) { return (t + 1e6) * 1e200; }, 1e-9 + 16e-10 * glm::length(d),
               "start 1e6 back, direction scaled by 1e-200");
  }
}

TEST(ExtremeRays, StartsTooFarForDoublePrecisionAreAClearErrorUnlessTheyClearlyMiss) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Vec3& o = c.base.origin;
    const Vec3 d = glm::normalize(c.base.direction);
    for (double far : {1e14, 1e18, 1e100, 1e300, 1.7e308}) {
      const Ray ray{o - far * d, d};
      std::vector<std::optional<SmurfPoint>> batch(2);
      std::vector<HitList> lists(2);
      try {
        (void)c.surface->hitList(ray);
        ADD_FAILURE() << far << ": no error";
      } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("too far for double precision"), std::string::npos) << e.what();
      }
      EXPECT_THROW((void)c.surface->firstHit(ray), InvalidArgument) << far;
      EXPECT_THROW(c.surface->firstHits(std::vector<Ray>(2, ray), batch), InvalidArgument) << far;
      EXPECT_THROW(c.surface->hitLists(std::vector<Ray>(2, ray), lists), InvalidArgument) << far;
      // The same start with a line that passes far from the surface: nothing, no error.
      const Vec3 aside = glm::normalize(glm::cross(d, Vec3(0.3, 0.5, 0.8)));
      const Ray miss{o - far * d + 1e-3 * far * aside, d};
      EXPECT_TRUE(c.surface->hitList(miss).empty()) << far;
      EXPECT_FALSE(c.surface->firstHit(miss)) << far;
      // And pointing away from it.
      EXPECT_TRUE(c.surface->hitList(Ray{o - far * d, -d}).empty()) << far;
    }
  }
}

// A hit whose ray parameter would exceed double's range (a denormal direction from a start a
// million sizes away) cannot be reported as a t: a clear error. With a finite tMax it is simply
// beyond the range.
TEST(ExtremeRays, AHitBeyondDoublesRangeOfTIsAClearError) {
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), 1.0);
  const Ray ray{Vec3(-1e6, 0, 0), Vec3(0x1p-1070, 0, 0)};
  EXPECT_THROW((void)sphere->hitList(ray), InvalidArgument);
  EXPECT_THROW((void)sphere->firstHit(ray), InvalidArgument);
  EXPECT_TRUE(sphere->hitList(Ray{ray.origin, ray.direction, 0.0, 1e300}).empty());
}

}  // namespace
}  // namespace smurf
