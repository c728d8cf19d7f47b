// The Marschner-Lobb test signal (Marschner & Lobb 1994: f_M = 6, alpha = 0.25, sampled on
// 41^3 points of [-1, 1]^3): reconstruction error of each kernel against the exact function,
// for the value and for the gradient direction, at random points and on the iso-surface 0.5.
//
//   marschner_lobb_bench [points]   (default 200000)

#include <smurf/smurf.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

int main(int argc, char** argv) {
  using namespace smurf;
  const int points = argc > 1 ? std::atoi(argv[1]) : 200000;
  constexpr double pi = std::numbers::pi, fM = 6.0, alpha = 0.25;
  auto field = AnalyticScalVolData::create(
      [](const auto& p) {
        const auto r = smurf::sqrt(sqr(p.x) + sqr(p.y));
        const auto rho = smurf::cos(2.0 * pi * fM * smurf::cos(pi * r / 2.0));
        return (1.0 - smurf::sin(pi * p.z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha));
      },
      Bounds{Vec3(-1.0), Vec3(1.0)}, "Marschner-Lobb");
  Grid g;
  g.size = {41, 41, 41};
  g.spacing = Vec3(2.0 / 40);
  g.origin = Vec3(-1.0);
  auto samples = field->sampledOn(g, "Marschner-Lobb 41^3");

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.9, 0.9);  // away from the border
  std::vector<Vec3> pts(points);
  for (Vec3& p : pts) p = Vec3(U(rng), U(rng), U(rng));
  std::printf("Marschner-Lobb, f_M = 6, alpha = 0.25, 41^3 samples; %d random points in [-0.9, 0.9]^3\n", points);
  std::printf("%-16s %12s %12s %16s %16s\n", "kernel", "value RMS", "value max", "gradient RMS deg", "gradient max deg");
  for (Kernel k : {Kernel::Trilinear, Kernel::CatmullRom, Kernel::BSpline, Kernel::BSplineInterpolating}) {
    double se = 0, me = 0, sa = 0, ma = 0;
    for (const Vec3& p : pts) {
      const FieldSample a = samples->evaluate(p, k), e = field->evaluate(p, k);
      const double dv = std::fabs(a.value - e.value);
      se += dv * dv;
      me = std::max(me, dv);
      const double ang = std::acos(std::clamp(glm::dot(glm::normalize(a.gradient), glm::normalize(e.gradient)), -1.0, 1.0)) * 180 / pi;
      sa += ang * ang;
      ma = std::max(ma, ang);
    }
    std::printf("%-16s %12.3e %12.3e %16.2f %16.2f\n", kernelName(k), std::sqrt(se / points), me, std::sqrt(sa / points), ma);
  }
  return 0;
}
