#include "smurf/core/vec.h"

#include <cmath>

namespace smurf {

bool isFinite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Vec3 anyPerpendicular(const Vec3& n) {
  // Frisvad-style branchless basis (Duff et al. 2017 "Building an Orthonormal Basis,
  // Revisited"): continuous and exactly unit for unit n.
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  return Vec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
}

}  // namespace smurf
