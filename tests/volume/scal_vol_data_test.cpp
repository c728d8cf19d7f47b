#include <gtest/gtest.h>

#include <array>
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

TEST(Kernels, InterpolatingBSplineReproducesCubicsUpToTheBorder) {
  const Grid g = testGrid();
  auto f = [](const Vec3& x) { return 0.1 * x.x * x.x * x.x - 0.2 * x.y * x.y * x.z + x.x * x.y + 0.3 * x.z; };
  auto v = sampled(g, f);
  // The not-a-knot extrapolation beyond the borders reproduces cubics in the border cells too
  // (a mirror boundary condition disturbed the 8 samples nearest each border).
  for (const Vec3& x : interiorPoints(g, 0.0, 300, 3)) {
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

// Issue #19 item 9: the prefilter assumed mirrored coefficients while evaluation repeated the
// border ones, so the spline missed the border samples by 0.02-0.19 of a sphere field's range.
// Now every node, border and corner included, returns its sample (to float storage of the
// coefficients: 1e-5 of the unit range).
TEST(Kernels, InterpolatingBSplineInterpolatesAtEveryNodeIncludingTheBorders) {
  for (const std::array<int, 3>& size : {std::array<int, 3>{7, 6, 9}, std::array<int, 3>{2, 3, 5}}) {
    Grid g;
    g.size = size;
    g.spacing = Vec3(0.5, 0.25, 0.75);
    std::mt19937 rng(11);
    std::vector<float> s(g.sampleCount());
    for (float& x : s) x = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
    const SampledScalVolData v(g, s, "noise");
    double worst = 0;
    for (int k = 0; k < g.size[2]; ++k) {
      for (int j = 0; j < g.size[1]; ++j) {
        for (int i = 0; i < g.size[0]; ++i) {
          const Vec3 x = g.toWorld(Vec3(i, j, k));
          worst = std::max(worst, std::fabs(v.value(x, Kernel::BSplineInterpolating) - v.sample(i, j, k)));
          EXPECT_NEAR(v.evaluate(x, Kernel::BSplineInterpolating).value, v.sample(i, j, k), 1e-5)
              << "node " << i << " " << j << " " << k << " of " << size[0] << "x" << size[1] << "x" << size[2];
        }
      }
    }
    EXPECT_LT(worst, 1e-5);
  }
}

// Near the border the interpolating spline's curvature is as good as in the interior: points of
// a sphere (distance field, radius 1, spacing 0.1) 2 to 7 voxels from the grid's x = 0 face,
// against the same points on a grid extended 12 voxels beyond that face: 6.90e-4 against
// 6.82e-4 today. With the former mirror boundary condition of the prefilter the border grid's
// RMS error was 0.19, 280 times the extended grid's.
TEST(Kernels, InterpolatingBSplineCurvatureNearTheBorderMatchesTheInterior) {
  auto f = [](const Vec3& x) { return glm::length(x); };
  auto rmsError = [&](const Grid& g, const std::vector<Vec3>& pts) {
    auto v = sampled(g, f);
    double se = 0;
    for (const Vec3& p : pts) {
      const FieldSample s = v->evaluate(p, Kernel::BSplineInterpolating);
      const Vec3 H[3] = {s.hessian[0], s.hessian[1], s.hessian[2]};
      const Curvature k = levelSetGeometry(s.gradient, H).curvature;
      // |x| = 1 with the normal outwards: k1 = k2 = -1 in the level-set convention used here.
      se += std::pow(std::fabs(k.k1) - 1.0, 2) + std::pow(std::fabs(k.k2) - 1.0, 2);
    }
    return std::sqrt(se / (2.0 * double(pts.size())));
  };
  Grid cut;  // x from -0.75 (the sphere's x = -0.75 .. -0.05 lies 0 .. 7 voxels inside)
  cut.size = {20, 40, 40};
  cut.spacing = Vec3(0.1);
  cut.origin = Vec3(-0.75, -1.95, -1.95);
  Grid extended = cut;
  extended.size[0] += 12;
  extended.origin.x -= 1.2;
  std::mt19937 rng(3);
  std::vector<Vec3> pts;
  while (pts.size() < 400) {
    Vec3 d(std::normal_distribution<double>()(rng), std::normal_distribution<double>()(rng),
           std::normal_distribution<double>()(rng));
    d = glm::normalize(d);
    const double voxelsIn = (d.x - cut.origin.x) / cut.spacing.x;
    if (voxelsIn >= 2.0 && voxelsIn <= 7.0) pts.push_back(d);
  }
  const double border = rmsError(cut, pts), interior = rmsError(extended, pts);
  std::printf("curvature RMS error 2-7 voxels from the border %.3e, same points inside %.3e\n", border, interior);
  EXPECT_LT(border, 1.1 * interior);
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

// evaluateGradient (what level-set stepping calls) gives evaluate()'s value and gradient bit
// for bit, and value() agrees with evaluate()'s value for every kernel: the trilinear hot
// path took its samples' differences in float and was 6e-9 off the kernel sums on values
// near 1, so a step's Newton projection (the kernel's sums) and the ray's value disagreed.
TEST(ScalVolData, ValueGradientAndEvaluateAgree) {
  for (bool oblique : {false, true}) {
    Grid g = testGrid();
    if (oblique) g.direction = glm::dmat3(Vec3(0.8, 0.6, 0.0), Vec3(-0.6, 0.8, 0.0), Vec3(0.1, 0.0, 1.0));
    auto v = sampled(g, [](const Vec3& x) { return std::sin(3.1 * x.x) * std::cos(1.3 * x.y) + 7.3 * x.z; });
    for (Kernel k : {Kernel::Trilinear, Kernel::CatmullRom, Kernel::BSpline, Kernel::BSplineInterpolating}) {
      SCOPED_TRACE(std::string(kernelName(k)) + (oblique ? ", oblique grid" : ""));
      VoxelCache cache;
      double worst = 0.0;
      for (const Vec3& x : interiorPoints(g, 0.0, 500, 11)) {
        const FieldSample full = v->evaluate(x, k, cache), fast = v->evaluateGradient(x, k, cache);
        ASSERT_EQ(fast.value, full.value);
        ASSERT_EQ(fast.gradient, full.gradient);
        for (const Vec3& row : fast.hessian) ASSERT_EQ(row, Vec3(0.0));
        worst = std::max(worst, std::fabs(v->value(x, k, cache) - full.value) / (1.0 + std::fabs(full.value)));
      }
      EXPECT_LT(worst, 1e-15);
    }
  }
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
