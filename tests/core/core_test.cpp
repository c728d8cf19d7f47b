#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "smurf/smurf.h"
#include "../../src/core/large_arrays.h"

namespace smurf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Ray, ValidRaysPass) {
  EXPECT_NO_THROW(validateRay(Ray{Vec3(0.0), Vec3(0.0, 0.0, 1.0)}));
  EXPECT_NO_THROW(validateRay(Ray{Vec3(1.0), Vec3(1e-300, 0.0, 0.0), -5.0, 5.0}));
}

TEST(Ray, BadRaysThrowWithTheFieldNamed) {
  auto message = [](const Ray& r) {
    try {
      validateRay(r);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(message(Ray{Vec3(0.0), Vec3(0.0)}).find("Ray.direction"), std::string::npos);
  EXPECT_NE(message(Ray{Vec3(0.0), Vec3(kNaN, 0.0, 1.0)}).find("Ray.direction"), std::string::npos);
  EXPECT_NE(message(Ray{Vec3(0.0), Vec3(kInf, 0.0, 1.0)}).find("Ray.direction"), std::string::npos);
  EXPECT_NE(message(Ray{Vec3(kNaN), Vec3(0.0, 0.0, 1.0)}).find("Ray.origin"), std::string::npos);
  EXPECT_NE(message(Ray{Vec3(0.0), Vec3(1.0), 2.0, 1.0}).find("tMin"), std::string::npos);
  EXPECT_NE(message(Ray{Vec3(0.0), Vec3(1.0), kNaN, 1.0}).find("NaN"), std::string::npos);
}

// validateRay and the queries test a ray that passes in one branch (x - x is 0 only for a
// finite x); every mix of special values must get the verdict of the checks field by field,
// and a query must throw exactly when validateRay does.
TEST(Ray, OneBranchTestAgreesWithTheFieldChecks) {
  const double values[] = {0.0, -0.0, 1.0, -2.5, 4.9e-324, 1e308, -1e308, kInf, -kInf, kNaN};
  auto torus = AnaSmurf::torus(1.0, 0.4);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> pick(0, std::size(values) - 1);
  int valid = 0, invalid = 0;
  for (int i = 0; i < 20000; ++i) {
    Ray r;
    // Mostly ordinary components, so that a single special value is tried in every field.
    auto value = [&] { return rng() % 3 == 0 ? values[pick(rng)] : 0.25 * double(rng() % 9) - 1.0; };
    r.origin = Vec3(value(), value(), value());
    r.direction = Vec3(value(), value(), value());
    r.tMin = rng() % 2 ? values[pick(rng)] : 0.0;
    r.tMax = rng() % 2 ? values[pick(rng)] : kInf;
    auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    const bool expected = finite(r.origin) && finite(r.direction) && r.direction != Vec3(0.0) &&
                          !std::isnan(r.tMin) && !std::isnan(r.tMax) && r.tMin <= r.tMax;
    (expected ? valid : invalid)++;
    // What a call says about the ray's fields: "" when it does not throw. (A valid ray from
    // beyond 1e12 surface sizes gets a different InvalidArgument, which names no field.)
    auto rejection = [](const auto& call) {
      try {
        call();
      } catch (const InvalidArgument& e) {
        const std::string what = e.what();
        return what.find("Ray.") != std::string::npos ? what : std::string();
      }
      return std::string();
    };
    const std::string direct = rejection([&] { validateRay(r); });
    const std::string first = rejection([&] { (void)torus->firstHit(r); });
    const std::string list = rejection([&] { (void)torus->hitList(r); });
    EXPECT_EQ(direct.empty(), expected) << i << ": " << direct;
    EXPECT_EQ(first, direct) << i;
    EXPECT_EQ(list, direct) << i;
  }
  EXPECT_GT(valid, 2000);
  EXPECT_GT(invalid, 2000);
}

TEST(Bounds, ClipMatchesSlabs) {
  const Bounds b{Vec3(-1.0), Vec3(1.0)};
  auto r = b.clip(Ray{Vec3(-3.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0)});
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->first, 2.0);
  EXPECT_DOUBLE_EQ(r->second, 4.0);
  EXPECT_FALSE(b.clip(Ray{Vec3(-3.0, 2.0, 0.0), Vec3(1.0, 0.0, 0.0)}));
  // A ray starting inside is clipped to its tMin.
  r = b.clip(Ray{Vec3(0.0), Vec3(0.0, 0.0, 2.0)});
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->first, 0.0);
  EXPECT_DOUBLE_EQ(r->second, 0.5);
  // tMax before the box: miss.
  EXPECT_FALSE(b.clip(Ray{Vec3(-3.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0), 0.0, 1.5}));
  EXPECT_TRUE(Bounds{}.empty());
  EXPECT_FALSE(Bounds{}.clip(Ray{}));
}

TEST(Curvature, ShapeOperatorEigenDecomposition) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  const Vec3 n = glm::normalize(Vec3(0.3, -0.4, 0.8));
  const Vec3 e1 = anyPerpendicular(n);
  const Vec3 e2 = glm::cross(n, e1);
  EXPECT_NEAR(glm::length(e1), 1.0, 1e-15);
  EXPECT_NEAR(glm::dot(e1, n), 0.0, 1e-15);
  for (int i = 0; i < 1000; ++i) {
    const double a = U(rng), b = U(rng), c = U(rng);
    const Curvature k = curvatureFromShapeOperator(e1, e2, a, b, c);
    EXPECT_GE(k.k1, k.k2);
    EXPECT_NEAR(k.k1 + k.k2, a + c, 1e-13);
    EXPECT_NEAR(k.k1 * k.k2, a * c - b * b, 1e-12);
    // S dir = k dir, in the (e1, e2) coordinates.
    for (auto [kk, d] : {std::pair{k.k1, k.dir1}, std::pair{k.k2, k.dir2}}) {
      const double x = glm::dot(d, e1), y = glm::dot(d, e2);
      EXPECT_NEAR(a * x + b * y, kk * x, 1e-12);
      EXPECT_NEAR(b * x + c * y, kk * y, 1e-12);
      EXPECT_NEAR(glm::length(d), 1.0, 1e-14);
      EXPECT_NEAR(glm::dot(d, n), 0.0, 1e-14);
    }
    // (dir1, dir2, n) right-handed.
    EXPECT_NEAR(glm::dot(glm::cross(k.dir1, k.dir2), n), 1.0, 1e-13);
  }
  // Near umbilics, off-diagonal and diagonal terms that dominate by far, both signs of a
  // zero off-diagonal term, and magnitudes whose squares under- or overflow: the direction
  // still solves S d = k d to a few ulps of the tensor's size (x and y below come from dot
  // products with e1 and e2, each rounded; a wrong branch or sign misses by O(size)).
  const double hard[][3] = {{1.0, 1e-12, 1.0},   {1.0, -1e-300, 1.0 + 1e-15}, {0.0, 1.0, 0.0},
                            {-1.0, 0.0, 1.0},    {-1.0, -0.0, 1.0},           {1.0, 0.0, -1.0},
                            {3.0, 1e-9, -3.0},   {-3.0, 1e-9, 3.0},           {1e-200, 3e-200, -2e-200},
                            {1e200, -3e200, 2e200}, {1e300, 1e300, -1e300},   {5.0, -7.0, 5.0}};
  for (const auto& t : hard) {
    const double a = t[0], b = t[1], c = t[2];
    const Curvature k = curvatureFromShapeOperator(e1, e2, a, b, c);
    const double size = std::max({std::abs(a), std::abs(b), std::abs(c)});
    EXPECT_GE(k.k1, k.k2) << a << " " << b << " " << c;
    EXPECT_NEAR(k.k1 + k.k2, a + c, 1e-15 * size);
    for (auto [kk, d] : {std::pair{k.k1, k.dir1}, std::pair{k.k2, k.dir2}}) {
      const double x = glm::dot(d, e1), y = glm::dot(d, e2);
      EXPECT_NEAR(a * x + b * y, kk * x, 2e-15 * size) << a << " " << b << " " << c;
      EXPECT_NEAR(b * x + c * y, kk * y, 2e-15 * size) << a << " " << b << " " << c;
      EXPECT_NEAR(glm::length(d), 1.0, 1e-15);
    }
    EXPECT_NEAR(glm::dot(glm::cross(k.dir1, k.dir2), n), 1.0, 1e-15);
  }
  const Curvature u = curvatureFromShapeOperator(e1, e2, 2.0, 0.0, 2.0);  // umbilic
  EXPECT_EQ(u.k1, 2.0);
  EXPECT_EQ(u.k2, 2.0);
  EXPECT_NEAR(glm::dot(u.dir1, u.dir2), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(u.gaussian(), 4.0);
  EXPECT_DOUBLE_EQ(u.mean(), 2.0);
}

TEST(HitList, AtIsBoundsChecked) {
  const HitList h = AnaSmurf::sphere(Vec3(0.0), 1.0)->hitList(Ray{Vec3(0, 0, -3), Vec3(0, 0, 1)});
  EXPECT_EQ(h.size(), 2u);
  EXPECT_NEAR(h.at(1).t, 4.0, 1e-15);
  EXPECT_THROW(h.at(2), InvalidArgument);
  EXPECT_EQ(HitList().size(), 0u);
  EXPECT_EQ(HitList().surface(), nullptr);
}

// The huge-page advice is only a hint: whatever region it is given (none, tiny, not aligned
// to a page, large), the memory keeps its contents and stays usable, and reserveLarge
// leaves an empty vector with the capacity asked for, which assign then fills in place.
TEST(LargeArrays, AdviceKeepsMemoryAndReserveLargeReserves) {
  detail::adviseHugePages(nullptr, std::size_t(1) << 30);
  std::vector<std::uint32_t> small(100, 7u);
  detail::adviseHugePages(small.data(), small.size() * sizeof(std::uint32_t));
  EXPECT_EQ(small[99], 7u);
  const std::size_t n = (std::size_t(9) << 20) / sizeof(std::uint64_t) + 3;  // 9 MiB and a bit
  std::vector<std::uint64_t> big(n);
  for (std::size_t i = 0; i < n; ++i) big[i] = i * 2654435761u;
  detail::adviseHugePages(reinterpret_cast<char*>(big.data()) + 3, n * sizeof(std::uint64_t) - 5);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < n; ++i) wrong += big[i] != i * 2654435761u;
  EXPECT_EQ(wrong, 0u);
  std::vector<Vec3> v;
  detail::reserveLarge(v, n);
  EXPECT_TRUE(v.empty());
  ASSERT_GE(v.capacity(), n);
  const Vec3* storage = v.data();
  v.assign(n, Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(v.data(), storage);  // no reallocation: the advised storage is the one used
  EXPECT_EQ(v[n - 1], Vec3(1.0, 2.0, 3.0));
}

}  // namespace
}  // namespace smurf

// Smurf::firstHits through the default path (ray by ray) on an analytic surface: the same
// answers as firstHit, and a bad ray anywhere in the batch is refused with its field named.
TEST(Smurf, FirstHitsMatchFirstHit) {
  auto torus = smurf::AnaSmurf::torus(1.0, 0.4);
  std::vector<smurf::Ray> rays;
  for (int i = 0; i < 50; ++i) rays.push_back(smurf::Ray{smurf::Vec3(-3, 0.03 * i - 0.75, 0.1), smurf::Vec3(1, 0, 0)});
  std::vector<std::optional<smurf::SmurfPoint>> out(rays.size());
  torus->firstHits(rays, out);
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto one = torus->firstHit(rays[i]);
    ASSERT_EQ(bool(one), bool(out[i])) << i;
    if (one) {
      ++hits;
      EXPECT_EQ(one->hit().t, out[i]->hit().t) << i;
    }
  }
  EXPECT_GT(hits, 10);
  rays[7].direction = smurf::Vec3(0.0);
  EXPECT_THROW(torus->firstHits(rays, out), smurf::InvalidArgument);
}
