// The code example of the README, kept compiling and running by ctest.

#include <smurf/smurf.h>
#include <cstdio>

int main() {
  // Any surface: here an implicit one written as a template, so smurf can evaluate it in
  // interval arithmetic (no root is missed) and differentiate it exactly.
  auto blob = smurf::AnaSmurf::implicit(
      [](const auto& p) { return smurf::pow(p.x, 4) + smurf::sqr(p.y) + smurf::sqr(p.z) - 1.0; },
      smurf::Bounds{smurf::Vec3(-1.1), smurf::Vec3(1.1)});
  smurf::Ray ray{{-3, 0.2, 0.1}, {1, 0, 0}};
  smurf::HitList hits = blob->hitList(ray);                 // every hit, sorted by t
  for (std::size_t i = 0; i < hits.size(); ++i) {
    smurf::SmurfPoint p = blob->point(hits, i);             // computed lazily, once
    smurf::Curvature k = p.curvature();
    std::printf("t=%.15g  n.x=%+.3f  k1=%.4f k2=%.4f\n", hits[i].t, p.normal().x, k.k1, k.k2);
  }
}
