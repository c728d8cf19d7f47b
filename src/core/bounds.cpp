#include "smurf/core/bounds.h"

#include <algorithm>
#include <cmath>

namespace smurf {

double Bounds::diagonal() const { return empty() ? 0.0 : glm::length(hi - lo); }

bool Bounds::contains(const Vec3& p) const {
  return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z &&
         p.z <= hi.z;
}

Bounds Bounds::merged(const Bounds& other) const {
  return Bounds{glm::min(lo, other.lo), glm::max(hi, other.hi)};
}

Bounds Bounds::padded(double margin) const {
  return Bounds{lo - Vec3(margin), hi + Vec3(margin)};
}

std::optional<std::pair<double, double>> Bounds::clip(const Ray& ray) const {
  if (empty()) return std::nullopt;
  double t0 = ray.tMin;
  double t1 = ray.tMax;
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin[a];
    const double d = ray.direction[a];
    if (d == 0.0) {
      if (o < lo[a] || o > hi[a]) return std::nullopt;
      continue;
    }
    const double inv = 1.0 / d;
    double tn = (lo[a] - o) * inv;
    double tf = (hi[a] - o) * inv;
    if (tn > tf) std::swap(tn, tf);
    t0 = std::max(t0, tn);
    t1 = std::min(t1, tf);
    if (t0 > t1) return std::nullopt;
  }
  return std::make_pair(t0, t1);
}

}  // namespace smurf
