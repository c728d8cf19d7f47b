#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <random>

#include "smurf/smurf.h"
#include "support/sampling.h"
#include "support/data_dir.h"

namespace smurf {
namespace {

using testing::sampled;

std::shared_ptr<SampledScalVolData> noise(int n, unsigned seed) {
  Grid g;
  g.size = {n, n, n};
  g.spacing = Vec3(1.0, 0.8, 1.3);
  g.origin = Vec3(-3.0, 2.0, 0.5);
  std::mt19937 rng(seed);
  std::vector<float> s(g.sampleCount());
  for (float& x : s) x = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
  return std::make_shared<SampledScalVolData>(g, std::move(s), "noise");
}

// Reference crossings of the trilinear field along a ray, in long double, by an independent
// route: the ray is cut at every grid plane; inside each piece the field is evaluated from
// the eight corners directly, sampled densely, and sign changes are bisected.
std::vector<long double> referenceCrossings(const SampledScalVolData& v, const Ray& ray, double iso) {
  const Grid& g = v.grid();
  const auto range = g.bounds().clip(ray);
  std::vector<long double> roots;
  if (!range) return roots;
  using LD = long double;
  auto field = [&](LD t, const int (&c)[3]) {
    LD p[3], w[3];
    for (int a = 0; a < 3; ++a) {
      p[a] = (LD(ray.origin[a]) + t * LD(ray.direction[a]) - LD(g.origin[a])) / LD(g.spacing[a]);
      w[a] = p[a] - c[a];
    }
    LD f = 0;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          f += LD(v.sample(c[0] + i, c[1] + j, c[2] + k)) * (i ? w[0] : 1 - w[0]) * (j ? w[1] : 1 - w[1]) *
               (k ? w[2] : 1 - w[2]);
    return f - LD(iso);
  };
  std::vector<LD> cuts = {range->first, range->second};
  for (int a = 0; a < 3; ++a) {
    if (ray.direction[a] == 0.0) continue;
    for (int i = 0; i < g.size[a]; ++i) {
      const LD t = (LD(g.origin[a]) + LD(i) * LD(g.spacing[a]) - LD(ray.origin[a])) / LD(ray.direction[a]);
      if (t > range->first && t < range->second) cuts.push_back(t);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
    const LD a = cuts[q], b = cuts[q + 1];
    if (b - a < 1e-15L) continue;
    int c[3];
    for (int ax = 0; ax < 3; ++ax) {
      const LD pm = (LD(ray.origin[ax]) + (a + b) / 2 * LD(ray.direction[ax]) - LD(g.origin[ax])) / LD(g.spacing[ax]);
      c[ax] = std::clamp(int(std::floor(pm)), 0, g.size[ax] - 2);
    }
    // The field along the piece is a cubic in t: fit it through four direct evaluations,
    // split the piece at the roots of its derivative (monotone parts), bisect each sign
    // change on the direct evaluation.
    LD y[4];
    for (int q2 = 0; q2 < 4; ++q2) y[q2] = field(a + (b - a) * q2 / 3, c);
    // Newton form on x in {0, 1/3, 2/3, 1} -> power basis p(x) = c0 + c1 x + c2 x^2 + c3 x^3.
    const LD h = 1.0L / 3;
    const LD d1[3] = {(y[1] - y[0]) / h, (y[2] - y[1]) / h, (y[3] - y[2]) / h};
    const LD d2[2] = {(d1[1] - d1[0]) / (2 * h), (d1[2] - d1[1]) / (2 * h)};
    const LD d3 = (d2[1] - d2[0]) / (3 * h);
    // p(x) = y0 + d1_0 x + d2_0 x (x - h) + d3 x (x - h)(x - 2h)
    const LD c3 = d3, c2 = d2[0] - 3 * h * d3, c1 = d1[0] - h * d2[0] + 2 * h * h * d3;
    std::vector<LD> split = {0.0L};
    const LD A = 3 * c3, B2 = 2 * c2, C = c1;
    if (std::fabs(A) > 1e-30L) {
      const LD disc = B2 * B2 - 4 * A * C;
      if (disc >= 0) {
        for (LD r : {(-B2 - std::sqrt(disc)) / (2 * A), (-B2 + std::sqrt(disc)) / (2 * A)}) {
          if (r > 0 && r < 1) split.push_back(r);
        }
      }
    } else if (std::fabs(B2) > 1e-30L) {
      const LD r = -C / B2;
      if (r > 0 && r < 1) split.push_back(r);
    }
    split.push_back(1.0L);
    std::sort(split.begin(), split.end());
    for (std::size_t q2 = 0; q2 + 1 < split.size(); ++q2) {
      LD lo = a + (b - a) * split[q2], hi = a + (b - a) * split[q2 + 1];
      const LD flo = field(lo, c), fhi = field(hi, c);
      if ((flo > 0) == (fhi > 0)) continue;
      for (int it = 0; it < 80; ++it) {
        const LD m = (lo + hi) / 2;
        if ((field(m, c) > 0) == (flo > 0)) lo = m; else hi = m;
      }
      const LD r = (lo + hi) / 2;
      if (r > ray.tMin && r < ray.tMax) roots.push_back(r);
    }
  }
  return roots;
}

TEST(IsoTrilinear, ExactCrossingsOnANoisyVolume) {
  auto v = noise(16, 1);
  const double iso = 0.5;
  auto s = IsoSmurf::create(v, iso);
  const Bounds b = v->grid().bounds();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  long missed = 0, extra = 0, total = 0;
  double worst = 0.0;
  const double cell = 0.8;  // the smallest spacing: errors in cell widths
  for (int i = 0; i < 100000; ++i) {
    const Vec3 a = b.lo + Vec3(U(rng), U(rng), U(rng)) * b.extent() * 1.2 - 0.1 * b.extent();
    const Vec3 c = b.lo + Vec3(U(rng), U(rng), U(rng)) * b.extent();
    const Ray ray{a, glm::normalize(c - a)};
    const auto ref = referenceCrossings(*v, ray, iso);
    const HitList h = s->hitList(ray);
    total += long(ref.size());
    if (h.size() != ref.size()) {
      (h.size() < ref.size() ? missed : extra) += 1;
      if (missed + extra <= 3) {
        std::string m = "ray " + std::to_string(i) + ": smurf";
        for (const Hit& x : h) m += " " + std::to_string(x.t);
        m += " | reference";
        for (auto t : ref) m += " " + std::to_string(double(t));
        ADD_FAILURE() << m;
      }
      continue;
    }
    for (std::size_t k = 0; k < ref.size(); ++k) {
      worst = std::max(worst, double(std::fabs(h[k].t - ref[k])) / cell);
    }
  }
  EXPECT_EQ(missed, 0);
  EXPECT_EQ(extra, 0);
  EXPECT_LT(worst, 1e-9) << "worst t error in cell widths";
  EXPECT_GT(total, 100000);
}

TEST(IsoTrilinear, EmptySpaceSkippingChangesNothing) {
  // A sphere-like blob in a mostly empty volume.
  Grid g;
  g.size = {48, 40, 44};
  auto v = sampled(g, [](const Vec3& x) { return 100.0 * std::exp(-glm::dot(x - Vec3(24, 20, 22), x - Vec3(24, 20, 22)) / 60.0); });
  IsoOptions with, without;
  without.emptySpaceSkipping = false;
  with.blockSize = 4;
  auto a = IsoSmurf::create(v, 50.0, with), b = IsoSmurf::create(v, 50.0, without);
  EXPECT_LT(a->activeBlockFraction(), 0.3);
  EXPECT_EQ(b->activeBlockFraction(), 1.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-10, 58);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Ray ray{Vec3(U(rng), U(rng), -5.0), glm::normalize(Vec3(U(rng), U(rng), 50.0) - Vec3(U(rng), U(rng), -5.0))};
    const HitList ha = a->hitList(ray), hb = b->hitList(ray);
    ASSERT_EQ(ha.size(), hb.size());
    // Equal up to rounding: the cells' local parameters start from block entries in one
    // case and from the grid entry in the other.
    for (std::size_t k = 0; k < ha.size(); ++k) EXPECT_NEAR(ha[k].t, hb[k].t, 1e-11);
    hits += int(ha.size());
    const auto f = a->firstHit(ray);
    ASSERT_EQ(f.has_value(), !ha.empty());
    if (f) {
      EXPECT_EQ(f->hit().t, ha[0].t);
    }
  }
  EXPECT_GT(hits, 200);  // not vacuous
}

// Groups of blocks with no active block are skipped whole: a blob at one end of a long empty
// volume (blocks of 4 cells, groups of 8 blocks: 5 x 2 x 2 groups, the blob in the first), rays
// along the volume from the empty end and across it. The hits are those of the traversal that
// skips nothing.
TEST(IsoTrilinear, SkippingEmptyGroupsOfBlocksChangesNothing) {
  Grid g;
  g.size = {160, 40, 40};
  auto v = sampled(g, [](const Vec3& x) { return 100.0 * std::exp(-glm::dot(x - Vec3(14, 20, 20), x - Vec3(14, 20, 20)) / 40.0); });
  IsoOptions with, without;
  with.blockSize = 4;
  without.emptySpaceSkipping = false;
  auto a = IsoSmurf::create(v, 50.0, with), b = IsoSmurf::create(v, 50.0, without);
  EXPECT_LT(a->activeBlockFraction(), 0.02);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(8, 32);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 from = i % 2 ? Vec3(170.0, U(rng), U(rng)) : Vec3(U(rng), U(rng), -10.0);
    const Vec3 to = i % 2 ? Vec3(-5.0, U(rng), U(rng)) : Vec3(U(rng), U(rng), 50.0);
    const Ray ray{from, glm::normalize(to - from)};
    const HitList ha = a->hitList(ray), hb = b->hitList(ray);
    ASSERT_EQ(ha.size(), hb.size()) << i;
    for (std::size_t k = 0; k < ha.size(); ++k) EXPECT_NEAR(ha[k].t, hb[k].t, 1e-11);
    hits += int(ha.size());
  }
  EXPECT_GT(hits, 1000);  // not vacuous
}

// The cubic kernels' sign search skips cells by per-cell bits built block by block (separable
// minima and maxima inside, cell by cell at the grid's border). A missed bit would lose the
// crossings of its cell: hit lists equal those of the traversal that skips nothing, on a
// noisy field with many crossings, for every cubic kernel and block sizes that do and do not
// divide the grid, rays from every side and along the border faces.
TEST(IsoCubic, SkippingCellsByTheirBitsChangesNothing) {
  Grid g;
  g.size = {37, 30, 26};
  std::mt19937 noise(9);
  std::uniform_real_distribution<double> N(-6.0, 6.0);
  std::vector<float> values(g.sampleCount());
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) {
        const Vec3 d = Vec3(i, j, k) - Vec3(18.0, 13.0, 12.0);
        values[g.index(i, j, k)] = float(100.0 * std::exp(-glm::dot(d, d) / 70.0) + N(noise));
      }
    }
  }
  auto v = std::make_shared<SampledScalVolData>(g, values, "noisy blob");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-3.0, 40.0);
  for (Kernel kernel : {Kernel::CatmullRom, Kernel::BSpline, Kernel::BSplineInterpolating}) {
    for (int block : {8, 5, 3}) {
      IsoOptions with, without;
      with.kernel = without.kernel = kernel;
      with.blockSize = without.blockSize = block;  // the sign search's samples restart per block
      without.emptySpaceSkipping = false;
      auto a = IsoSmurf::create(v, 50.0, with), b = IsoSmurf::create(v, 50.0, without);
      std::printf("%s, blocks of %d: %.2f of the blocks active\n", kernelName(kernel), block, a->activeBlockFraction());
      // The interpolating spline's prefilter amplifies the noise (up to 3x per axis): all of
      // its blocks are active and only the cells' bits skip anything.
      if (kernel != Kernel::BSplineInterpolating) {
        EXPECT_LT(a->activeBlockFraction(), 0.5);
      }
      int hits = 0;
      for (int i = 0; i < 1500; ++i) {
        Vec3 from(U(rng), U(rng), U(rng)), to(U(rng), U(rng), U(rng));
        from[i % 3] = -5.0;  // from outside, across the whole grid
        to[i % 3] = 45.0;
        if (i % 5 == 0) from[(i + 1) % 3] = to[(i + 1) % 3] = 0.3 * (i % 2 ? 1.0 : double(g.size[(i + 1) % 3] - 1) / 0.3 - 1.0);
        const Ray ray{from, glm::normalize(to - from)};
        const HitList ha = a->hitList(ray), hb = b->hitList(ray);
        ASSERT_EQ(ha.size(), hb.size()) << kernelName(kernel) << ", blocks of " << block << ", ray " << i;
        for (std::size_t k = 0; k < ha.size(); ++k) EXPECT_NEAR(ha[k].t, hb[k].t, 1e-9);
        hits += int(ha.size());
      }
      EXPECT_GT(hits, 400) << kernelName(kernel);  // not vacuous
    }
  }
}

// Where one coefficient alone reaches the iso-value: single-voxel spikes in an empty volume.
// A cubic B-spline's blob around a spike crosses iso 5 in cells whose window holds the spike
// only at its edge (weight 1/6 at the cell's face), so a cell bit built from a window shifted
// by one sample loses crossings here.
TEST(IsoCubic, CellBitsHoldEveryCoefficientTheCellReads) {
  Grid g;
  g.size = {29, 27, 31};
  std::vector<float> values(g.sampleCount(), 0.0f);
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> X(2, 24);
  std::vector<Vec3> spikes;
  for (int n = 0; n < 40; ++n) {
    const int i = X(rng), j = X(rng), k = X(rng);
    values[g.index(i, j, k)] = 100.0f;
    spikes.emplace_back(i, j, k);
  }
  auto v = std::make_shared<SampledScalVolData>(g, values, "spikes");
  std::uniform_real_distribution<double> U(-1.4, 1.4);
  for (int block : {8, 5}) {
    IsoOptions with, without;
    with.kernel = without.kernel = Kernel::BSpline;
    with.blockSize = without.blockSize = block;
    without.emptySpaceSkipping = false;
    auto a = IsoSmurf::create(v, 5.0, with), b = IsoSmurf::create(v, 5.0, without);
    int hits = 0;
    for (const Vec3& p : spikes) {
      for (int r = 0; r < 60; ++r) {
        const Vec3 through = p + Vec3(U(rng), U(rng), U(rng));
        Vec3 dir(0.0);
        dir[r % 3] = 1.0;
        dir[(r + 1) % 3] = 0.1 * U(rng);
        const Ray ray{through - 40.0 * glm::normalize(dir), glm::normalize(dir)};
        const HitList ha = a->hitList(ray), hb = b->hitList(ray);
        ASSERT_EQ(ha.size(), hb.size()) << "blocks of " << block << ", near the spike at " << p.x << " " << p.y << " " << p.z;
        for (std::size_t k = 0; k < ha.size(); ++k) EXPECT_NEAR(ha[k].t, hb[k].t, 1e-9);
        hits += int(ha.size());
      }
    }
    EXPECT_GT(hits, 1000);  // not vacuous
  }
}

// A ball of radius R: f = R - |x - c| (inside positive, as density data), sampled.
struct Ball {
  Vec3 c{16.2, 15.7, 16.4};
  double R = 10.0;
  double operator()(const Vec3& x) const { return R - glm::length(x - c); }
};

TEST(IsoSampledBall, HitsNormalsCurvatureAgainstTheSphere) {
  Grid g;
  g.size = {33, 33, 33};
  const Ball ball;
  auto v = sampled(g, ball);
  std::mt19937 rng(4);
  std::normal_distribution<double> N;
  struct Expect {
    Kernel kernel;
    double position, normalDeg, curvature;  // max errors: voxels, degrees, relative to 1/R
  };
  // Measured with this test's rays (printed below): trilinear 0.025 voxel / 3.6 deg,
  // Catmull-Rom 5.5e-4 / 0.12 deg / 0.10, interpolating B-spline 1.6e-4 / 0.007 deg / 0.003;
  // the bounds are about 1.5x these.
  // Trilinear curvature is not checked: its Hessian has no diagonal terms (relative error 1).
  for (const Expect e : {Expect{Kernel::Trilinear, 0.04, 5.5, 1e9}, Expect{Kernel::CatmullRom, 1e-3, 0.2, 0.15},
                         Expect{Kernel::BSplineInterpolating, 3e-4, 0.015, 0.005}}) {
    IsoOptions o;
    o.kernel = e.kernel;
    auto s = IsoSmurf::create(v, 0.0, o);
    double maxPos = 0, maxAngle = 0, maxK = 0;
    for (int i = 0; i < 500; ++i) {
      const Vec3 n = glm::normalize(Vec3(N(rng), N(rng), N(rng)));
      const Ray ray{ball.c + 15.0 * n, -n};
      const auto p = s->firstHit(ray);
      ASSERT_TRUE(p) << kernelName(e.kernel);
      maxPos = std::max(maxPos, std::fabs(glm::length(p->position() - ball.c) - ball.R));
      const Vec3 exactN = glm::normalize(p->position() - ball.c);
      maxAngle = std::max(maxAngle, std::acos(std::min(1.0, glm::dot(p->normal(), exactN))) * 180 / 3.14159265358979);
      const Curvature k = p->curvature();
      maxK = std::max({maxK, std::fabs(k.k1 * ball.R - 1), std::fabs(k.k2 * ball.R - 1)});
    }
    std::printf("%-15s max position error %.2e voxels, normal %.3f deg, curvature %.3f (rel)\n",
                kernelName(e.kernel), maxPos, maxAngle, maxK);
    EXPECT_LT(maxPos, e.position) << kernelName(e.kernel);
    EXPECT_LT(maxAngle, e.normalDeg) << kernelName(e.kernel);
    if (e.kernel != Kernel::Trilinear) {
      EXPECT_LT(maxK, e.curvature) << kernelName(e.kernel);
    }
  }
}

TEST(IsoSampledBall, OrientationAndCentralDifferenceNormals) {
  Grid g;
  g.size = {33, 33, 33};
  const Ball ball;
  auto v = sampled(g, ball);
  IsoOptions o;
  o.normals = NormalScheme::CentralDifference;
  auto s = IsoSmurf::create(v, 0.0, o);
  const auto p = s->firstHit(Ray{ball.c + Vec3(20, 0.3, 0.2), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  EXPECT_GT(p->normal().x, 0.99);  // outward: away from the dense inside
  EXPECT_GT(p->curvature().mean(), 0.0);
  const auto inside = s->hitList(Ray{ball.c, Vec3(0, 0, 1)});
  ASSERT_EQ(inside.size(), 1u);  // from inside, one exit
  EXPECT_NEAR(inside[0].t, ball.R, 0.02);
}

TEST(IsoSampledBall, DoubleReconstructionIsTheLessAccurateBaseline) {
  Grid g;
  g.size = {33, 33, 33};
  const Ball ball;
  auto v = sampled(g, ball);
  IsoOptions o;
  o.method = IsoMethod::DoubleReconstruction;
  o.sampleStep = 1.0;
  auto base = IsoSmurf::create(v, 0.0, o);
  auto exact = IsoSmurf::create(v, 0.0);
  std::mt19937 rng(5);
  std::normal_distribution<double> N;
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 n = glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{ball.c + 15.0 * n + Vec3(0.3, -0.2, 0.1), -n};
    const auto a = base->firstHit(ray), b = exact->firstHit(ray);
    ASSERT_TRUE(a && b);
    worst = std::max(worst, std::fabs(a->hit().t - b->hit().t));
  }
  EXPECT_GT(worst, 1e-4);  // linear interpolation between samples is visibly off ...
  EXPECT_LT(worst, 0.1);   // ... but within a fraction of the sample step
}

// Steps stay on the iso-surface; a loose tolerance (line art's 1e-5) ends on it too, within
// about tolerance * distance of the default's end.
TEST(IsoStep, StaysOnTheIsoSurfaceAtAnyTolerance) {
  Grid g;
  g.size = {33, 33, 33};
  const Ball ball;
  auto v = sampled(g, ball);
  IsoOptions o;
  o.kernel = Kernel::BSplineInterpolating;
  auto s = IsoSmurf::create(v, 0.0, o);
  auto p = s->firstHit(Ray{ball.c + Vec3(20, 0.3, 0.2), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  SmurfPoint a = *p;
  for (int i = 0; i < 20; ++i) {
    auto q = s->step(a, Vec3(0, 1, 0.2), 0.5);
    ASSERT_TRUE(q);
    EXPECT_LT(std::fabs(v->value(q->position(), Kernel::BSplineInterpolating)), 1e-9);
    EXPECT_NEAR(glm::length(q->position() - a.position()), 0.5, 0.01);  // chord of a short arc
    a = *q;
  }
  for (double tolerance : {1e-3, 1e-5}) {
    for (const Vec3 dir : {Vec3(0, 1, 0.2), Vec3(0, -0.3, 1), Vec3(0.2, 1, -1)}) {
      const double dist = 3.0;
      const auto exact = s->step(*p, dir, dist);
      const auto loose = s->step(*p, dir, dist, tolerance);
      ASSERT_TRUE(exact && loose);
      EXPECT_LT(std::fabs(v->value(loose->position(), Kernel::BSplineInterpolating)), 1e-9);
      EXPECT_LE(glm::length(loose->position() - exact->position()), tolerance * dist) << tolerance;
    }
  }
}

TEST(IsoStep, TrilinearDataWithItsJumpingGradientStillSteps) {
  // The trilinear gradient jumps at cell faces, so the step's error control cannot meet its
  // tolerance there; it must still finish quickly and land on the iso-surface.
  Grid g;
  g.size = {33, 33, 33};
  const Ball ball;
  auto v = sampled(g, ball);
  auto s = IsoSmurf::create(v, 0.0);
  auto p = s->firstHit(Ray{ball.c + Vec3(20, 0.3, 0.2), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  const auto t0 = std::chrono::steady_clock::now();
  SmurfPoint a = *p;
  for (int i = 0; i < 50; ++i) {
    auto q = s->step(a, Vec3(0, 1, 0.2), 0.5);
    ASSERT_TRUE(q);
    EXPECT_LT(std::fabs(v->value(q->position(), Kernel::Trilinear)), 1e-9);
    a = *q;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

TEST(IsoSmurf, PositionAloneComputesNoDerivatives) {
  Grid g;
  g.size = {33, 33, 33};
  auto v = sampled(g, Ball{});
  for (NormalScheme scheme : {NormalScheme::Kernel, NormalScheme::CentralDifference}) {
    IsoOptions o;
    o.normals = scheme;
    auto s = IsoSmurf::create(v, 0.0, o);
    const auto p = s->firstHit(Ray{Ball{}.c + Vec3(20, 0.3, 0.2), Vec3(-1, 0, 0)});
    ASSERT_TRUE(p);
    p->position();
    EXPECT_FALSE(s->hasKernelDerivatives(*p));
    p->normal();
    // The paper's central-difference normals need no kernel derivatives either.
    EXPECT_EQ(s->hasKernelDerivatives(*p), scheme == NormalScheme::Kernel);
    EXPECT_FALSE(p->has(Quantity::Curvature));
    EXPECT_GT(p->curvature().mean(), 0.0);
    EXPECT_TRUE(s->hasKernelDerivatives(*p));
  }
}

// A sample of the sign search that lands exactly on the iso-value ends its bracket on the root:
// the hit is that sample's point. (The root refinement once took the zero for a sign and
// returned the bracket's other end, a sample step away: found on OpenVDB's level set sphere,
// whose voxels hold exact distances.) f = z on integer samples, a ray down the z axis from an
// integer height, samples every quarter cell: one lands on z = 3.
TEST(IsoSmurf, ASampleOnTheIsoValueIsTheHit) {
  Grid g;
  g.size = {4, 4, 8};
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < 8; ++k) {
    for (int j = 0; j < 4; ++j) {
      for (int i = 0; i < 4; ++i) samples[g.index(i, j, k)] = float(k);
    }
  }
  const auto v = std::make_shared<SampledScalVolData>(g, std::move(samples), "ramp");
  for (Kernel kernel : {Kernel::CatmullRom, Kernel::BSpline}) {
    const auto s = IsoSmurf::create(v, 3.0, IsoOptions{.kernel = kernel});
    const auto p = s->firstHit(Ray{Vec3(1.5, 1.5, 6.0), Vec3(0, 0, -1)});
    ASSERT_TRUE(p) << kernelName(kernel);
    EXPECT_NEAR(p->position().z, 3.0, 1e-12) << kernelName(kernel);
  }
}

// A signed distance field (negative inside) drawn as a level set has outward normals and a
// positive sphere curvature, exactly as the density field R - |x - c| drawn as density data;
// drawn the wrong way round, both flip. value() is f itself, gradient() grad f, in both.
TEST(IsoSmurf, OrientationOfDensityAndLevelSetData) {
  Grid g;
  g.size = {33, 33, 33};
  const Ball ball;
  auto density = sampled(g, ball);
  auto distance = sampled(g, [&](const Vec3& x) { return -ball(x); });
  IsoOptions levelSet;
  levelSet.orientation = IsoOrientation::LevelSet;
  levelSet.kernel = Kernel::CatmullRom;
  IsoOptions dense;
  dense.kernel = Kernel::CatmullRom;
  const Ray ray{ball.c + Vec3(20, 0.3, 0.2), Vec3(-1, 0, 0)};
  struct Case {
    std::shared_ptr<IsoSmurf> s;
    double sign;  // +1: the outward normal and positive curvature
  };
  const Case cases[] = {{IsoSmurf::create(density, 0.0, dense), 1.0},
                        {IsoSmurf::create(distance, 0.0, levelSet), 1.0},
                        {IsoSmurf::create(distance, 0.0, dense), -1.0},
                        {IsoSmurf::create(density, 0.0, levelSet), -1.0}};
  for (const Case& c : cases) {
    const auto p = c.s->firstHit(ray);
    ASSERT_TRUE(p);
    const Vec3 out = glm::normalize(p->position() - ball.c);
    EXPECT_NEAR(glm::dot(p->normal(), out), c.sign, 1e-3);
    EXPECT_NEAR(p->curvature().mean(), c.sign / ball.R, 2e-3);
    // Steps follow the surface either way.
    const auto q = c.s->step(*p, Vec3(0, 1, 0), 2.0);
    ASSERT_TRUE(q);
    EXPECT_NEAR(glm::length(q->position() - ball.c), ball.R, 1e-2);
  }
  const Vec3 x = ball.c + Vec3(3, 1, -2);
  EXPECT_NEAR(cases[0].s->value(x), ball(x), 1e-3);  // f, not iso - f
  EXPECT_NEAR(cases[1].s->value(x), -ball(x), 1e-3);
  EXPECT_NEAR(glm::dot(cases[0].s->gradient(x), glm::normalize(x - ball.c)), -1.0, 1e-3);
  EXPECT_EQ(parseIsoOrientation("level-set"), IsoOrientation::LevelSet);
  EXPECT_EQ(parseIsoOrientation(isoOrientationName(IsoOrientation::Density)), IsoOrientation::Density);
  EXPECT_THROW(parseIsoOrientation("inside-out"), InvalidArgument);
}

// bounds() is the box of the blocks that may hold the surface: a ball of radius 6.45 (where a
// Gaussian falls to half) inside a volume about 3 times as wide, on an axis-aligned grid and
// on a rotated, sheared one, with the trilinear and the B-spline kernel. Every hit of 4000
// rays lies in it; it holds the ball's box and lies within a block and the kernel's reach
// (6 cells) of it, inside the volume's box. Without empty-space skipping, or with no block
// holding the iso-value, it is the volume's box.
TEST(IsoSmurf, BoundsAreTheBoxOfTheBlocksThatMayHoldTheSurface) {
  const double radius = std::sqrt(60.0 * std::log(2.0));
  for (bool rotated : {false, true}) {
    Grid g;
    g.size = {48, 40, 44};
    g.spacing = Vec3(1.0, 0.8, 1.3);
    g.origin = Vec3(-3.0, 2.0, 0.5);
    if (rotated) g.direction = glm::dmat3(0.8, 0.6, 0.0, -0.6, 0.8, 0.0, 0.1, 0.0, 1.0);  // columns; the third sheared
    const Vec3 centre = g.toWorld(Vec3(22.0, 18.0, 21.0));
    auto v = sampled(g, [&](const Vec3& x) { return 100.0 * std::exp(-glm::dot(x - centre, x - centre) / 60.0); });
    const Bounds ball{centre - Vec3(radius), centre + Vec3(radius)};
    for (Kernel kernel : {Kernel::Trilinear, Kernel::BSpline}) {
      IsoOptions o;
      o.kernel = kernel;
      o.blockSize = 4;
      const auto s = IsoSmurf::create(v, 50.0, o);
      const Bounds b = s->bounds(), volume = v->bounds();
      const std::string what = std::string(rotated ? "rotated grid, " : "aligned grid, ") + kernelName(kernel);
      const double reach = 6.0 * std::max({g.spacing.x, g.spacing.y, g.spacing.z}) * (rotated ? 1.5 : 1.0);
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(b.lo[a], volume.lo[a]) << what;
        EXPECT_LE(b.hi[a], volume.hi[a]) << what;
        EXPECT_LT(b.lo[a], ball.lo[a]) << what;
        EXPECT_GT(b.hi[a], ball.hi[a]) << what;
        EXPECT_GT(b.lo[a], ball.lo[a] - reach) << what;
        EXPECT_LT(b.hi[a], ball.hi[a] + reach) << what;
      }
      EXPECT_LT(b.diagonal(), 0.6 * volume.diagonal()) << what;
      std::mt19937 rng(5);
      std::uniform_real_distribution<double> U(-1.0, 1.0);
      int hits = 0;
      for (int i = 0; i < 4000; ++i) {
        const Vec3 from = centre + 80.0 * glm::normalize(Vec3(U(rng), U(rng), U(rng)));
        const Vec3 to = centre + radius * 1.2 * Vec3(U(rng), U(rng), U(rng));
        const HitList list = s->hitList(Ray{from, glm::normalize(to - from)});
        for (std::size_t q = 0; q < list.size(); ++q) {
          const Vec3 p = s->point(list, q).position();
          EXPECT_TRUE(b.padded(1e-9).contains(p)) << what;
          ++hits;
        }
      }
      EXPECT_GT(hits, 3000) << what;
      o.emptySpaceSkipping = false;
      EXPECT_EQ(IsoSmurf::create(v, 50.0, o)->bounds().lo, volume.lo) << what;
      EXPECT_EQ(IsoSmurf::create(v, 50.0, o)->bounds().hi, volume.hi) << what;
      o.emptySpaceSkipping = true;
      EXPECT_EQ(IsoSmurf::create(v, 1000.0, o)->bounds().lo, volume.lo) << what;  // no surface
    }
  }
  // Analytic data: the field's domain.
  const auto field = AnalyticScalVolData::create([](const auto& p) { return 1.0 - (sqr(p.x) + sqr(p.y) + sqr(p.z)); },
                                                 Bounds{Vec3(-3.0), Vec3(3.0)}, "ball density");
  EXPECT_EQ(IsoSmurf::create(field, 0.0)->bounds().hi, Vec3(3.0));
}

TEST(IsoSmurf, BadInput) {
  EXPECT_THROW(IsoSmurf::create(nullptr, 1.0), InvalidArgument);
  auto v = noise(4, 1);
  EXPECT_THROW(IsoSmurf::create(v, std::nan("")), InvalidArgument);
  IsoOptions o;
  o.blockSize = 0;
  EXPECT_THROW(IsoSmurf::create(v, 0.5, o), InvalidArgument);
  o = IsoOptions{};
  o.sampleStep = 0.0;
  EXPECT_THROW(IsoSmurf::create(v, 0.5, o), InvalidArgument);
  auto s = IsoSmurf::create(v, 0.5);
  EXPECT_THROW(s->hitList(Ray{Vec3(0.0), Vec3(0.0)}), InvalidArgument);
}

TEST(IsoRealData, LobsterShellIsFoundAndMostSpaceIsSkipped) {
  SMURF_REQUIRE_DATA("volumes/lobster_301x324x56_uint8.raw");
  auto v = readRaw(testing::dataDir() / "volumes/lobster_301x324x56_uint8.raw",
                   parseRawFormat("301x324x56:uint8:little:1,1,1.4"));
  auto s = IsoSmurf::create(v, 50.0);
  EXPECT_LT(s->activeBlockFraction(), 0.3);
  int hits = 0;
  for (int y = 0; y < 324; y += 8) {
    for (int x = 0; x < 301; x += 8) {
      if (auto p = s->firstHit(Ray{Vec3(x + 0.5, y + 0.5, -10.0), Vec3(0, 0, 1)})) {
        ++hits;
        EXPECT_NEAR(v->value(p->position(), Kernel::Trilinear), 50.0, 1e-6);
        EXPECT_NEAR(glm::length(p->normal()), 1.0, 1e-12);
      }
    }
  }
  EXPECT_GT(hits, 100);
}

// The per-thread voxel cache changes no digit of hits, normals or curvature (cubic kernels on
// the lobster, one ray per pixel in scan order as a renderer casts them).
TEST(IsoRealData, VoxelCacheChangesNoResult) {
  SMURF_REQUIRE_DATA("volumes/lobster_301x324x56_uint8.raw");
  auto v = readRaw(testing::dataDir() / "volumes/lobster_301x324x56_uint8.raw",
                   parseRawFormat("301x324x56:uint8:little:1,1,1.4"));
  for (Kernel k : {Kernel::CatmullRom, Kernel::BSplineInterpolating}) {
    SCOPED_TRACE(kernelName(k));
    IsoOptions on, off;
    on.kernel = off.kernel = k;
    off.voxelCache = false;
    auto a = IsoSmurf::create(v, 50.0, on), b = IsoSmurf::create(v, 50.0, off);
    int hits = 0;
    for (int y = 40; y < 280; y += 3) {
      for (int x = 20; x < 280; x += 3) {
        const Ray ray{Vec3(x + 0.5, y + 0.5, -10.0), glm::normalize(Vec3(0.05, -0.03, 1.0))};
        const HitList la = a->hitList(ray), lb = b->hitList(ray);
        ASSERT_EQ(la.size(), lb.size());
        for (std::size_t i = 0; i < la.size(); ++i) ASSERT_EQ(la[i].t, lb[i].t);
        if (la.empty()) continue;
        ++hits;
        const SmurfPoint pa = a->point(la, 0), pb = b->point(lb, 0);
        ASSERT_EQ(pa.normal(), pb.normal());
        ASSERT_EQ(pa.curvature().k1, pb.curvature().k1);
        ASSERT_EQ(pa.curvature().k2, pb.curvature().k2);
      }
    }
    EXPECT_GT(hits, 1000);
  }
}

}  // namespace
}  // namespace smurf

namespace smurf {
namespace {

// Case 2: the iso-surface of an analytic field is found exactly and agrees with the same
// surface written as an implicit AnaSmurf.
TEST(IsoAnalytic, TorusDensityMatchesTheImplicitTorus) {
  const double R = 1.0, r = 0.4;
  // Density convention: inside positive. iso 0.5 of f = 0.5 - torusImplicit.
  auto field = AnalyticScalVolData::create(
      [=](const auto& p) {
        const auto rho2 = sqr(p.x) + sqr(p.y);
        return 0.5 - (sqr(rho2 + sqr(p.z) + (R * R - r * r)) - 4.0 * R * R * rho2) / (4.0 * R * R);
      },
      Bounds{Vec3(-1.5, -1.5, -0.425), Vec3(1.5, 1.5, 0.425)}, "torus density");
  EXPECT_TRUE(field->asAnalytic() && !field->asSampled());
  auto iso = IsoSmurf::create(field, 0.5);
  auto ana = AnaSmurf::torus(R, r);
  std::mt19937 rng(11);
  std::normal_distribution<double> N;
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 o = 2.5 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{o, glm::normalize(Vec3(N(rng), N(rng), 0.3 * N(rng)) * 0.6 - o)};
    const HitList a = iso->hitList(ray), b = ana->hitList(ray);
    ASSERT_EQ(a.size(), b.size()) << "ray " << i;
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k].t, b[k].t, 1e-12);
      const SmurfPoint p = iso->point(a, k), q = ana->point(b, k);
      EXPECT_LT(glm::length(p.normal() - q.normal()), 1e-9);
      EXPECT_NEAR(p.curvature().k1, q.curvature().k1, 1e-9);
      EXPECT_NEAR(p.curvature().k2, q.curvature().k2, 1e-9);
      ++hits;
    }
  }
  EXPECT_GT(hits, 1000);
}

TEST(IsoAnalytic, SampledAnalyticFieldAgreesWithinTheMeasuredError) {
  const Ball ball;
  auto field = AnalyticScalVolData::create(
      [c = ball.c, R = ball.R](const auto& p) {
        return R - sqrt(sqr(p.x - c.x) + sqr(p.y - c.y) + sqr(p.z - c.z));
      },
      Bounds{Vec3(0.0), Vec3(32.0)}, "ball");
  Grid g;
  g.size = {33, 33, 33};
  auto samples = field->sampledOn(g, "ball 33^3");
  EXPECT_TRUE(samples->asSampled() && !samples->asAnalytic());
  EXPECT_NEAR(samples->sample(16, 16, 16), ball(Vec3(16.0)), 1e-6);
  IsoOptions o;
  o.kernel = Kernel::BSplineInterpolating;
  auto exact = IsoSmurf::create(field, 0.0), sampledIso = IsoSmurf::create(samples, 0.0, o);
  std::mt19937 rng(12);
  std::normal_distribution<double> N;
  double worstT = 0, worstK = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 n = glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Ray ray{ball.c + 15.0 * n, -n};
    const auto a = exact->firstHit(ray), b = sampledIso->firstHit(ray);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR(a->hit().t, 15.0 - ball.R, 1e-12);  // analytic: exact
    worstT = std::max(worstT, std::fabs(a->hit().t - b->hit().t));
    worstK = std::max(worstK, std::fabs(a->curvature().k1 - b->curvature().k1) * ball.R);
  }
  // The interpolating B-spline's own error on this field (IsoSampledBall above).
  EXPECT_LT(worstT, 3e-4);
  EXPECT_LT(worstK, 5e-3);
}

TEST(IsoAnalytic, OpaqueFieldUsesFiniteDifferences) {
  auto field = std::make_shared<AnalyticScalVolData>(
      ScalarFunction::fromOpaque([](const Vec3& p) { return 4.0 - glm::dot(p, p); }),
      Bounds{Vec3(-3.0), Vec3(3.0)}, "opaque ball");
  auto iso = IsoSmurf::create(field, 0.0);  // the sphere of radius 2
  auto p = iso->firstHit(Ray{Vec3(0.1, 0.2, -5.0), Vec3(0, 0, 1)});
  ASSERT_TRUE(p);
  EXPECT_NEAR(glm::length(p->position()), 2.0, 1e-12);
  EXPECT_LT(glm::length(p->normal() - glm::normalize(p->position())), 1e-8);
  EXPECT_NEAR(p->curvature().k1, 0.5, 1e-5);
  EXPECT_NEAR(p->curvature().k2, 0.5, 1e-5);
  EXPECT_THROW(AnalyticScalVolData(ScalarFunction::fromOpaque([](const Vec3&) { return std::nan(""); }),
                           Bounds{Vec3(-1.0), Vec3(1.0)}, "nan"),
               InvalidArgument);
  EXPECT_THROW(AnalyticScalVolData(ScalarFunction{}, Bounds{Vec3(-1.0), Vec3(1.0)}, "none"), InvalidArgument);
}

}  // namespace
}  // namespace smurf
