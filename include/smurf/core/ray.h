#pragma once
/// @file
/// Rays in world space.

#include <limits>

#include "smurf/core/vec.h"

namespace smurf {

/// A ray origin + t * direction. Hits are reported for t in the open interval (tMin, tMax).
/// The direction need not be unit length: t is measured in multiples of it, so with a unit
/// direction t is the distance in world units.
struct Ray {
  Vec3 origin{0.0};
  Vec3 direction{0.0, 0.0, 1.0};
  double tMin = 0.0;
  double tMax = std::numeric_limits<double>::infinity();

  /// The point at parameter t.
  Vec3 at(double t) const { return origin + t * direction; }
};

/// Throws InvalidArgument when the ray cannot be cast: a NaN or infinite origin, a zero,
/// NaN or infinite direction, a NaN bound, or tMin > tMax. Every Smurf query calls this
/// once per ray, before any work.
void validateRay(const Ray& ray);

}  // namespace smurf
