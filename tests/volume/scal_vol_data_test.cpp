#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "smurf/smurf.h"
#include "support/sampling.h"

namespace smurf {
namespace {

using testing::sampled;

Grid testGrid() {
  Grid g;
  g.size = {20, 18, 22};
  g.spacing = Vec3(0.5, 0.25, 0.75);
  g.origin = Vec3(-2.0, 1.0, 0.5);
  return g;
}

// Random points at least `margin` cells inside the grid.
std::vector<Vec3> interiorPoints(const Grid& g, double margin, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    Vec3 idx;
    for (int a = 0; a < 3; ++a) {
      idx[a] = std::uniform_real_distribution<double>(margin, g.size[a] - 1 - margin)(rng);
    }
    p.push_back(g.toWorld(idx));
  }
  return p;
}

TEST(Kernels, TrilinearReproducesTrilinearFunctions) {
  const Grid g = testGrid();
  auto f = [](const Vec3& x) { return 1.0 + 2 * x.x - x.y + 0.5 * x.z + 0.25 * x.x * x.y - 0.5 * x.y * x.z + 0.125 * x.x * x.y * x.z; };
  auto v = sampled(g, f);
  for (const Vec3& x : interiorPoints(g, 0.0, 200, 1)) {
    const FieldSample s = v->evaluate(x, Kernel::Trilinear);
    EXPECT_NEAR(s.value, f(x), 2e-5);  // float storage of the samples
    EXPECT_NEAR(v->value(x, Kernel::Trilinear), s.value, 1e-12);
    const Vec3 grad(2 + 0.25 * x.y + 0.125 * x.y * x.z, -1 + 0.25 * x.x - 0.5 * x.z + 0.125 * x.x * x.z,
                    0.5 - 0.5 * x.y + 0.125 * x.x * x.y);
    EXPECT_LT(glm::length(s.gradient - grad), 1e-4);
  }
}

TEST(Kernels, CatmullRomReproducesQuadratics) {
  const Grid g = testGrid();
  auto f = [](const Vec3& x) { return 0.5 * x.x * x.x - 0.3 * x.y * x.y + 0.2 * x.x * x.z + x.y - 2.0; };
  auto v = sampled(g, f);
  for (const Vec3& x : interiorPoints(g, 1.0, 200, 2)) {
    const FieldSample s = v->evaluate(x, Kernel::CatmullRom);
    EXPECT_NEAR(s.value, f(x), 1e-4);
    const Vec3 grad(x.x + 0.2 * x.z, -0.6 * x.y + 1.0, 0.2 * x.x);
    EXPECT_LT(glm::length(s.gradient - grad), 1e-3);
    EXPECT_NEAR(s.hessian[0][0], 1.0, 5e-3);
    EXPECT_NEAR(s.hessian[1][1], -0.6, 5e-3);
    EXPECT_NEAR(s.hessian[0][2], 0.2, 5e-3);
    EXPECT_NEAR(s.hessian[2][0], 0.2, 5e-3);
  }
}

TEST(Kernels, InterpolatingBSplineReproducesCubicsInTheInterior) {
  const Grid g = testGrid();
  auto f = [](const Vec3& x) { return 0.1 * x.x * x.x * x.x - 0.2 * x.y * x.y * x.z + x.x * x.y + 0.3 * x.z; };
  auto v = sampled(g, f);
  // Mirror boundary conditions disturb the prefilter near the border; the disturbance
  // decays like (2 - sqrt 3)^n, below float precision 8 samples in.
  for (const Vec3& x : interiorPoints(g, 8.0, 100, 3)) {
    const FieldSample s = v->evaluate(x, Kernel::BSplineInterpolating);
    EXPECT_NEAR(s.value, f(x), 2e-4);
    const Vec3 grad(0.3 * x.x * x.x + x.y, -0.4 * x.y * x.z + x.x, -0.2 * x.y * x.y + 0.3);
    EXPECT_LT(glm::length(s.gradient - grad), 2e-3);
    EXPECT_NEAR(s.hessian[0][0], 0.6 * x.x, 2e-2);
    EXPECT_NEAR(s.hessian[1][2], -0.4 * x.y, 2e-2);
  }
  // It interpolates: at grid points it returns the samples.
  EXPECT_NEAR(v->value(g.toWorld(Vec3(9, 9, 10)), Kernel::BSplineInterpolating), v->sample(9, 9, 10), 1e-4);
}

TEST(Kernels, ApproximatingBSplineReproducesLinearFunctions) {
  const Grid g = testGrid();
  auto f = [](const Vec3& x) { return 3.0 * x.x - 2.0 * x.y + x.z + 0.5; };
  auto v = sampled(g, f);
  for (const Vec3& x : interiorPoints(g, 1.0, 100, 4)) {
    EXPECT_NEAR(v->value(x, Kernel::BSpline), f(x), 1e-4);
    EXPECT_LT(glm::length(v->evaluate(x, Kernel::BSpline).gradient - Vec3(3, -2, 1)), 1e-4);
  }
}

TEST(Kernels, DerivativesMatchFiniteDifferencesOfTheKernel) {
  Grid g;
  g.size = {12, 12, 12};
  g.spacing = Vec3(0.7, 1.1, 0.9);
  std::mt19937 rng(5);
  std::vector<float> s(g.sampleCount());
  for (float& x : s) x = std::uniform_real_distribution<float>(0, 1)(rng);
  SampledScalVolData v(g, s, "noise");
  for (Kernel k : {Kernel::Trilinear, Kernel::CatmullRom, Kernel::BSpline, Kernel::BSplineInterpolating}) {
    for (const Vec3& x : interiorPoints(g, 1.5, 50, 6)) {
      const FieldSample f = v.evaluate(x, k);
      const double h = 1e-6;
      for (int a = 0; a < 3; ++a) {
        Vec3 e(0.0);
        e[a] = h;
        const double fd = (v.value(x + e, k) - v.value(x - e, k)) / (2 * h);
        EXPECT_NEAR(f.gradient[a], fd, 1e-6 * (1 + std::fabs(fd))) << kernelName(k) << " axis " << a;
        if (k == Kernel::Trilinear) continue;  // piecewise: second derivatives jump at faces
        const FieldSample p = v.evaluate(x + e, k), m = v.evaluate(x - e, k);
        for (int b = 0; b < 3; ++b) {
          const double hd = (p.gradient[b] - m.gradient[b]) / (2 * h);
          EXPECT_NEAR(f.hessian[a][b], hd, 1e-5 * (1 + std::fabs(hd))) << kernelName(k);
        }
      }
    }
  }
}

TEST(Kernels, CentralDifferenceGradientOfALinearField) {
  const Grid g = testGrid();
  auto v = sampled(g, [](const Vec3& x) { return 3.0 * x.x - 2.0 * x.y + x.z; });
  for (const Vec3& x : interiorPoints(g, 1.0, 50, 7)) {
    EXPECT_LT(glm::length(v->centralDifferenceGradient(x) - Vec3(3, -2, 1)), 1e-4);
  }
}

// A cached neighbourhood gives the bit-identical value and derivatives, is reused only in its
// own cell of its own volume and kernel coefficients, and is correct at the clamped border.
TEST(VoxelCache, ReusesANeighbourhoodOnlyWhereItIsValid) {
  const Grid g = testGrid();
  auto f = [](const Vec3& x) { return std::sin(x.x) * std::cos(1.3 * x.y) + 0.2 * x.z * x.z; };
  auto v = sampled(g, f);
  auto w = sampled(g, [&](const Vec3& x) { return 2.0 * f(x) + 1.0; });  // same grid, other data
  std::mt19937 rng(7);
  // Points from just outside the grid (border clamping) to inside, in clusters of three per
  // cell so that the cache is hit.
  std::vector<Vec3> pts;
  for (int i = 0; i < 300; ++i) {
    Vec3 idx;
    for (int a = 0; a < 3; ++a) idx[a] = std::floor(std::uniform_real_distribution<double>(-1.0, g.size[a])(rng));
    for (int r = 0; r < 3; ++r) {
      Vec3 q;
      for (int a = 0; a < 3; ++a) q[a] = idx[a] + std::uniform_real_distribution<double>(0.05, 0.95)(rng);
      pts.push_back(g.toWorld(q));
    }
  }
  for (Kernel k : {Kernel::CatmullRom, Kernel::BSpline, Kernel::BSplineInterpolating, Kernel::Trilinear}) {
    SCOPED_TRACE(kernelName(k));
    VoxelCache cache;
    for (const Vec3& x : pts) {
      // Alternate volumes and kernels through one cache: a stale entry would show here.
      const Kernel other = k == Kernel::BSpline ? Kernel::BSplineInterpolating : Kernel::BSpline;
      ASSERT_EQ(v->value(x, k, cache), v->value(x, k));
      ASSERT_EQ(w->value(x, k, cache), w->value(x, k));
      ASSERT_EQ(v->value(x, other, cache), v->value(x, other));
      const FieldSample a = v->evaluate(x, k, cache), b = v->evaluate(x, k);
      ASSERT_EQ(a.value, b.value);
      ASSERT_EQ(a.gradient, b.gradient);
      for (int r = 0; r < 3; ++r) ASSERT_EQ(a.hessian[r], b.hessian[r]);
    }
    if (k != Kernel::Trilinear) {
      EXPECT_GT(cache.hits(), 0u);  // trilinear values bypass it
    }
  }
  // Three probes of one cell of one volume: one gather, two reuses.
  VoxelCache cache;
  for (double dx : {0.1, 0.5, 0.9}) v->value(g.toWorld(Vec3(5.0 + dx, 6.5, 7.5)), Kernel::CatmullRom, cache);
  EXPECT_EQ(cache.misses(), 1u);
  EXPECT_EQ(cache.hits(), 2u);
}

TEST(ScalVolData, ValidatesItsInput) {
  Grid g;
  g.size = {4, 4, 4};
  EXPECT_THROW(SampledScalVolData(g, std::vector<float>(10), "short"), InvalidArgument);
  std::vector<float> s(64, 0.0f);
  s[7] = std::nanf("");
  EXPECT_THROW(SampledScalVolData(g, s, "nan"), InvalidArgument);
  g.size = {1, 4, 4};
  EXPECT_THROW(SampledScalVolData(g, std::vector<float>(16), "thin"), InvalidArgument);
  g.size = {4, 4, 4};
  g.spacing = Vec3(1, 0, 1);
  EXPECT_THROW(SampledScalVolData(g, std::vector<float>(64), "flat"), InvalidArgument);
  EXPECT_THROW(parseKernel("sinc"), InvalidArgument);
}

}  // namespace
}  // namespace smurf
