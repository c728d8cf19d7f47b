// Parametric AnaSmurf against closed forms.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "smurf/smurf.h"
#include "support/quartic.h"

namespace smurf {
namespace {

constexpr double kPi = std::numbers::pi;

double dirError(const Vec3& a, const Vec3& b) {
  return std::min(glm::length(a - b), glm::length(a + b));
}

TEST(ParametricSphere, HitsNormalsCurvature) {
  const Vec3 c(0.2, 0.1, -0.3);
  const double r = 1.5;
  auto s = AnaSmurf::parametricSphere(c, r);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> N;
  for (int i = 0; i < 500; ++i) {
    const Vec3 n = glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Vec3 x = c + r * n;
    auto p = s->firstHit(Ray{x + 0.5 * n, -n});
    ASSERT_TRUE(p);
    EXPECT_LT(glm::length(p->position() - x), 1e-12 * glm::length(x) + 1e-14);
    EXPECT_LT(glm::length(p->normal() - n), 1e-9);
    EXPECT_NEAR(p->curvature().k1, 1.0 / r, 1e-9);
    EXPECT_NEAR(p->curvature().k2, 1.0 / r, 1e-9);
    EXPECT_NEAR(p->hit().t, 0.5, 1e-12);
    // The through-ray meets the sphere twice, never more (seam and poles deduplicated).
    EXPECT_EQ(s->hitList(Ray{x + 3.0 * n, -n}).size(), 2u);
  }
  // Straight through the poles.
  const HitList poles = s->hitList(Ray{c + Vec3(0, 0, 5), Vec3(0, 0, -1)});
  ASSERT_EQ(poles.size(), 2u);
  EXPECT_NEAR(poles[0].t, 5 - r, 1e-9);
  EXPECT_NEAR(poles[1].t, 5 + r, 1e-9);
}

TEST(ParametricTorus, HitListAgainstQuartic) {
  const double R = 1.0, r = 0.4;
  auto s = AnaSmurf::parametricTorus(R, r);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(-1.4, 1.4), Z(-0.4, 0.4);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 o = 2.5 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{o, glm::normalize(Vec3(U(rng), U(rng), Z(rng)) - o)};
    const auto ref = testing::torusRoots<long double>(o.x, o.y, o.z, ray.direction.x,
                                                      ray.direction.y, ray.direction.z, R, r);
    const HitList h = s->hitList(ray);
    ASSERT_EQ(h.size(), ref.size()) << "ray " << i;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      EXPECT_NEAR(h[k].t, static_cast<double>(ref[k]), 1e-9);
    }
    if (!ref.empty()) {
      auto p = s->firstHit(ray);
      ASSERT_TRUE(p);
      EXPECT_NEAR(p->hit().t, static_cast<double>(ref[0]), 1e-9);
    }
  }
}

// Random rays and rays grazing the torus (a tangent ray moved off the surface by +-1e-5 along
// the normal: two roots about 4e-3 apart, or none), against the quartic's roots in long
// double. The subdivision starts from 128 x 128 precomputed patches and drops a box whose
// Krawczyk operator misses it: a wrong exclusion loses roots here.
TEST(ParametricTorus, RandomAndGrazingRaysAgainstQuartic) {
  const double R = 1.0, r = 0.4;
  auto s = AnaSmurf::parametricTorus(R, r);
  std::mt19937_64 rng(45);
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> A(0, 2 * kPi), U(-1.4, 1.4), Z(-0.4, 0.4);
  long roots = 0;
  for (int i = 0; i < 10000; ++i) {
    Ray ray;
    if (i % 2) {
      const Vec3 o = 2.5 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
      ray = Ray{o, glm::normalize(Vec3(U(rng), U(rng), Z(rng)) - o)};
    } else {
      const double th = A(rng), ph = A(rng);
      const Vec3 n(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph));
      const Vec3 x = (R + r * std::cos(ph)) * Vec3(std::cos(th), std::sin(th), 0.0) + r * std::sin(ph) * Vec3(0, 0, 1);
      const Vec3 t = glm::normalize(glm::cross(n, glm::normalize(Vec3(N(rng), N(rng), N(rng)))));
      ray = Ray{x + ((i / 2) % 2 ? 1e-5 : -1e-5) * n - 3.0 * t, t};
    }
    const auto ref = testing::torusRoots<long double>(ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x,
                                                      ray.direction.y, ray.direction.z, R, r);
    const HitList h = s->hitList(ray);
    ASSERT_EQ(h.size(), ref.size()) << (i % 2 ? "random" : "grazing") << " ray " << i;
    for (std::size_t k = 0; k < ref.size(); ++k) EXPECT_NEAR(h[k].t, static_cast<double>(ref[k]), 1e-9) << i;
    roots += long(ref.size());
  }
  EXPECT_GT(roots, 10000);
}

// Rays through points just beside, on and across the edges and corners of the 128 x 128 patches
// the subdivision starts from. A patch whose root lies just across its edge is dropped when
// the root is proven to be the only zero of the block of patches around both (a one-to-one
// map there) and to lie outside the patch: a wrong proof loses the root, or, with the root on
// the edge itself, both patches could drop it.
TEST(ParametricTorus, RaysThroughPatchEdgesAndCornersLoseNoRoot) {
  const double R = 1.0, r = 0.4, h = 2 * kPi / 128;
  auto s = AnaSmurf::parametricTorus(R, r);
  std::mt19937_64 rng(46);
  std::normal_distribution<double> N;
  std::uniform_int_distribution<int> I(0, 127);
  const double offsets[] = {0.0, 1e-13, -1e-13, 1e-10, -1e-10, 1e-7, -1e-7, 1e-3, -1e-3, 0.02, -0.02};
  long roots = 0;
  for (int i = 0; i < 6000; ++i) {
    // Along an edge of constant u, of constant v, or at a corner; the point moved by an offset
    // in units of the patch width across the edge.
    const int kind = i % 3;
    const double du = (kind != 1 ? offsets[(i / 3) % 11] : 0.37) * h, dv = (kind != 0 ? offsets[(i / 7) % 11] : 0.61) * h;
    const double u = I(rng) * h + du, v = I(rng) * h + dv;
    const Vec3 x((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    const Vec3 d = glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{x - 3.0 * d, d};
    const auto ref = testing::torusRoots<long double>(ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x,
                                                      ray.direction.y, ray.direction.z, R, r);
    const HitList hits = s->hitList(ray);
    ASSERT_EQ(hits.size(), ref.size()) << "ray " << i << " through (u, v) = (" << u << ", " << v << ")";
    for (std::size_t k = 0; k < ref.size(); ++k) EXPECT_NEAR(hits[k].t, static_cast<double>(ref[k]), 1e-9) << i;
    roots += long(ref.size());
  }
  EXPECT_GT(roots, 6000);
}

// Ray casting subdivides with enclosures of x and its first partials and refines with Newton
// steps on x and its first partials: from the first-order evaluators that AnaSmurf::parametric
// fills (rangeGradient, gradient), or from the full second-order ones (a ParametricFunction
// filled by hand without them). Both give the same numbers, so the same hits bit for bit.
TEST(ParametricTorus, FirstOrderEnclosuresChangeNoHit) {
  const double R = 1.0, r = 0.4;
  auto torus = [R, r](const auto& u, const auto& v) {
    using T = std::decay_t<decltype(u)>;
    const T w = R + r * cos(v);
    return Vec3T<T>{w * cos(u), w * sin(u), r * sin(v)};
  };
  const ParamDomain domain{0.0, 2.0 * kPi, 0.0, 2.0 * kPi, true, true};
  const auto fast = AnaSmurf::parametric(torus, domain, {}, "torus");
  ParametricFunction full;
  full.value = [torus](double u, double v) { return Vec3T<double>(torus(u, v)); };
  full.jet = [torus](const Jet<2>& u, const Jet<2>& v) { return Vec3T<Jet<2>>(torus(u, v)); };
  full.rangeJet = [torus](const Jet<2, Interval>& u, const Jet<2, Interval>& v) {
    return Vec3T<Jet<2, Interval>>(torus(u, v));
  };
  const auto slow = AnaSmurf::fromParametricFunction(full, domain, {}, "torus");
  std::mt19937_64 rng(8);
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(-1.4, 1.4), Z(-0.4, 0.4);
  std::size_t hits = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 o = 2.5 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{o, glm::normalize(Vec3(U(rng), U(rng), Z(rng)) - o)};
    const HitList a = fast->hitList(ray), b = slow->hitList(ray);
    ASSERT_EQ(a.size(), b.size()) << "ray " << i;
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].t, b[k].t);
      EXPECT_EQ(a[k].u, b[k].u);
      EXPECT_EQ(a[k].v, b[k].v);
    }
    hits += a.size();
  }
  EXPECT_GT(hits, 500u);
}

TEST(ParametricTorus, CurvatureClosedForm) {
  const double R = 2.0, r = 0.5;
  auto s = AnaSmurf::parametricTorus(R, r);
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> A(0, 2 * kPi);
  for (int i = 0; i < 300; ++i) {
    const double th = A(rng), ph = A(rng);
    const Vec3 n(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph));
    const Vec3 x = (R + r * std::cos(ph)) * Vec3(std::cos(th), std::sin(th), 0.0) + r * std::sin(ph) * Vec3(0, 0, 1);
    auto p = s->firstHit(Ray{x + 0.01 * n, -n});
    ASSERT_TRUE(p);
    EXPECT_LT(glm::length(p->position() - x), 1e-12 * glm::length(x));
    EXPECT_LT(glm::length(p->normal() - n), 1e-9);
    const Curvature k = p->curvature();
    EXPECT_NEAR(k.k1, 1.0 / r, 1e-9 / r);
    EXPECT_NEAR(k.k2, std::cos(ph) / (R + r * std::cos(ph)), 1e-9 / r);
    const Vec3 meridian(-std::sin(ph) * std::cos(th), -std::sin(ph) * std::sin(th), std::cos(ph));
    EXPECT_LT(dirError(k.dir1, meridian), 1e-9);
    EXPECT_LT(dirError(k.dir2, Vec3(-std::sin(th), std::cos(th), 0.0)), 1e-9);
  }
}

TEST(Enneper, MinimalSurfaceCurvature) {
  auto s = AnaSmurf::enneper(1.5);
  std::mt19937_64 rng(44);
  std::uniform_real_distribution<double> U(-1.2, 1.2);
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    const double u = U(rng), v = U(rng);
    const Vec3 x(u - u * u * u / 3 + u * v * v, v - v * v * v / 3 + v * u * u, u * u - v * v);
    const Vec3 xu(1 - u * u + v * v, 2 * u * v, 2 * u), xv(2 * u * v, 1 - v * v + u * u, -2 * v);
    const Vec3 n = glm::normalize(glm::cross(xu, xv));
    const HitList h = s->hitList(Ray{x + 0.01 * n, -n, 0.0, 0.02});
    ASSERT_GE(h.size(), 1u);
    // Enneper's surface self-intersects for larger (u, v); pick the hit at our parameters.
    std::optional<SmurfPoint> p;
    for (std::size_t k = 0; k < h.size(); ++k) {
      if (std::hypot(h[k].u - u, h[k].v - v) < 1e-6) p = s->point(h, k);
    }
    ASSERT_TRUE(p);
    const double kk = 2.0 / std::pow(1 + u * u + v * v, 2);
    const Curvature k = p->curvature();
    EXPECT_NEAR(k.k1, kk, 1e-9);
    EXPECT_NEAR(k.k2, -kk, 1e-9);
    EXPECT_NEAR(k.mean(), 0.0, 1e-9);
    // Lines of curvature are the parameter lines.
    const Vec3 du = glm::normalize(xu), dv = glm::normalize(xv);
    EXPECT_LT(std::min(dirError(k.dir1, du), dirError(k.dir1, dv)), 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(ParametricStep, TorusParallelIsACircle) {
  const double R = 1.0, r = 0.4;
  auto s = AnaSmurf::parametricTorus(R, r);
  auto p = s->firstHit(Ray{Vec3(3, 0, 0), Vec3(-1, 0, 0)});  // outer equator
  ASSERT_TRUE(p);
  SmurfPoint a = *p;
  const double d = 0.2;
  for (int i = 0; i < 30; ++i) {
    auto q = s->step(a, glm::cross(Vec3(0, 0, 1), a.position()), d);
    ASSERT_TRUE(q);
    a = *q;
    const Vec3 x = a.position();
    EXPECT_NEAR(std::hypot(x.x, x.y), R + r, 1e-10);
    EXPECT_NEAR(x.z, 0.0, 1e-10);
    const double expect = std::remainder(d * (i + 1) / (R + r), 2 * kPi);
    EXPECT_NEAR(std::remainder(std::atan2(x.y, x.x) - expect, 2 * kPi), 0.0, 1e-6 * d * (i + 1));
  }
}

TEST(ParametricStep, SphereGreatCircleAcrossTheSeamAndPole) {
  const double r = 1.0;
  auto s = AnaSmurf::parametricSphere(Vec3(0.0), r);
  auto p = s->firstHit(Ray{Vec3(3, 0.1, 0.2), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  for (const Vec3 dir : {Vec3(0, 1, 0), Vec3(0, -1, 0.3), Vec3(0, 0.2, 1)}) {
    const double dist = 1.0;
    auto q = s->step(*p, dir, dist);
    ASSERT_TRUE(q);
    const Vec3 x = q->position();
    EXPECT_NEAR(glm::length(x), r, 1e-10);
    const double arc = std::acos(std::clamp(glm::dot(x, p->position()), -1.0, 1.0));
    EXPECT_NEAR(arc, dist, 1e-6);
  }
}

TEST(ParametricBadInput, EmptyOrInvertedDomain) {
  auto f = [](const auto& u, const auto& v) {
    using T = std::decay_t<decltype(u)>;
    return Vec3T<T>{u, v, u * v};
  };
  EXPECT_THROW(AnaSmurf::parametric(f, ParamDomain{0, 0, 0, 1}), InvalidArgument);
  EXPECT_THROW(AnaSmurf::parametric(f, ParamDomain{1, 0, 0, 1}), InvalidArgument);
  EXPECT_THROW(AnaSmurf::parametric(f, ParamDomain{0, 1, 0, std::nan("")}), InvalidArgument);
  EXPECT_NO_THROW(AnaSmurf::parametric(f, ParamDomain{0, 1, 0, 1}));
  EXPECT_THROW(AnaSmurf::parametric(
                   [](const auto& u, const auto& v) {
                     using T = std::decay_t<decltype(u)>;
                     return Vec3T<T>{u, v, log(u)};  // -inf at u = 0
                   },
                   ParamDomain{0, 1, 0, 1}),
               InvalidArgument);
}

}  // namespace
}  // namespace smurf
