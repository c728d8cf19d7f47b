#pragma once
// Rays whose numbers are not ordinary: far origins, tiny or huge directions, open starts.
// The one place that decides whether a ray goes to a surface family as it is, and that
// re-expresses it near the surface when it does not (Smurf's queries; PolySmurf's conversion to
// Embree's single precision).

#include <cmath>
#include <optional>

#include "smurf/core/bounds.h"
#include "smurf/core/ray.h"

namespace smurf {
class Smurf;
}

namespace smurf::detail {

// A surface's box as the ray framing needs it, computed once per surface: padded by 1e-6 of
// its diagonal, so that a hit on the box's faces (a flat surface's box has no thickness) is
// inside it.
struct RayBox {
  Bounds box;           // the surface's bounds (unpadded)
  Vec3 centre{0.0};
  double pad = 0.0;     // margin around the box
  double radius = 0.0;  // half the padded box's diagonal
  double nearSq = -1.0; // (16 radius)^2: nearer starts are ordinary; -1: no finite box
  RayBox() = default;
  explicit RayBox(const Bounds& b);
  // False for an empty or unbounded box: nothing to frame rays against.
  bool finite() const { return nearSq >= 0.0; }
};

// validateRay's test of a ray that passes, in one branch and inline for the queries: x - x is
// 0 for a finite x and NaN otherwise, and a comparison with a NaN bound is false. (The library
// is not built with -ffast-math, which would fold x - x.)
inline bool castable(const Ray& ray) {
  const Vec3& o = ray.origin;
  const Vec3& d = ray.direction;
  const double finite = (o.x - o.x) + (o.y - o.y) + (o.z - o.z) + (d.x - d.x) + (d.y - d.y) + (d.z - d.z);
  return finite == 0.0 && (d.x != 0.0 || d.y != 0.0 || d.z != 0.0) && ray.tMin <= ray.tMax;
}

// validateRay, with the test of a ray that passes inline.
inline void checkRay(const Ray& ray) {
  if (!castable(ray)) validateRay(ray);
}

// True for a ray whose numbers every family takes as they are: a finite tMin, a direction whose
// squared length is in (1e-20, 1e20) and a start ray.at(tMin) within 16 box radii of the box's
// centre (from farther away, a position o + t d computed from the start carries its rounding,
// about 1e-16 of the distance, into every hit). Always true for a box that is not finite().
inline bool ordinaryRay(const Ray& ray, const RayBox& b) {
  if (!b.finite()) return true;
  const Vec3& d = ray.direction;
  const double dd = d.x * d.x + d.y * d.y + d.z * d.z;
  if (!(std::isfinite(ray.tMin) && dd > 1e-20 && dd < 1e20)) return false;
  const Vec3 o = ray.origin + ray.tMin * d - b.centre;
  return o.x * o.x + o.y * o.y + o.z * o.z < b.nearSq;
}

// The ray's line inside the padded box: the direction scaled by a power of two 2^exponent
// (exactly, so the line is the caller's) to a largest component in [1, 2), and the span
// [enter, leave] in units of that direction from ray.origin, clipped to [tMin, tMax] scaled
// alike. A distance s in those units is the caller's t = ldexp(s, exponent).
struct BoxSpan {
  Vec3 direction{0.0};  // ldexp(ray.direction, exponent)
  int exponent = 0;
  double enter = 0.0, leave = 0.0;
};

// The span of a valid ray inside a finite box; nothing when the ray misses it. Throws
// InvalidArgument (naming the surface `who`) for a ray that starts so far away (about 1e12 box
// sizes) that double precision cannot tell where it meets the box, unless it clearly misses it.
std::optional<BoxSpan> clipToBox(const Ray& ray, const RayBox& box, const Smurf& who);

// A ray re-expressed near a box for a surface family: `local` starts just before the padded
// box, along BoxSpan::direction, and covers the caller's (tMin, tMax) inside the box. A hit at
// local t is at the caller's t = userT(local t); `local.at(t)` is its position (from an origin
// near the surface, so that the position is as exact as the surface can make it).
struct RayFrame {
  Ray local;
  double shift = 0.0;  // the local origin is the caller's at shift (in units of local.direction)
  int exponent = 0;    // BoxSpan::exponent
  double userT(double t) const { return std::ldexp(shift + t, exponent); }
};

// The frame of a valid ray against a finite box; nothing when the ray misses the box. Throws
// like clipToBox.
std::optional<RayFrame> frameRay(const Ray& ray, const RayBox& box, const Smurf& who);

}  // namespace smurf::detail
