// Implicit AnaSmurf against closed forms: positions, normals, curvature, hit lists, lazy
// evaluation, step, and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include <glm/mat3x3.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "smurf/smurf.h"
#include "support/quartic.h"

namespace smurf {
namespace {

constexpr double kPi = std::numbers::pi;

// The exact geometry at a surface point.
struct Exact {
  Vec3 x, n;
  double k1, k2;
  Vec3 d1, d2;  // zero when not known in closed form / free (umbilic)
};

// Casts a short ray onto the exact point from outside along -n and returns the hit nearest
// to it (the test's way of reaching a given surface point through the public interface).
std::optional<SmurfPoint> reach(const Smurf& s, const Exact& e, double offset = 1e-2) {
  const Ray ray{e.x + offset * e.n, -e.n, 0.0, 2.0 * offset};
  const HitList hits = s.hitList(ray);
  std::optional<SmurfPoint> best;
  double bestDist = 1e300;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const double d = std::fabs(hits[i].t - offset);
    if (d < bestDist) {
      bestDist = d;
      best = s.point(hits, i);
    }
  }
  return best;
}

double dirError(const Vec3& a, const Vec3& b) {
  return std::min(glm::length(a - b), glm::length(a + b));
}

// Checks one point to the tolerances: position 1e-12 relative, normal and
// curvatures 1e-9, directions 1e-9 where the principal curvatures are distinct.
void expectMatches(const Smurf& s, const Exact& e, double kScale) {
  const auto p = reach(s, e);
  ASSERT_TRUE(p) << "no hit near (" << e.x.x << ", " << e.x.y << ", " << e.x.z << ")";
  const double xs = std::max(1.0, glm::length(e.x));
  EXPECT_LT(glm::length(p->position() - e.x), 1e-12 * xs);
  EXPECT_LT(glm::length(p->normal() - e.n), 1e-9);
  const Curvature k = p->curvature();
  EXPECT_NEAR(k.k1, e.k1, 1e-9 * kScale);
  EXPECT_NEAR(k.k2, e.k2, 1e-9 * kScale);
  EXPECT_NEAR(glm::length(k.dir1), 1.0, 1e-12);
  EXPECT_NEAR(glm::dot(k.dir1, k.dir2), 0.0, 1e-12);
  EXPECT_NEAR(glm::dot(k.dir1, e.n), 0.0, 1e-9);
  EXPECT_NEAR(glm::dot(glm::cross(k.dir1, k.dir2), p->normal()), 1.0, 1e-12);
  if (e.d1 != Vec3(0.0) && e.k1 - e.k2 > 1e-3 * kScale) {
    EXPECT_LT(dirError(k.dir1, e.d1), 1e-9);
    EXPECT_LT(dirError(k.dir2, e.d2), 1e-9);
  }
}

// K and H of an implicit surface from its gradient and Hessian (Goldman 2005, "Curvature
// formulas for implicit curves and surfaces"), with smurf's sign (a sphere has H > 0).
std::pair<double, double> goldmanKH(const Vec3& g, const glm::dmat3& H) {
  const double gl = glm::length(g);
  // K = -det([[H, g], [g^T, 0]]) / |g|^4 = g^T adj(H) g / |g|^4
  glm::dmat3 adj;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      adj[i][j] = H[j1][i1] * H[j2][i2] - H[j1][i2] * H[j2][i1];
    }
  }
  const double K = glm::dot(g, adj * g) / std::pow(gl, 4);
  const double trace = H[0][0] + H[1][1] + H[2][2];
  const double Hm = -(glm::dot(g, H * g) - gl * gl * trace) / (2.0 * gl * gl * gl);
  return {K, Hm};
}

std::pair<double, double> principalFromKH(double K, double H) {
  const double r = std::sqrt(std::max(0.0, H * H - K));
  return {H + r, H - r};
}

class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  Vec3 direction() {
    std::normal_distribution<double> N;
    return glm::normalize(Vec3(N(rng_), N(rng_), N(rng_)));
  }

 private:
  std::mt19937_64 rng_;
};

TEST(ImplicitSphere, PositionNormalCurvature) {
  const Vec3 c(0.3, -0.2, 0.5);
  const double r = 1.7;
  auto s = AnaSmurf::sphere(c, r);
  Random rnd(11);
  for (int i = 0; i < 500; ++i) {
    const Vec3 n = i == 0 ? Vec3(0, 0, 1) : (i == 1 ? Vec3(0, 0, -1) : rnd.direction());
    expectMatches(*s, Exact{c + r * n, n, 1.0 / r, 1.0 / r, Vec3(0.0), Vec3(0.0)}, 1.0 / r);
  }
}

TEST(ImplicitTorus, PositionNormalCurvature) {
  const double R = 2.0, r = 0.7;
  auto s = AnaSmurf::torus(R, r);
  Random rnd(12);
  for (int i = 0; i < 500; ++i) {
    const double th = rnd.uniform(0, 2 * kPi), ph = rnd.uniform(0, 2 * kPi);
    const Vec3 n(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph));
    const Vec3 x = (R + r * std::cos(ph)) * Vec3(std::cos(th), std::sin(th), 0.0) +
                   r * std::sin(ph) * Vec3(0, 0, 1);
    const Vec3 meridian(-std::sin(ph) * std::cos(th), -std::sin(ph) * std::sin(th), std::cos(ph));
    const Vec3 parallel(-std::sin(th), std::cos(th), 0.0);
    expectMatches(*s, Exact{x, n, 1.0 / r, std::cos(ph) / (R + r * std::cos(ph)), meridian, parallel},
                  1.0 / r);
  }
}

TEST(ImplicitEllipsoid, CurvatureAgainstClosedFormsIncludingUmbilics) {
  const double a = 1.0, b = 2.0, c = 3.0;
  auto s = AnaSmurf::ellipsoid(a, b, c);
  Random rnd(13);
  const double a2 = a * a, b2 = b * b, c2 = c * c;
  std::vector<Vec3> points;
  for (int i = 0; i < 500; ++i) {
    const Vec3 u = rnd.direction();
    points.push_back(Vec3(a * u.x, b * u.y, c * u.z));
  }
  // The four umbilics of a triaxial ellipsoid lie in the plane of the longest and shortest
  // axes; add them and points within 1e-6 of them.
  const double ux = a * std::sqrt((b2 - a2) / (c2 - a2)), uz = c * std::sqrt((c2 - b2) / (c2 - a2));
  for (double sx : {-1.0, 1.0}) {
    for (double sz : {-1.0, 1.0}) {
      points.push_back(Vec3(sx * ux, 0.0, sz * uz));
      const Vec3 q(sx * ux + 1e-6, 1e-6, 0.0);
      points.push_back(Vec3(q.x, q.y, sz * c * std::sqrt(1 - q.x * q.x / a2 - q.y * q.y / b2)));
    }
  }
  points.push_back(Vec3(0, 0, c));  // a pole: k = c/a^2 along x, c/b^2 along y
  for (const Vec3& x : points) {
    const Vec3 g(x.x / a2, x.y / b2, x.z / c2);
    const double h = glm::length(g);
    const double K = 1.0 / (a2 * b2 * c2 * std::pow(h, 4));
    const double H = (a2 + b2 + c2 - glm::dot(x, x)) / (2.0 * a2 * b2 * c2 * h * h * h);
    const auto [k1, k2] = principalFromKH(K, H);
    const Vec3 n = g / h;
    Exact e{x, n, k1, k2, Vec3(0.0), Vec3(0.0)};
    if (x == Vec3(0, 0, c)) {
      e.d1 = Vec3(1, 0, 0);
      e.d2 = Vec3(0, 1, 0);
      EXPECT_NEAR(k1, c / a2, 1e-14);
    }
    expectMatches(*s, e, c / a2);
    // Directions in general: eigenvectors of the hand-written shape operator P D P / |grad|.
    const auto p = reach(*s, e);
    ASSERT_TRUE(p);
    const Curvature k = p->curvature();
    const glm::dmat3 D(2 / a2, 0, 0, 0, 2 / b2, 0, 0, 0, 2 / c2);
    const glm::dmat3 P = glm::dmat3(1.0) - glm::outerProduct(n, n);
    const glm::dmat3 S = P * D * P / (2.0 * h);
    EXPECT_LT(glm::length(S * k.dir1 - k.k1 * k.dir1), 1e-9 * c / a2);
    EXPECT_LT(glm::length(S * k.dir2 - k.k2 * k.dir2), 1e-9 * c / a2);
  }
}

TEST(ImplicitCylinder, PositionNormalCurvature) {
  const double rho = 0.8;
  auto s = AnaSmurf::cylinder(rho, 2.0);
  Random rnd(14);
  for (int i = 0; i < 300; ++i) {
    const double th = rnd.uniform(0, 2 * kPi), z = rnd.uniform(-1.5, 1.5);
    const Vec3 n(std::cos(th), std::sin(th), 0.0);
    expectMatches(*s, Exact{Vec3(rho * n.x, rho * n.y, z), n, 1.0 / rho, 0.0,
                            Vec3(-std::sin(th), std::cos(th), 0.0), Vec3(0, 0, 1)},
                  1.0 / rho);
  }
}

TEST(ImplicitPlane, FlatEverywhere) {
  auto s = AnaSmurf::plane(2.0);
  Random rnd(15);
  for (int i = 0; i < 100; ++i) {
    const Vec3 x(rnd.uniform(-1.9, 1.9), rnd.uniform(-1.9, 1.9), 0.0);
    expectMatches(*s, Exact{x, Vec3(0, 0, 1), 0.0, 0.0, Vec3(0.0), Vec3(0.0)}, 1.0);
  }
}

TEST(ImplicitSaddle, CurvatureOfTheGraph) {
  auto s = AnaSmurf::saddle(1.5);
  Random rnd(16);
  for (int i = 0; i < 300; ++i) {
    const double x = i == 0 ? 0.0 : rnd.uniform(-1.4, 1.4), y = i == 0 ? 0.0 : rnd.uniform(-1.4, 1.4);
    const double W = std::sqrt(1 + x * x + y * y);
    const Vec3 n = Vec3(x, -y, -1.0) / W;
    const double K = -1.0 / std::pow(W, 4);
    const double H = (y * y - x * x) / (2 * W * W * W);
    const auto [k1, k2] = principalFromKH(K, H);
    Exact e{Vec3(x, y, 0.5 * (x * x - y * y)), n, k1, k2, Vec3(0.0), Vec3(0.0)};
    if (i == 0) {
      e.d1 = Vec3(1, 0, 0);
      e.d2 = Vec3(0, 1, 0);
      EXPECT_DOUBLE_EQ(k1, 1.0);
    }
    expectMatches(*s, e, 1.0);
  }
}

TEST(ImplicitTangleCube, CurvatureFromHandDerivatives) {
  auto s = AnaSmurf::tangleCube();
  Random rnd(17);
  int checked = 0;
  for (int i = 0; i < 400; ++i) {
    // Points on the surface: a random ray from the centre region outwards, first hit.
    const Ray ray{Vec3(rnd.uniform(-0.3, 0.3), rnd.uniform(-0.3, 0.3), rnd.uniform(-0.3, 0.3)),
                  rnd.direction()};
    const HitList hits = s->hitList(ray);
    for (std::size_t h = 0; h < hits.size(); ++h) {
      const SmurfPoint p = s->point(hits, h);
      const Vec3 x = p.position();
      const double f = std::pow(x.x, 4) - 5 * x.x * x.x + std::pow(x.y, 4) - 5 * x.y * x.y +
                       std::pow(x.z, 4) - 5 * x.z * x.z + 11.8;
      EXPECT_LT(std::fabs(f), 1e-12 * 60.0);  // |f| to rounding of its terms (~60 at |x| = 2.5)
      const Vec3 g(4 * std::pow(x.x, 3) - 10 * x.x, 4 * std::pow(x.y, 3) - 10 * x.y,
                   4 * std::pow(x.z, 3) - 10 * x.z);
      const glm::dmat3 H(12 * x.x * x.x - 10, 0, 0, 0, 12 * x.y * x.y - 10, 0, 0, 0,
                         12 * x.z * x.z - 10);
      const auto [K, Hm] = goldmanKH(g, H);
      const auto [k1, k2] = principalFromKH(K, Hm);
      const double ks = std::max({1.0, std::fabs(k1), std::fabs(k2)});
      EXPECT_LT(glm::length(p.normal() - glm::normalize(g)), 1e-9);
      EXPECT_NEAR(p.curvature().k1, k1, 1e-9 * ks);
      EXPECT_NEAR(p.curvature().k2, k2, 1e-9 * ks);
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);  // not vacuous: many rays hit several times
}

// --- hit lists ---------------------------------------------------------------------------

void expectSameRoots(const HitList& hits, const std::vector<long double>& ref, double tol,
                     const std::string& what) {
  ASSERT_EQ(hits.size(), ref.size()) << what;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(hits[i].t, static_cast<double>(ref[i]), tol) << what << " root " << i;
  }
}

std::vector<long double> torusRefRoots(const Ray& ray, double R, double r) {
  auto all = testing::torusRoots<long double>(ray.origin.x, ray.origin.y, ray.origin.z,
                                              ray.direction.x, ray.direction.y, ray.direction.z,
                                              R, r);
  std::vector<long double> in;
  for (auto t : all) {
    if (t > ray.tMin && t < ray.tMax) in.push_back(t);
  }
  return in;
}

TEST(ImplicitTorusHits, ZeroTwoAndFourHits) {
  const double R = 1.0, r = 0.4;
  auto s = AnaSmurf::torus(R, r);
  const Ray four{Vec3(-3, 0, 0), Vec3(1, 0, 0)};
  const Ray two{Vec3(-3, 0, 0.3), Vec3(1, 0, 0)};   // through the tube only at |x| ~ 1
  const Ray twoV{Vec3(1, 0, -3), Vec3(0, 0, 1)};    // vertical through the tube
  const Ray zero{Vec3(0, 0, -3), Vec3(0, 0, 1)};    // down the hole
  const Ray zero2{Vec3(-3, 0, 0.5), Vec3(1, 0, 0)}; // above
  HitList h = s->hitList(four);
  expectSameRoots(h, {3 - 1.4L, 3 - 0.6L, 3 + 0.6L, 3 + 1.4L}, 1e-14, "four");
  EXPECT_EQ(s->hitList(two).size(), 4u);  // z = 0.3 < r cuts both sides of the tube: 4 hits
  expectSameRoots(s->hitList(twoV), {3 - 0.4L, 3 + 0.4L}, 1e-14, "two");
  EXPECT_EQ(s->hitList(zero).size(), 0u);
  EXPECT_EQ(s->hitList(zero2).size(), 0u);
  EXPECT_FALSE(s->firstHit(zero));
  auto first = s->firstHit(four);
  ASSERT_TRUE(first);
  EXPECT_NEAR(first->hit().t, 1.6, 1e-14);
  // A ray grazing the outer equator from above (2 hits, tangent within 1e-6).
  const Ray graze{Vec3(-3, 0, r - 1e-6), Vec3(1, 0, 0)};
  expectSameRoots(s->hitList(graze), torusRefRoots(graze, R, r), 1e-9, "graze");
  EXPECT_EQ(s->hitList(graze).size(), 4u);
  const Ray missBy{Vec3(-3, 0, r + 1e-6), Vec3(1, 0, 0)};
  EXPECT_EQ(s->hitList(missBy).size(), 0u);
}

TEST(ImplicitTorusHits, RaysStartingInsideAndInterval) {
  const double R = 1.0, r = 0.4;
  auto s = AnaSmurf::torus(R, r);
  const Ray inside{Vec3(1, 0, 0), Vec3(1, 0, 0)};  // inside the tube
  expectSameRoots(s->hitList(inside), {0.4L}, 1e-14, "inside");
  const Ray back{Vec3(1, 0, 0), Vec3(-1, 0, 0)};
  expectSameRoots(s->hitList(back), {0.4L, 1.6L, 2.4L}, 1e-14, "inside backwards");
  // tMin / tMax are exclusive and clip.
  const Ray clipped{Vec3(-3, 0, 0), Vec3(1, 0, 0), 2.0, 3.6};
  expectSameRoots(s->hitList(clipped), {2.4L}, 1e-14, "clipped");
  // Non-unit directions measure t in multiples of the direction.
  const Ray scaled{Vec3(-3, 0, 0), Vec3(4, 0, 0)};
  expectSameRoots(s->hitList(scaled), {0.4L, 0.6L, 0.9L, 1.1L}, 1e-14, "scaled");
}

// The torus written so that it is not a polynomial: 0 * sqrt(..) is exactly 0 for every
// number type, but it sends ray casting down the general interval path.
std::shared_ptr<AnaSmurf> intervalPathTorus(double R, double r) {
  const double k = R * R - r * r, fourR2 = 4.0 * R * R, e = 1.0625 * (R + r);
  return AnaSmurf::implicit(
      [k, fourR2](const auto& p) {
        const auto rho2 = sqr(p.x) + sqr(p.y);
        return (sqr(rho2 + sqr(p.z) + k) - fourR2 * rho2) / fourR2 + 0.0 * sqrt(1.0 + rho2);
      },
      Bounds{Vec3(-e, -e, -1.0625 * r), Vec3(e, e, 1.0625 * r)}, {}, "torus (interval path)");
}

// On both root isolations: the polynomial torus (Bernstein form) and the interval path.
TEST(ImplicitTorusHits, GrazingRaysAgainstQuartic) {
  const double R = 1.0, r = 0.4;
  for (const auto& s : {AnaSmurf::torus(R, r), intervalPathTorus(R, r)}) {
    Random rnd(21);
    for (int i = 0; i < 2000; ++i) {
      // A tangent plane point, then a ray along a tangent direction moved off by +-1e-6 along n.
      const double th = rnd.uniform(0, 2 * kPi), ph = rnd.uniform(0, 2 * kPi);
      const Vec3 n(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph));
      const Vec3 x = (R + r * std::cos(ph)) * Vec3(std::cos(th), std::sin(th), 0.0) +
                     r * std::sin(ph) * Vec3(0, 0, 1);
      Vec3 t = glm::cross(n, rnd.direction());
      t = glm::normalize(t);
      const double off = (i % 2 ? 1.0 : -1.0) * 1e-6;
      const Ray ray{x + off * n - 3.0 * t, t};
      const auto ref = torusRefRoots(ray, R, r);
      const HitList h = s->hitList(ray);
      // A pair of roots closer than the tangent tolerance is one root by design; the
      // reference roots here are at least ~1e-3 apart (sqrt of the 1e-6 offset).
      expectSameRoots(h, ref, 1e-9, s->name() + ", grazing ray " + std::to_string(i));
    }
  }
}

// Both root isolations, each on a million random rays: the polynomial torus (Bernstein
// form) and the same torus on the interval path.
TEST(ImplicitTorusHits, MillionRandomRaysNoMissedOrDuplicatedRoot) {
  const double R = 1.0, r = 0.4;
  for (const auto& s : {AnaSmurf::torus(R, r), intervalPathTorus(R, r)}) {
    Random rnd(22);
    long missed = 0, extra = 0, off = 0, total = 0;
    const int n = 1'000'000;
    for (int i = 0; i < n; ++i) {
      const Vec3 o = 2.5 * rnd.direction();
      const Vec3 target(rnd.uniform(-1.4, 1.4), rnd.uniform(-1.4, 1.4), rnd.uniform(-0.4, 0.4));
      const Ray ray{o, glm::normalize(target - o)};
      const auto ref = torusRefRoots(ray, R, r);
      const HitList h = s->hitList(ray);
      total += static_cast<long>(ref.size());
      if (h.size() < ref.size()) missed += static_cast<long>(ref.size() - h.size());
      if (h.size() > ref.size()) extra += static_cast<long>(h.size() - ref.size());
      if (h.size() == ref.size()) {
        for (std::size_t k = 0; k < ref.size(); ++k) {
          if (std::fabs(h[k].t - static_cast<double>(ref[k])) > 1e-9) ++off;
        }
      }
    }
    EXPECT_EQ(missed, 0) << s->name();
    EXPECT_EQ(extra, 0) << s->name();
    EXPECT_EQ(off, 0) << s->name();
    EXPECT_GT(total, n) << s->name();  // most rays hit: the test is not vacuous
  }
}

// Which evaluators ray casting uses: a polynomial is evaluated once per ray as a polynomial
// (plus an interval point value where a sign is in doubt), and never by interval
// subdivision; a function that is not one never as a polynomial.
TEST(ImplicitPolynomial, CastOncePerRayAsAPolynomial) {
  struct Counts {
    int polynomial = 0, subdivision = 0;
  };
  auto counting = [](Counts* c, bool polynomial) {
    return AnaSmurf::implicit(
        [c, polynomial](const auto& p) {
          using T = std::decay_t<decltype(p.x)>;
          if constexpr (std::is_same_v<T, IntervalPolynomial>) ++c->polynomial;
          if constexpr (std::is_same_v<T, Dual<Interval>>) ++c->subdivision;
          const auto f = sqr(p.x) + sqr(p.y) + sqr(p.z) - 1.0;
          return polynomial ? f : f + 0.0 * exp(p.x);
        },
        Bounds{Vec3(-2.0), Vec3(2.0)});
  };
  Counts cp, ci;
  auto poly = counting(&cp, true);
  auto other = counting(&ci, false);
  const int construction = cp.polynomial;  // the degree found at construction
  EXPECT_GE(construction, 1);
  Random rnd(30);
  for (int i = 0; i < 100; ++i) {
    const Ray ray{Vec3(-3.0, rnd.uniform(-0.5, 0.5), rnd.uniform(-0.5, 0.5)), Vec3(1, 0, 0)};
    const HitList a = poly->hitList(ray), b = other->hitList(ray);
    ASSERT_EQ(a.size(), 2u);
    ASSERT_EQ(b.size(), 2u);
    EXPECT_NEAR(a[0].t, b[0].t, 1e-14);
    EXPECT_NEAR(a[1].t, b[1].t, 1e-14);
  }
  EXPECT_EQ(cp.polynomial - construction, 100);
  EXPECT_EQ(cp.subdivision, 0);
  EXPECT_GT(ci.subdivision, 100);
}

// The two root isolations agree on surfaces of several degrees, on rays that meet them
// anywhere (and graze them); a polynomial above degree 8 takes the interval path.
TEST(ImplicitPolynomial, BernsteinAndIntervalPathsAgree) {
  struct Case {
    std::shared_ptr<AnaSmurf> polynomial, interval;
    double extent;
  };
  auto both = [](auto f, double h, const char* name) {
    const Bounds box{Vec3(-h), Vec3(h)};
    return Case{AnaSmurf::implicit(f, box, {}, name),
                AnaSmurf::implicit([f](const auto& p) { return f(p) + 0.0 * sqrt(1.0 + sqr(p.x)); },
                                   box, {}, name),
                h};
  };
  const std::vector<Case> cases = {
      both([](const auto& p) { return p.x + 0.5 * p.y - 0.25 * p.z - 0.1; }, 1.0, "plane (1)"),
      both([](const auto& p) { return sqr(p.x) + 2.0 * sqr(p.y) + 0.5 * sqr(p.z) - 1.0; }, 1.6,
           "ellipsoid (2)"),
      both([](const auto& p) { return pow(p.x, 3) - 3.0 * p.x * sqr(p.y) - p.z; }, 1.2,
           "monkey saddle (3)"),
      both([](const auto& p) {
             return pow(p.x, 4) - 5.0 * sqr(p.x) + pow(p.y, 4) - 5.0 * sqr(p.y) + pow(p.z, 4) -
                    5.0 * sqr(p.z) + 11.8;
           },
           2.9, "tangle cube (4)"),
      both([](const auto& p) {  // the heart surface
             const auto a = sqr(p.x) + 2.25 * sqr(p.y) + sqr(p.z) - 1.0;
             return pow(a, 3) - sqr(p.x) * pow(p.z, 3) - 0.1125 * sqr(p.y) * pow(p.z, 3);
           },
           1.6, "heart (6)"),
      both([](const auto& p) { return pow(sqr(p.x) + sqr(p.y) + sqr(p.z), 4) - 1.0; }, 1.2,
           "sphere of degree 8"),
      both([](const auto& p) { return pow(sqr(p.x) + sqr(p.y) + sqr(p.z), 5) - 1.0; }, 1.2,
           "sphere of degree 10"),
  };
  Random rnd(31);
  for (const Case& c : cases) {
    long hits = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vec3 o = 2.0 * c.extent * rnd.direction();
      const Vec3 target = c.extent * Vec3(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1));
      const Ray ray{o, glm::normalize(target - o)};
      const HitList a = c.polynomial->hitList(ray), b = c.interval->hitList(ray);
      ASSERT_EQ(a.size(), b.size()) << c.polynomial->name() << " ray " << i;
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(a[k].t, b[k].t, 1e-12) << c.polynomial->name() << " ray " << i;
      }
      hits += static_cast<long>(a.size());
      const auto first = c.polynomial->firstHit(ray);
      ASSERT_EQ(bool(first), !a.empty()) << c.polynomial->name() << " ray " << i;
      if (first) {
        EXPECT_EQ(first->hit().t, a[0].t) << c.polynomial->name() << " ray " << i;
      }
    }
    EXPECT_GT(hits, 1000) << c.polynomial->name();  // not vacuous
  }
  // Spheres of radius 1 whatever the degree: hits at the closed form.
  for (std::size_t i = 5; i < 7; ++i) {
    const HitList h = cases[i].polynomial->hitList(Ray{Vec3(-3, 0.6, 0), Vec3(1, 0, 0)});
    ASSERT_EQ(h.size(), 2u) << cases[i].polynomial->name();
    EXPECT_NEAR(h[0].t, 2.2, 1e-14);
    EXPECT_NEAR(h[1].t, 3.8, 1e-14);
  }
}

TEST(ImplicitTangleCube, HitListAgainstQuartic) {
  auto s = AnaSmurf::tangleCube();
  Random rnd(23);
  for (int i = 0; i < 20000; ++i) {
    const Vec3 o = 4.0 * rnd.direction();
    const Vec3 target(rnd.uniform(-2.5, 2.5), rnd.uniform(-2.5, 2.5), rnd.uniform(-2.5, 2.5));
    const Ray ray{o, glm::normalize(target - o)};
    // f(o + t d) as a quartic in t: sum over axes of (o + t d)^4 - 5 (o + t d)^2, + 11.8.
    long double c[5] = {11.8L, 0, 0, 0, 0};
    for (int a = 0; a < 3; ++a) {
      const long double oa = ray.origin[a], da = ray.direction[a];
      c[4] += da * da * da * da;
      c[3] += 4 * oa * da * da * da;
      c[2] += 6 * oa * oa * da * da - 5 * da * da;
      c[1] += 4 * oa * oa * oa * da - 10 * oa * da;
      c[0] += oa * oa * oa * oa - 5 * oa * oa;
    }
    std::vector<long double> ref;
    const auto box = s->bounds().clip(ray);
    for (auto t : testing::solveQuartic<long double>(c[4], c[3], c[2], c[1], c[0])) {
      if (box && t > box->first && t < box->second) ref.push_back(t);
    }
    expectSameRoots(s->hitList(ray), ref, 1e-9, "tanglecube ray " + std::to_string(i));
  }
}

// --- lazy evaluation -----------------------------------------------------------------------

struct Counts {
  int value = 0, jet = 0;
};

std::shared_ptr<AnaSmurf> countingSphere(Counts* c) {
  return AnaSmurf::implicit(
      [c](const auto& p) {
        using T = std::decay_t<decltype(p.x)>;
        if constexpr (std::is_same_v<T, Jet<3>>) ++c->jet;
        if constexpr (std::is_same_v<T, double>) ++c->value;
        return sqr(p.x) + sqr(p.y) + sqr(p.z) - 1.0;
      },
      Bounds{Vec3(-2.0), Vec3(2.0)});
}

TEST(LazyEvaluation, QuantitiesComputedOnceOnlyWhenAsked) {
  Counts c;
  auto s = countingSphere(&c);
  const HitList h = s->hitList(Ray{Vec3(0, 0, -5), Vec3(0, 0, 1)});
  ASSERT_EQ(h.size(), 2u);
  const SmurfPoint p = s->point(h, 0);
  EXPECT_FALSE(p.has(Quantity::Position));
  EXPECT_FALSE(p.has(Quantity::Normal));
  EXPECT_EQ(c.jet, 0);
  EXPECT_NEAR(p.position().z, -1.0, 1e-15);
  EXPECT_TRUE(p.has(Quantity::Position));
  EXPECT_FALSE(p.has(Quantity::Normal));
  EXPECT_EQ(c.jet, 0);  // the position needs no derivatives
  const Vec3 n = p.normal();
  EXPECT_EQ(c.jet, 1);
  EXPECT_NEAR(n.z, -1.0, 1e-15);
  EXPECT_FALSE(p.has(Quantity::Curvature));
  p.normal();
  EXPECT_EQ(c.jet, 1);  // cached
  p.curvature();
  EXPECT_EQ(c.jet, 1);  // the AD pass for the normal already gave the Hessian
  EXPECT_TRUE(p.has(Quantity::Curvature));
}

TEST(LazyEvaluation, CurvaturePullsTheNormalAndCopiesCarryCaches) {
  Counts c;
  auto s = countingSphere(&c);
  auto p = s->firstHit(Ray{Vec3(0, 0, -5), Vec3(0, 0, 1)});
  ASSERT_TRUE(p);
  const SmurfPoint before = *p;  // a copy taken before anything was computed
  EXPECT_NEAR(p->curvature().k1, 1.0, 1e-14);
  EXPECT_TRUE(p->has(Quantity::Normal));
  EXPECT_TRUE(p->has(Quantity::Position));
  EXPECT_EQ(c.jet, 1);
  const SmurfPoint after = *p;  // carries what was computed
  EXPECT_TRUE(after.has(Quantity::Curvature));
  after.curvature();
  EXPECT_EQ(c.jet, 1);
  EXPECT_FALSE(before.has(Quantity::Normal));  // an earlier copy is independent
  EXPECT_NEAR(before.normal().z, -1.0, 1e-15);
  EXPECT_EQ(c.jet, 2);
}

TEST(LazyEvaluation, OpaqueFunctionUsesFiniteDifferencesOnlyWhenAsked) {
  int calls = 0;
  auto s = AnaSmurf::implicitOpaque(
      [&calls](const Vec3& p) {
        ++calls;
        return glm::dot(p, p) - 1.0;
      },
      Bounds{Vec3(-2.0), Vec3(2.0)});
  auto p = s->firstHit(Ray{Vec3(0, 0, -5), Vec3(0, 0, 1)});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->hit().t, 4.0, 1e-14);
  const int afterHit = calls;
  p->normal();
  EXPECT_EQ(calls - afterHit, 6);  // central differences, nothing more
  p->normal();
  EXPECT_EQ(calls - afterHit, 6);
  const Curvature k = p->curvature();
  EXPECT_NEAR(k.k1, 1.0, 1e-6);  // finite differences reach about eps^(1/2) here
  EXPECT_NEAR(k.k2, 1.0, 1e-6);
  EXPECT_LT(glm::length(p->normal() - Vec3(0, 0, -1)), 1e-9);
}

// --- step ----------------------------------------------------------------------------------

TEST(Step, SphereGreatCircleLength) {
  const double r = 1.3;
  auto s = AnaSmurf::sphere(Vec3(0.0), r);
  Random rnd(31);
  for (int i = 0; i < 200; ++i) {
    const Vec3 n = rnd.direction();
    const auto p = reach(*s, Exact{r * n, n, 0, 0, {}, {}});
    ASSERT_TRUE(p);
    const Vec3 dir = rnd.direction();
    const double dist = rnd.uniform(0.01, 2.5);
    const auto q = s->step(*p, dir, dist);
    ASSERT_TRUE(q);
    const Vec3 x = q->position();
    EXPECT_LT(std::fabs(glm::dot(x, x) - r * r), 1e-10);
    // In the plane through p spanned by n and dir: a great circle, arc = r * angle.
    const Vec3 m = glm::normalize(glm::cross(n, dir));
    EXPECT_LT(std::fabs(glm::dot(x - p->position(), m)), 1e-10);
    const double arc = r * std::acos(std::clamp(glm::dot(x, p->position()) / (r * r), -1.0, 1.0));
    EXPECT_NEAR(arc, dist, 1e-6 * dist);
    // The side most aligned with dir.
    const Vec3 tangent = glm::normalize(dir - glm::dot(dir, n) * n);
    EXPECT_GT(glm::dot(x - p->position(), tangent), 0.0);
  }
}

TEST(Step, CylinderPrincipalDirectionsTraceLineAndCircle) {
  const double rho = 0.8;
  auto s = AnaSmurf::cylinder(rho, 2.0);
  auto p = s->firstHit(Ray{Vec3(3, 0, -1.0), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  // Along dir2 (the axis): a straight line.
  SmurfPoint a = *p;
  for (int i = 0; i < 20; ++i) {
    auto q = s->step(a, a.curvature().dir2 * (glm::dot(a.curvature().dir2, Vec3(0, 0, 1)) > 0 ? 1.0 : -1.0), 0.1);
    ASSERT_TRUE(q);
    a = *q;
    EXPECT_NEAR(a.position().x, rho, 1e-10);
    EXPECT_NEAR(a.position().y, 0.0, 1e-10);
    EXPECT_NEAR(a.position().z, -1.0 + 0.1 * (i + 1), 1e-9);
  }
  // Along dir1 (around the axis): a circle of radius rho at constant z.
  SmurfPoint b = *p;
  const double d = 0.1;
  for (int i = 0; i < 40; ++i) {
    const Vec3 dir = b.curvature().dir1 * (glm::dot(b.curvature().dir1, glm::cross(Vec3(0, 0, 1), b.position())) > 0 ? 1.0 : -1.0);
    auto q = s->step(b, dir, d);
    ASSERT_TRUE(q);
    b = *q;
    const Vec3 x = b.position();
    EXPECT_NEAR(std::hypot(x.x, x.y), rho, 1e-10);
    EXPECT_NEAR(x.z, -1.0, 1e-10);
    const double angle = std::atan2(x.y, x.x);
    const double expect = std::remainder(d * (i + 1) / rho, 2 * kPi);
    EXPECT_NEAR(std::remainder(angle - expect, 2 * kPi), 0.0, 1e-6 * d * (i + 1) / rho);
  }
}

TEST(Step, TorusStepsStayOnSurfaceWithCorrectLength) {
  const double R = 1.0, r = 0.4;
  auto s = AnaSmurf::torus(R, r);
  Random rnd(32);
  int checked = 0, notGraph = 0;
  for (int i = 0; i < 60; ++i) {
    const double th = rnd.uniform(0, 2 * kPi);
    const Vec3 o = 2.5 * rnd.direction();
    auto p = s->firstHit(Ray{o, Vec3(R * std::cos(th), R * std::sin(th), 0.0) - o});
    ASSERT_TRUE(p);  // aimed at the core circle: always hits
    const double dist = rnd.uniform(0.05, 0.5);
    const Vec3 dir = rnd.direction();
    const auto q = s->step(*p, dir, dist);
    ASSERT_TRUE(q);
    const Vec3 x = q->position();
    const double f = std::pow(glm::dot(x, x) + R * R - r * r, 2) - 4.0 * R * R * (x.x * x.x + x.y * x.y);
    EXPECT_LT(std::fabs(f), 1e-10);
    const Vec3 n = p->normal();
    const Vec3 m = glm::normalize(glm::cross(n, dir));
    EXPECT_LT(std::fabs(glm::dot(x - p->position(), m)), 1e-10);
    // Independent curve length: points of the same plane curve found by ray casts inside
    // the plane, across the chord from p to q, summed as a fine polyline.
    const Vec3 chord = x - p->position();
    const Vec3 w = glm::normalize(glm::cross(m, chord));
    const int N = 2000;
    const double L = 0.5;
    Vec3 prev = p->position();
    double length = 0.0;
    bool ok = true;
    double maxSeg = 0.0;
    for (int k = 1; k <= N && ok; ++k) {
      Vec3 point = x;
      if (k < N) {
        const Vec3 c = p->position() + (double(k) / N) * chord;
        const HitList h = s->hitList(Ray{c - L * w, w, 0.0, 2.0 * L});
        double best = 1e300;
        for (const Hit& hit : h) {
          if (std::fabs(hit.t - L) < best) {
            best = std::fabs(hit.t - L);
            point = c + (hit.t - L) * w;
          }
        }
        ok = best < L;
      }
      maxSeg = std::max(maxSeg, glm::length(point - prev));
      length += glm::length(point - prev);
      prev = point;
    }
    if (!ok) {
      ++notGraph;
      continue;  // the curve is not a graph over its chord (rare for these lengths)
    }
    EXPECT_NEAR(length, dist, 1e-6 * dist) << "step " << i << " maxSeg " << maxSeg << " chord " << glm::length(chord);
    ++checked;
  }
  EXPECT_GT(checked, 45) << notGraph << " curves were not graphs over their chords";
}

// Smurf::step's tolerance bounds the error of the end point along the curve: on a sphere's
// great circles (arc = r * angle) it is within tolerance * distance for every tolerance, on
// the implicit and on the parametric sphere, and the end is on the surface and in the plane
// to rounding whatever the tolerance.
TEST(Step, ToleranceBoundsTheErrorAlongTheCurve) {
  const double r = 1.3;
  const auto implicit = AnaSmurf::sphere(Vec3(0.0), r);
  const auto parametric = AnaSmurf::parametricSphere(Vec3(0.0), r);
  for (const Smurf* s : {static_cast<const Smurf*>(implicit.get()), static_cast<const Smurf*>(parametric.get())}) {
    for (double tolerance : {1e-3, 1e-5, 1e-7, Smurf::kStepTolerance}) {
      Random rnd(33);
      double worst = 0.0;
      for (int i = 0; i < 100; ++i) {
        const Vec3 o = 4.0 * rnd.direction();
        const auto p = s->firstHit(Ray{o, 0.3 * rnd.direction() - o});
        if (!p) continue;
        const Vec3 dir = rnd.direction();
        const double dist = rnd.uniform(0.05, 3.0);
        const auto q = s->step(*p, dir, dist, tolerance);
        ASSERT_TRUE(q) << s->describe();
        const Vec3 x = q->position();
        EXPECT_NEAR(glm::length(x), r, 1e-10) << s->describe();
        EXPECT_LT(std::fabs(glm::dot(x - p->position(), glm::normalize(glm::cross(p->normal(), dir)))), 1e-10);
        const double arc = r * std::acos(std::clamp(glm::dot(x, p->position()) / (r * r), -1.0, 1.0));
        worst = std::max(worst, std::fabs(arc - dist) / dist);
      }
      std::printf("%s, tolerance %g: worst arc error %.2e of the distance\n", s->describe().c_str(), tolerance, worst);
      EXPECT_LE(worst, tolerance + 1e-12) << s->describe();
    }
  }
  auto p = implicit->firstHit(Ray{Vec3(0, 0, -5), Vec3(0, 0, 1)});
  ASSERT_TRUE(p);
  for (double bad : {0.0, -1e-6, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(implicit->step(*p, Vec3(1, 0, 0), 0.5, bad), InvalidArgument) << bad;
  }
}

TEST(Step, ZeroDistanceAndBadArguments) {
  auto s = AnaSmurf::sphere(Vec3(0.0), 1.0);
  auto p = s->firstHit(Ray{Vec3(0, 0, -5), Vec3(0, 0, 1)});
  ASSERT_TRUE(p);
  auto same = s->step(*p, Vec3(1, 0, 0), 0.0);
  ASSERT_TRUE(same);
  EXPECT_EQ(same->position(), p->position());
  EXPECT_FALSE(s->step(*p, Vec3(0, 0, 1), 0.5));  // along the normal: no tangent direction
  EXPECT_THROW(s->step(*p, Vec3(0.0), 0.5), InvalidArgument);
  EXPECT_THROW(s->step(*p, Vec3(1, 0, 0), -1.0), InvalidArgument);
  EXPECT_THROW(s->step(*p, Vec3(1, 0, 0), std::nan("")), InvalidArgument);
  auto other = AnaSmurf::sphere(Vec3(0.0), 1.0);
  EXPECT_THROW(other->step(*p, Vec3(1, 0, 0), 0.5), InvalidArgument);
}

// --- bad input -----------------------------------------------------------------------------

TEST(BadInput, RaysAreValidatedByEveryQuery) {
  auto s = AnaSmurf::torus(1.0, 0.4);
  EXPECT_THROW(s->hitList(Ray{Vec3(0.0), Vec3(0.0)}), InvalidArgument);
  EXPECT_THROW(s->firstHit(Ray{Vec3(0.0), Vec3(std::nan(""), 0, 1)}), InvalidArgument);
  EXPECT_THROW(s->hitList(Ray{Vec3(0.0), Vec3(1.0), 3.0, 1.0}), InvalidArgument);
  EXPECT_THROW(s->hitList(Ray{Vec3(std::nan("")), Vec3(1.0)}), InvalidArgument);
}

TEST(BadInput, FunctionReturningNaN) {
  // NaN on the box corners: rejected at construction.
  try {
    AnaSmurf::implicit([](const auto& p) { return sqrt(p.x) - 0.5; }, Bounds{Vec3(-1.0), Vec3(1.0)},
                       {}, "sqrt-x");
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("sqrt-x"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos);
  }
  // NaN only inside the box: the ray cast that meets it says so.
  auto s = AnaSmurf::implicitOpaque(
      [](const Vec3& p) { return std::fabs(p.x - 0.3) < 0.05 ? std::nan("") : glm::dot(p, p) - 0.25; },
      Bounds{Vec3(-1.0), Vec3(1.0)}, {}, "holey");
  EXPECT_THROW(s->hitList(Ray{Vec3(-2, 0, 0), Vec3(1, 0, 0)}), NumericalError);
  EXPECT_NO_THROW(s->hitList(Ray{Vec3(-0.2, 0, -2), Vec3(0, 0, 1)}));
}

TEST(BadInput, FunctionVanishingOnARegionDoesNotHang) {
  ImplicitOptions o;
  o.maxIntervalsPerRay = 10000;
  auto s = AnaSmurf::implicit([](const auto& p) { return 0.0 * p.x; }, Bounds{Vec3(-1.0), Vec3(1.0)}, o,
                              "zero");
  EXPECT_THROW(s->hitList(Ray{Vec3(-2, 0.1, 0.2), Vec3(1, 0, 0)}), NumericalError);
}

TEST(BadInput, PolynomialWhoseCoefficientsOverflow) {
  // x^8 * 1e300 - 1: its coefficients along a ray overflow to infinity; the ray is then cast
  // on the interval path (which keeps the enclosures finite where it can), not subdivided
  // until the interval limit.
  auto s = AnaSmurf::implicit([](const auto& p) { return pow(p.x, 8) * 1e300 - 1.0 + 0.0 * p.y; },
                              Bounds{Vec3(-10.0), Vec3(10.0)}, {}, "overflowing");
  HitList h;
  ASSERT_NO_THROW(h = s->hitList(Ray{Vec3(-20, 0.1, 0.2), Vec3(1, 0, 0)}));
  // The two roots x = +-1e-37.5 are closer than the tangent tolerance: one root, at x = 0.
  ASSERT_EQ(h.size(), 1u);
  EXPECT_NEAR(h[0].t, 20.0, 1e-9);
}

TEST(BadInput, BadBoxAndParameters) {
  EXPECT_THROW(AnaSmurf::implicit([](const auto& p) { return p.x; }, Bounds{}), InvalidArgument);
  EXPECT_THROW(AnaSmurf::sphere(Vec3(0.0), -1.0), InvalidArgument);
  EXPECT_THROW(AnaSmurf::torus(0.3, 0.4), InvalidArgument);
  EXPECT_THROW(AnaSmurf::builtin("klein-bottle"), InvalidArgument);
  for (const auto& name : AnaSmurf::builtinNames()) EXPECT_NO_THROW(AnaSmurf::builtin(name)) << name;
}

TEST(ThreadSafety, ConcurrentQueriesAgree) {
  auto s = AnaSmurf::torus(1.0, 0.4);
  std::vector<std::vector<double>> results(4);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      Random rnd(99);  // same rays in every thread
      for (int i = 0; i < 2000; ++i) {
        const Ray ray{2.5 * rnd.direction(), -rnd.direction()};
        for (const Hit& h : s->hitList(ray)) results[k].push_back(h.t);
        if (auto p = s->firstHit(ray)) results[k].push_back(p->curvature().k2);
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int k = 1; k < 4; ++k) EXPECT_EQ(results[k], results[0]);
}

}  // namespace
}  // namespace smurf
