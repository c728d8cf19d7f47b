#pragma once
// What poly_smurf.cpp and poly_batches.cpp share of the Embree side of PolySmurf: the scene,
// a ray in Embree's terms, and one ray's candidate faces.

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "smurf/core/error.h"
#include "smurf/mesh/poly_smurf.h"

namespace smurf {

// The candidate faces of one ray: most rays have a few, kept without allocating.
struct detail::CandidateFaces {
  std::array<std::uint32_t, 32> first;
  std::size_t count = 0;
  std::vector<std::uint32_t> more;
  void push(std::uint32_t f) {
    if (count < first.size()) first[count] = f;
    else more.push_back(f);
    ++count;
  }
  std::uint32_t operator[](std::size_t i) const { return i < first.size() ? first[i] : more[i - first.size()]; }
};

struct PolySmurf::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace detail {

// The ray as Embree's single-precision traversal sees it: clipped in double precision to the
// mesh's box (`box`, padded by `pad`), so that no coordinate Embree gets lies far outside the
// mesh, however far away the ray starts (Embree refuses coordinates beyond about 1.8e18) or
// whether it starts at all (tMin = -inf); with a unit direction, so that no direction scale
// underflows or overflows in float; with a little slack at both ends. The double-precision
// refinement decides the open interval (tMin, tMax) exactly. False for a ray that misses the
// box (nothing to traverse); InvalidArgument for a ray from so far away that double precision
// cannot tell where it meets the box, or whether.
inline bool embreeRay(const Ray& ray, const Bounds& box, double pad, RTCRayHit& rh) {
  rh = RTCRayHit{};
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  // |d| without overflow or underflow: the largest component times the length of d over it.
  const Vec3& d = ray.direction;
  const double m = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  const Vec3 u = d / m;
  const double len = m * glm::length(u);
  const Vec3 dir = u / glm::length(u);
  // The distances along dir where the ray is inside the padded box.
  double s0 = ray.tMin * len, s1 = ray.tMax * len;
  // From far away (about 1e12 mesh sizes), nothing computed from the origin in double places
  // the ray near the box within its size: only a clear miss can be answered; anything else is
  // an error, which beats a wrong answer.
  const Vec3 c = box.center();
  const double radius = 0.5 * glm::length(box.hi - box.lo) + pad;
  const double dist = glm::length(ray.origin - c), unresolved = 1e-15 * dist;
  if (unresolved > 1e-3 * radius) {
    const Vec3 oc = c - ray.origin;
    const double along = glm::dot(oc, dir), closest = glm::length(oc - along * dir);
    const double margin = radius + unresolved;
    if (closest > margin || along + margin < s0 || along - margin > s1) return false;
    char what[160];
    std::snprintf(what, sizeof what, "PolySmurf: a ray that starts %.3g mesh sizes away is too far for double "
                  "precision to find where it meets the mesh; start it nearer along its direction", dist / (2.0 * radius));
    throw InvalidArgument(what);
  }
  for (int a = 0; a < 3; ++a) {
    const double lo = box.lo[a] - pad, hi = box.hi[a] + pad;
    if (dir[a] == 0.0) {
      if (ray.origin[a] < lo || ray.origin[a] > hi) return false;
      continue;
    }
    double ta = (lo - ray.origin[a]) / dir[a], tb = (hi - ray.origin[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    s0 = std::max(s0, ta);
    s1 = std::min(s1, tb);
  }
  if (!(s0 <= s1)) return false;  // misses the box
  s0 -= pad;  // start a little before the box, end a little after it
  const Vec3 o = ray.origin + s0 * dir;
  rh.ray.org_x = float(o.x);
  rh.ray.org_y = float(o.y);
  rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(dir.x);
  rh.ray.dir_y = float(dir.y);
  rh.ray.dir_z = float(dir.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = float((s1 - s0) * (1.0 + 1e-6) + pad);
  return true;
}

}  // namespace detail

}  // namespace smurf
