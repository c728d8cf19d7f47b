#include "smurf/core/ray.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "ray_frame.h"
#include "smurf/core/error.h"
#include "smurf/core/smurf.h"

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
  if (detail::castable(ray)) return;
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

namespace detail {

namespace {
// |v| without overflow or underflow: its largest component times the length of v over it.
double safeLength(const Vec3& v) {
  const double m = std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
  if (m == 0.0 || !std::isfinite(m)) return m;
  return m * glm::length(v / m);
}
}  // namespace

RayBox::RayBox(const Bounds& b) : box(b) {
  if (b.empty() || !isFinite(b.lo) || !isFinite(b.hi)) return;
  const double diagonal = b.diagonal();
  if (!std::isfinite(diagonal)) return;
  centre = b.center();
  pad = 1e-6 * diagonal + 1e-300;
  radius = 0.5 * diagonal + pad;
  nearSq = 256.0 * radius * radius;
}

std::optional<BoxSpan> clipToBox(const Ray& ray, const RayBox& b, const Smurf& who) {
  BoxSpan span;
  const Vec3& d = ray.direction;
  const double m = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  int e = 0;
  std::frexp(m, &e);  // m = f 2^e, f in [0.5, 1)
  span.exponent = 1 - e;
  span.direction = Vec3(std::ldexp(d.x, span.exponent), std::ldexp(d.y, span.exponent),
                        std::ldexp(d.z, span.exponent));
  span.enter = std::ldexp(ray.tMin, -span.exponent);
  span.leave = std::ldexp(ray.tMax, -span.exponent);
  const double unit = glm::length(span.direction);  // in [1, 2 sqrt 3)
  const Vec3 oc = b.centre - ray.origin;
  const double dist = safeLength(oc), unresolved = 1e-15 * dist;
  if (!(unresolved <= 1e-3 * b.radius)) {  // nothing computed from the origin resolves the box
    const Vec3 u = span.direction / unit;
    const double along = glm::dot(oc, u), closest = safeLength(oc - along * u);
    const double margin = b.radius + unresolved;
    if (closest > margin || along + margin < span.enter * unit || along - margin > span.leave * unit) {
      return std::nullopt;
    }
    char what[160];
    std::snprintf(what, sizeof what, ": a ray that starts %.3g surface sizes away is too far for double "
                  "precision to find where it meets the surface; start it nearer along its direction",
                  dist / (2.0 * b.radius));
    throw InvalidArgument(who.describe() + what);
  }
  for (int a = 0; a < 3; ++a) {
    const double lo = b.box.lo[a] - b.pad, hi = b.box.hi[a] + b.pad;
    if (span.direction[a] == 0.0) {
      if (ray.origin[a] < lo || ray.origin[a] > hi) return std::nullopt;
      continue;
    }
    double ta = (lo - ray.origin[a]) / span.direction[a], tb = (hi - ray.origin[a]) / span.direction[a];
    if (ta > tb) std::swap(ta, tb);
    span.enter = std::max(span.enter, ta);
    span.leave = std::min(span.leave, tb);
  }
  if (!(span.enter <= span.leave)) return std::nullopt;  // misses the box
  return span;
}

std::optional<RayFrame> frameRay(const Ray& ray, const RayBox& b, const Smurf& who) {
  const auto span = clipToBox(ray, b, who);
  if (!span) return std::nullopt;
  RayFrame f;
  f.exponent = span->exponent;
  f.shift = span->enter - b.pad;  // start a little before the box
  f.local.origin = ray.origin + f.shift * span->direction;
  f.local.direction = span->direction;
  f.local.tMin = std::max(0.0, std::ldexp(ray.tMin, -span->exponent) - f.shift);
  f.local.tMax = std::min(std::ldexp(ray.tMax, -span->exponent), span->leave + b.pad) - f.shift;
  return f;
}

}  // namespace detail

}  // namespace smurf
