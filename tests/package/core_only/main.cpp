// Uses only the core component: an analytic surface, its hits, normal and curvature.
#include <smurf/analytic/ana_smurf.h>

#include <cmath>
#include <cstdio>

int main() {
  const auto torus = smurf::AnaSmurf::torus(1.0, 0.4);
  const auto p = torus->firstHit(smurf::Ray{smurf::Vec3(-3, 0, 0), smurf::Vec3(1, 0, 0)});
  if (!p || std::fabs(p->curvature().k1 - 2.5) > 1e-9) return 1;
  std::printf("core only ok: k1 = %.12f\n", p->curvature().k1);
  return 0;
}
