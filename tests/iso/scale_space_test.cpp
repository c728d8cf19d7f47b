// Curvature at the scale of a drawing: SampledScalVolData::blurred and
// Smurf::curvatureAtScale on iso-surfaces, against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <array>
#include <random>

#include "smurf/smurf.h"
#include "support/sampling.h"

namespace smurf {
namespace {

using testing::sampled;

// A ball of radius 1 centred in an n^3 grid of spacing h: the density 2 - |x| (iso-value 1;
// every level set a sphere), with uniform noise of amplitude `noise` per sample.
std::shared_ptr<SampledScalVolData> ball(double h, double noise, unsigned seed = 3) {
  Grid g;
  const int n = int(std::lround(3.2 / h)) + 1;
  g.size = {n, n, n};
  g.spacing = Vec3(h);
  g.origin = Vec3(-1.6);
  auto clean = sampled(g, [](const Vec3& x) { return 2.0 - glm::length(x); });
  if (noise == 0.0) return clean;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(float(-noise), float(noise));
  std::vector<float> s = clean->samples().toFloats();
  for (float& x : s) x += U(rng);
  return std::make_shared<SampledScalVolData>(g, std::move(s), "noisy ball");
}

// Points of the surface seen along rays from all round.
std::vector<SmurfPoint> pointsOn(const IsoSmurf& s, int count) {
  std::vector<SmurfPoint> out;
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0.0, 1.0);
  while (int(out.size()) < count) {
    const Vec3 d = glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    if (auto p = s.firstHit(Ray{-3.0 * d, d, 0.0, 10.0})) out.push_back(*p);
  }
  return out;
}

// RMS of k1 and k2 against 1 / |x|, the curvature of the sphere through the point (the
// level sets of a radial field stay spheres under a Gaussian blur).
double curvatureError(const std::vector<SmurfPoint>& points, const CurvatureField& field) {
  double sum = 0.0;
  for (const SmurfPoint& p : points) {
    const Curvature k = field ? field(p) : p.curvature();
    const double exact = 1.0 / glm::length(p.position());
    sum += (k.k1 - exact) * (k.k1 - exact) + (k.k2 - exact) * (k.k2 - exact);
  }
  return std::sqrt(sum / (2.0 * points.size()));
}

TEST(Blurred, KeepsConstantsAndRampsAndSpreadsAnImpulseBySigma) {
  Grid g;
  g.size = {41, 37, 33};
  g.spacing = Vec3(0.5, 0.25, 1.0);
  const auto ramp = sampled(g, [](const Vec3& x) { return 3.0 + 0.5 * x.x - 0.25 * x.y + x.z; });
  const auto b = ramp->blurred(1.0);
  // Interior samples (farther than 3 sigma from every face) of a linear field are unchanged.
  double worst = 0.0;
  for (int k = 3; k < 30; ++k) {
    for (int j = 12; j < 25; ++j) {
      for (int i = 6; i < 35; ++i) worst = std::max(worst, double(std::fabs(b->sample(i, j, k) - ramp->sample(i, j, k))));
    }
  }
  EXPECT_LT(worst, 2e-5);
  // An impulse spreads with standard deviation sigma in world length along every axis: 2, 4
  // and 1 samples here (the 3-sigma truncation takes about 1% off the variance).
  std::vector<float> impulse(g.sampleCount(), 0.0f);
  impulse[g.index(20, 18, 16)] = 1.0f;
  const auto spread = std::make_shared<SampledScalVolData>(g, impulse, "impulse")->blurred(1.0);
  double total = 0.0, m2[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 33; ++k) {
    for (int j = 0; j < 37; ++j) {
      for (int i = 0; i < 41; ++i) {
        const double v = spread->sample(i, j, k);
        total += v;
        m2[0] += v * (i - 20) * (i - 20) * 0.25;
        m2[1] += v * (j - 18) * (j - 18) * 0.0625;
        m2[2] += v * (k - 16) * (k - 16) * 1.0;
      }
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-6);
  for (double m : m2) EXPECT_NEAR(m / total, 1.0, 0.02);
  // Extreme scales: far below a sample the data itself (no 0/0 weight); far above it, weights
  // equal over the whole line and its clamped extension, finite (no overflowing tap count)
  // and within the data's range.
  EXPECT_EQ(ramp->blurred(1e-300)->samples(), ramp->samples());
  const auto flat = ramp->blurred(1e300);
  for (float v : flat->samples()) ASSERT_TRUE(std::isfinite(v));
  EXPECT_GE(flat->minValue(), ramp->minValue());
  EXPECT_LE(flat->maxValue(), ramp->maxValue());
  EXPECT_THROW(ramp->blurred(0.0), InvalidArgument);
  EXPECT_THROW(ramp->blurred(std::nan("")), InvalidArgument);
}

// Kept every few samples, the blur is the full grid's blur at the kept samples, bit for bit;
// the last sample along an axis may lie beyond the border, where the border is clamped.
TEST(Blurred, KeptEveryFewSamplesIsTheFullBlurThere) {
  Grid g;
  g.size = {41, 37, 33};
  g.spacing = Vec3(0.5, 0.25, 1.0);
  g.origin = Vec3(-3.0, 1.0, 2.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-1.0f, 1.0f);
  std::vector<float> noise(g.sampleCount());
  for (float& v : noise) v = U(rng);
  const auto volume = std::make_shared<SampledScalVolData>(g, noise, "noise");
  const auto full = volume->blurred(1.0);
  const std::array<int, 3> step{2, 3, 5};
  const auto coarse = volume->blurred(1.0, step);
  const Grid& c = coarse->grid();
  // 41 samples every 2: 0..40 (21); 37 every 3: 0..36 (13); 33 every 5: 0..35 (8, the last beyond).
  EXPECT_EQ(c.size, (std::array<int, 3>{21, 13, 8}));
  EXPECT_EQ(c.spacing, Vec3(1.0, 0.75, 5.0));
  EXPECT_EQ(c.origin, g.origin);
  int compared = 0;
  for (int k = 0; k < c.size[2]; ++k) {
    for (int j = 0; j < c.size[1]; ++j) {
      for (int i = 0; i < c.size[0]; ++i) {
        if (k * step[2] > 32) continue;  // beyond the full grid
        ASSERT_EQ(coarse->sample(i, j, k), full->sample(i * step[0], j * step[1], k * step[2])) << i << " " << j << " " << k;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 21 * 13 * 7);
  // Beyond the border (z index 35 of 0..32): the full blur of the data extended by repeating
  // its last z plane far enough that the Gaussian (3 samples of z) never reaches the extended
  // volume's own border there (z up to 38).
  Grid longer = g;
  longer.size[2] = 39;
  std::vector<float> extended(longer.sampleCount());
  for (int k = 0; k < 39; ++k)
    for (int j = 0; j < 37; ++j)
      for (int i = 0; i < 41; ++i) extended[longer.index(i, j, k)] = noise[g.index(i, j, std::min(k, 32))];
  const auto extendedBlur = std::make_shared<SampledScalVolData>(longer, extended, "extended")->blurred(1.0, {2, 3, 1});
  for (int j = 0; j < 13; ++j)
    for (int i = 0; i < 21; ++i) EXPECT_EQ(coarse->sample(i, j, 7), extendedBlur->sample(i, j, 35)) << i << " " << j;
  // Per axis standard deviations and bad steps.
  EXPECT_EQ(volume->blurred(Vec3(1.0), {1, 1, 1})->samples(), full->samples());
  EXPECT_THROW(volume->blurred(1.0, {0, 1, 1}), InvalidArgument);
  EXPECT_THROW(volume->blurred(1.0, {1, 37, 1}), InvalidArgument);
  EXPECT_THROW(volume->blurred(Vec3(1.0, 0.0, 1.0), {1, 1, 1}), InvalidArgument);
}

// At scales of three samples and more, the B-spline's field is taken from the blur kept every
// few samples (CT-like grids: finer in x and y than in z). On a clean ball, whose level sets
// stay spheres under any blur, it is the sphere's curvature as closely as the full grid's
// field at a finer scale is; on a noisy ball it removes the noise.
TEST(CurvatureAtScale, CoarseScalesOnFewerSamplesStayOnTheClosedForm) {
  Grid g;
  g.spacing = Vec3(0.05, 0.05, 0.1);
  g.size = {97, 97, 49};
  g.origin = Vec3(-2.4);
  auto radial = [](const Vec3& x) { return 2.0 - glm::length(x); };
  const auto clean = sampled(g, radial);
  std::vector<float> s = clean->samples().toFloats();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(-0.05f, 0.05f);
  for (float& x : s) x += U(rng);
  const auto cleanIso = IsoSmurf::create(clean, 1.0, IsoOptions{.kernel = Kernel::BSpline});
  const auto noisyIso = IsoSmurf::create(std::make_shared<SampledScalVolData>(g, std::move(s), "noisy"), 1.0,
                                         IsoOptions{.kernel = Kernel::BSpline});
  const std::vector<SmurfPoint> onClean = pointsOn(*cleanIso, 300), onNoisy = pointsOn(*noisyIso, 300);
  const double fine = curvatureError(onClean, cleanIso->curvatureAtScale(0.1));  // 2 samples: every sample
  for (double scale : {0.3, 0.45}) {  // 6 and 9 samples along x and y: every 2nd and 3rd
    const double c = curvatureError(onClean, cleanIso->curvatureAtScale(scale));
    const double n = curvatureError(onNoisy, noisyIso->curvatureAtScale(scale));
    std::printf("scale %.2f: RMS curvature error clean %.3g (every sample at 0.1: %.3g), noisy %.3g\n", scale, c, fine, n);
    EXPECT_LT(c, 1.5 * fine);  // measured 0.96x and 0.82x; too coarse a grid or the wrong axis: 2.3-6x
    EXPECT_LT(n, 0.05);
  }
}

// Item 1 of issue #18: the field converges to the surface's own curvature as the scale goes
// to zero, and below a tenth of a sample it is that curvature to float rounding.
TEST(CurvatureAtScale, ConvergesToTheSurfacesOwnAsTheScaleShrinks) {
  const auto s = IsoSmurf::create(ball(0.1, 0.02), 1.0, IsoOptions{.kernel = Kernel::CatmullRom});
  const std::vector<SmurfPoint> points = pointsOn(*s, 300);
  double previous = std::numeric_limits<double>::infinity();
  for (double scale : {0.2, 0.1, 0.05, 0.025, 0.01}) {
    const CurvatureField field = s->curvatureAtScale(scale);
    ASSERT_TRUE(field);
    double sum = 0.0;
    for (const SmurfPoint& p : points) {
      const Curvature a = field(p), b = p.curvature();
      sum += (a.k1 - b.k1) * (a.k1 - b.k1) + (a.k2 - b.k2) * (a.k2 - b.k2);
    }
    const double rms = std::sqrt(sum / (2.0 * points.size()));
    std::printf("scale %.3f: RMS difference from the surface's own curvature %.3g\n", scale, rms);
    EXPECT_LT(rms, previous);
    previous = rms;
  }
  EXPECT_LT(previous, 1e-4);
  EXPECT_FALSE(s->curvatureAtScale(0.0));
  EXPECT_THROW(s->curvatureAtScale(-1.0), InvalidArgument);
  EXPECT_THROW(s->curvatureAtScale(std::nan("")), InvalidArgument);
  EXPECT_FALSE(AnaSmurf::sphere(Vec3(0.0), 1.0)->curvatureAtScale(0.1));  // analytic: nothing coarser
}

// On a clean ball the field at a scale is the sphere's curvature as the surface's own is; on a
// noisy one (noise of +-0.05 in a density that changes by 0.1 per sample, a signal-to-noise
// ratio a CT scan would be ashamed of) it removes nearly all of the error the noise made.
TEST(CurvatureAtScale, RemovesNoiseAndKeepsTheShape) {
  for (Kernel kernel : {Kernel::Trilinear, Kernel::CatmullRom, Kernel::BSpline}) {
    const auto clean = IsoSmurf::create(ball(0.1, 0.0), 1.0, IsoOptions{.kernel = kernel});
    const auto noisy = IsoSmurf::create(ball(0.1, 0.05), 1.0, IsoOptions{.kernel = kernel});
    const std::vector<SmurfPoint> onClean = pointsOn(*clean, 300), onNoisy = pointsOn(*noisy, 300);
    const double cleanOwn = curvatureError(onClean, {}), cleanScaled = curvatureError(onClean, clean->curvatureAtScale(0.15));
    const double noisyOwn = curvatureError(onNoisy, {}), noisyScaled = curvatureError(onNoisy, noisy->curvatureAtScale(0.15));
    std::printf("%s: RMS curvature error, clean %.3g own / %.3g at 1.5 samples; noisy %.3g own / %.3g\n",
                kernelName(kernel), cleanOwn, cleanScaled, noisyOwn, noisyScaled);
    // Clean: no worse than the kernel's own error (Catmull-Rom 0.041, B-spline 7.1e-4 here);
    // a trilinear surface's own comes from its Hessian, which has no pure second derivatives
    // (0.82), and its field at a scale from Catmull-Rom (0.040).
    if (kernel == Kernel::Trilinear) {
      EXPECT_LT(cleanScaled, 0.05);
    } else {
      EXPECT_LT(cleanScaled, 1.02 * cleanOwn) << kernelName(kernel);
    }
    // Noisy (measured: 2.7-11 own, 0.09-0.13 at 1.5 samples, of curvatures about 1).
    EXPECT_LT(noisyScaled, 0.05 * noisyOwn) << kernelName(kernel);
    EXPECT_LT(noisyScaled, 0.15) << kernelName(kernel);
  }
}

// A set answers with its members' fields: a point of the set seen on the iso-surface member
// gets that member's field, one on an analytic member (no field of its own) its own curvature.
TEST(CurvatureAtScale, SetsAnswerWithTheirMembersFields) {
  const auto iso = IsoSmurf::create(ball(0.1, 0.05), 1.0, IsoOptions{.kernel = Kernel::CatmullRom});
  const auto sphere = AnaSmurf::sphere(Vec3(5.0, 0.0, 0.0), 0.5);
  const auto set = SmurfSet::create({{iso, "ball"}, {sphere, "sphere"}});
  const CurvatureField field = set->curvatureAtScale(0.15), own = iso->curvatureAtScale(0.15);
  ASSERT_TRUE(field);
  const auto onBall = set->firstHit(Ray{Vec3(0.3, 0.2, -3.0), Vec3(0, 0, 1), 0.0, 10.0});
  const auto onMember = iso->firstHit(Ray{Vec3(0.3, 0.2, -3.0), Vec3(0, 0, 1), 0.0, 10.0});
  ASSERT_TRUE(onBall && onMember);
  EXPECT_EQ(set->memberOf(*onBall), 0u);
  EXPECT_EQ(field(*onBall).k1, own(*onMember).k1);
  EXPECT_EQ(field(*onBall).k2, own(*onMember).k2);
  const auto onSphere = set->firstHit(Ray{Vec3(5.0, 0.1, -3.0), Vec3(0, 0, 1), 0.0, 10.0});
  ASSERT_TRUE(onSphere);
  EXPECT_NEAR(field(*onSphere).k1, 2.0, 1e-9);
  EXPECT_FALSE(SmurfSet::create({{sphere, "sphere"}})->curvatureAtScale(0.15));
}

}  // namespace
}  // namespace smurf
