#include "smurf/core/ray.h"

#include <cmath>
#include <sstream>

#include "smurf/core/error.h"

namespace smurf {

namespace {
std::string str(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << '(' << v.x << ", " << v.y << ", " << v.z << ')';
  return s.str();
}
}  // namespace

void validateRay(const Ray& ray) {
  if (!isFinite(ray.origin)) {
    throw InvalidArgument("Ray.origin: must be finite, got " + str(ray.origin));
  }
  if (!isFinite(ray.direction)) {
    throw InvalidArgument("Ray.direction: must be finite, got " + str(ray.direction));
  }
  if (ray.direction == Vec3(0.0)) {
    throw InvalidArgument("Ray.direction: must not be the zero vector");
  }
  if (std::isnan(ray.tMin) || std::isnan(ray.tMax)) {
    throw InvalidArgument("Ray.tMin/tMax: must not be NaN");
  }
  if (ray.tMin > ray.tMax) {
    std::ostringstream s;
    s << "Ray.tMin: must not exceed tMax, got tMin = " << ray.tMin << " > tMax = " << ray.tMax;
    throw InvalidArgument(s.str());
  }
}

}  // namespace smurf
