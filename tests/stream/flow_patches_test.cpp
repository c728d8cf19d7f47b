// The stream surface's patches (src/stream/flow_patches.h): x(s, t) and dx/ds from strips of
// pre-integrated streamlines against the closed-form helicoid and against integration from
// the seed curve on the ABC flow, and the same answers whatever order (or thread) built them.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <thread>

#include "../../src/stream/flow_patches.h"
#include "smurf/smurf.h"

namespace smurf {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<VectVolData> screw() {
  return VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(0.2)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 3)}, "screw");
}

std::vector<std::pair<double, double>> randomParameters(int count, double maxTime, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<std::pair<double, double>> out;
  for (int i = 0; i < count; ++i) out.emplace_back(U(rng), maxTime * U(rng));
  return out;
}

// The helicoid x(s, t) = (r cos t, r sin t, 0.2 t), r = 0.5 + s, is linear in s: one strip of
// degree 2 (three streamlines and two checks) answers everywhere, as close to the closed form
// as the integration itself (1.2e-9 in docs/benchmarks.md's table at this tolerance).
TEST(FlowPatches, HelicoidAgreesWithItsClosedForm) {
  const auto field = screw();
  const SeedCurve seed = SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1.5, 0, 0));
  const detail::FlowPatches patches(*field, seed.at, 2 * kPi, IntegrationOptions{});
  double worst = 0.0, worstTangent = 0.0;
  for (const auto& [s, t] : randomParameters(3000, 2 * kPi, 1)) {
    const auto p = patches.at(s, t);
    ASSERT_TRUE(p) << "s " << s << " t " << t;
    const double r = 0.5 + s;
    worst = std::max(worst, glm::length(p->x - Vec3(r * std::cos(t), r * std::sin(t), 0.2 * t)));
    worstTangent = std::max(worstTangent, glm::length(p->dxds - Vec3(std::cos(t), std::sin(t), 0.0)));
  }
  std::printf("helicoid patches: %zu strips, %zu streamlines; x off by %.2e, dx/ds by %.2e\n", patches.stripsBuilt(),
              patches.linesIntegrated(), worst, worstTangent);
  EXPECT_EQ(patches.stripsBuilt(), 1u);
  EXPECT_EQ(patches.linesIntegrated(), 5u);  // degree 2 (linear in s): three nodes and two checks
  EXPECT_LT(worst, 3e-9);
  EXPECT_LT(worstTangent, 1e-9);  // 4.6e-11 measured: degree 2 is exact in s, the rest is the integration
  // Nothing outside the parameter range.
  EXPECT_FALSE(patches.at(-1e-9, 1.0));
  EXPECT_FALSE(patches.at(1.0 + 1e-9, 1.0));
  EXPECT_FALSE(patches.at(0.5, -1e-9));
  EXPECT_FALSE(patches.at(0.5, 2 * kPi * (1.0 + 1e-9)));
  EXPECT_FALSE(patches.at(std::nan(""), 1.0));
  EXPECT_FALSE(patches.at(0.5, std::nan("")));
}

// The ABC flow stretches its time lines: strips are halved where the checks fail, and many of
// the seed's streamlines leave the domain before t = 4. Against the integration from the seed
// (pointAt's, with the flow map's derivative): x within twice the integration's tolerance (the
// checks hold it to one at their states; the worst measured between them is 0.90), and where
// the integration reaches t the patches answer but for a few. dx/ds (the derivative of the
// interpolant, which amplifies the integration's noise in narrow strips) within 1e-7 relative
// everywhere (3.1e-8 measured), and within ten times kTangentTolerance where the checks held it
// to that (6.3 times measured: the error between the checks grows past theirs, and the reference,
// the integrated derivative, is itself about 1e-9 off).
TEST(FlowPatches, AbcFlowAgreesWithIntegrationFromTheSeed) {
  const auto field = VectVolData::builtin("abc");
  const SeedCurve seed = SeedCurve::line(Vec3(2, 3, 2), Vec3(4, 3, 2));
  const IntegrationOptions o;
  const detail::FlowPatches patches(*field, seed.at, 4.0, o);
  const double tolerance = o.tolerance * field->bounds().diagonal();
  double worst = 0.0, worstTangent = 0.0, worstChecked = 0.0;
  int reached = 0, unanswered = 0, beyond = 0, checked = 0;
  for (const auto& [s, t] : randomParameters(2000, 4.0, 2)) {
    const auto p = patches.at(s, t);
    const double h = 1e-5;
    const Vec3 w0 = (seed.at(s + h) - seed.at(s - h)) / (2 * h);
    const FlowEndDerivative e = advectWithDerivative(*field, seed.at(s), w0, t, o);
    if (e.end.stop != StopReason::Time) {
      beyond += bool(p);
      continue;
    }
    ++reached;
    if (!p) {
      ++unanswered;
      continue;
    }
    worst = std::max(worst, glm::length(p->x - e.end.position));
    const double tangentError = glm::length(p->dxds - e.derivative) / glm::length(e.derivative);
    worstTangent = std::max(worstTangent, tangentError);
    if (p->tangentChecked) {
      ++checked;
      worstChecked = std::max(worstChecked, tangentError);
    }
  }
  std::printf("ABC patches: %zu strips, %zu streamlines (%.1f MB of states); %d of %d reached points answered "
              "elsewhere, %d answered past a streamline's end; x off by %.2f tolerances, dx/ds by %.2e relative, by "
              "%.2e where checked (%d points)\n",
              patches.stripsBuilt(), patches.linesIntegrated(), 1e-6 * double(patches.bytesKept()), unanswered, reached,
              beyond, worst / tolerance, worstTangent, worstChecked, checked);
  EXPECT_GT(reached, 400);
  EXPECT_LT(unanswered, reached / 100);  // 1 of 891 measured
  EXPECT_EQ(beyond, 0);
  EXPECT_LT(worst, 2.0 * tolerance);
  EXPECT_LT(worstTangent, 1e-7);
  EXPECT_GT(checked, reached / 2);
  EXPECT_LT(worstChecked, 10.0 * detail::FlowPatches::kTangentTolerance);
}

// Which strip answers depends on (s, t) alone: patches built in another order, or by two threads
// at once, give the same bits.
TEST(FlowPatches, AnswersDoNotDependOnTheOrderOfBuilding) {
  const auto field = VectVolData::builtin("abc");
  const SeedCurve seed = SeedCurve::line(Vec3(2, 3, 2), Vec3(4, 3, 2));
  const auto points = randomParameters(3000, 4.0, 3);
  auto answers = [&](const detail::FlowPatches& p, std::size_t from, std::size_t step, std::vector<double>& out) {
    for (std::size_t i = from; i < points.size(); i += step) {
      const auto a = p.at(points[i].first, points[i].second);
      const double v[7] = {a ? 1.0 : 0.0, a ? a->x.x : 0, a ? a->x.y : 0, a ? a->x.z : 0,
                           a ? a->dxds.x : 0, a ? a->dxds.y : 0, a ? a->dxds.z : 0};
      std::memcpy(&out[7 * i], v, sizeof v);
    }
  };
  std::vector<double> forward(7 * points.size()), threaded(7 * points.size()), reversed(7 * points.size());
  {
    const detail::FlowPatches p(*field, seed.at, 4.0, IntegrationOptions{});
    answers(p, 0, 1, forward);
  }
  {
    const detail::FlowPatches p(*field, seed.at, 4.0, IntegrationOptions{});
    std::thread other([&] { answers(p, 1, 2, threaded); });
    answers(p, 0, 2, threaded);
    other.join();
  }
  {
    const detail::FlowPatches p(*field, seed.at, 4.0, IntegrationOptions{});
    std::vector<std::pair<double, double>> back(points.rbegin(), points.rend());
    for (std::size_t i = 0; i < back.size(); ++i) (void)p.at(back[i].first, back[i].second);  // build in reverse
    answers(p, 0, 1, reversed);
  }
  EXPECT_EQ(std::memcmp(forward.data(), threaded.data(), forward.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(forward.data(), reversed.data(), forward.size() * sizeof(double)), 0);
}

}  // namespace
}  // namespace smurf
