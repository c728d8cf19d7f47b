#pragma once
// Shared by the mesh benchmarks: curvature errors against a reference mesh's closed forms,
// and best-of-n timing.

#include <smurf/mesh/reference_meshes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

namespace smurf::bench {

struct Errors {
  double rms = 0.0, max = 0.0, dirDeg = 0.0;
  double perSecond = 0.0;
};

// Errors of estimated curvatures against the reference (boundary vertices included: their
// estimate is what a user gets).
inline Errors compare(const ReferenceMesh& ref, const std::vector<Curvature>& est, double seconds) {
  Errors e;
  double se = 0.0;
  const double scale = ref.maxAbsCurvature;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Curvature &k = est[i], &x = ref.curvature[i];
    const double e1 = (k.k1 - x.k1) / scale, e2 = (k.k2 - x.k2) / scale;
    se += e1 * e1 + e2 * e2;
    e.max = std::max({e.max, std::fabs(e1), std::fabs(e2)});
    if (std::fabs(x.k1 - x.k2) > 0.1 * scale && k.dir1 != Vec3(0.0)) {  // (VTK gives no directions)
      const double c = std::min(1.0, std::fabs(glm::dot(k.dir1, x.dir1)));
      e.dirDeg = std::max(e.dirDeg, std::acos(c) * 180.0 / 3.14159265358979323846);
    }
  }
  e.rms = std::sqrt(se / (2.0 * double(est.size())));
  e.perSecond = double(est.size()) / seconds;
  return e;
}

template <class F>
double bestSeconds(F&& f, int passes) {
  double best = 1e300;
  for (int p = 0; p < passes; ++p) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace smurf::bench
