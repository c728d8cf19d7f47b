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


namespace detail {

// The mesh's box as embreeRay needs it, computed once.
struct EmbreeBox {
  Bounds box;           // the mesh's bounds
  Vec3 centre{0.0};
  double pad = 0.0;     // margin around the box (1e-6 of the mesh size)
  double radius = 0.0;  // half the padded box's diagonal
  double nearSq = 0.0;  // (1e6 radius)^2: nearer origins go to Embree as they are

  EmbreeBox() = default;
  EmbreeBox(const Bounds& b, double diagonal)
      : box(b), centre(b.center()), pad(1e-6 * diagonal + 1e-300), radius(0.5 * diagonal + pad),
        nearSq(1e12 * radius * radius) {}
};

// Embree's ray from o along d, from 0 to tfar, in single precision.
inline void setEmbreeRay(RTCRayHit& rh, const Vec3& o, const Vec3& d, float tfar) {
  rh.ray.org_x = float(o.x);
  rh.ray.org_y = float(o.y);
  rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(d.x);
  rh.ray.dir_y = float(d.y);
  rh.ray.dir_z = float(d.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tfar;
}

// The ray as Embree's single-precision traversal sees it, with a little slack at both ends (the
// double-precision refinement decides the open interval (tMin, tMax) exactly). An ordinary
// ray (its start within a million mesh sizes, a direction of ordinary length) goes as it is,
// from ray.at(tMin). Any other is first clipped to the padded box in double precision, with
// a unit direction: Embree refuses coordinates beyond about 1.8e18 (its validity check aborts
// the process), a ray with tMin = -inf has no start, and float cannot hold every direction
// scale. False for a ray that misses the box (nothing to traverse); InvalidArgument for a ray
// from so far away (about 1e12 mesh sizes) that double precision cannot tell where it meets
// the box, or whether.
inline bool embreeRay(const Ray& ray, const EmbreeBox& b, RTCRayHit& rh) {
  rh = RTCRayHit{};
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  const Vec3& d = ray.direction;
  const double dd = glm::dot(d, d);
  if (std::isfinite(ray.tMin) && dd > 1e-20 && dd < 1e20) {
    const Vec3 o = ray.origin + ray.tMin * d;
    if (glm::dot(o - b.centre, o - b.centre) < b.nearSq) {
      const double span = ray.tMax - ray.tMin;
      setEmbreeRay(rh, o, d, std::isfinite(span) ? float(span * (1.0 + 1e-6) + 1e-6) : std::numeric_limits<float>::infinity());
      return true;
    }
  }
  // |d| without overflow or underflow: the largest component times the length of d over it.
  const double m = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  const Vec3 u = d / m;
  const double len = m * glm::length(u);
  const Vec3 dir = u / glm::length(u);
  // The distances along dir where the ray is inside the padded box.
  double s0 = ray.tMin * len, s1 = ray.tMax * len;
  const Vec3 oc = b.centre - ray.origin;
  const double dist = glm::length(oc), unresolved = 1e-15 * dist;
  if (unresolved > 1e-3 * b.radius) {  // nothing computed from the origin resolves the box
    const double along = glm::dot(oc, dir), closest = glm::length(oc - along * dir);
    const double margin = b.radius + unresolved;
    if (closest > margin || along + margin < s0 || along - margin > s1) return false;
    char what[200];
    std::snprintf(what, sizeof what, "PolySmurf: a ray that starts %.3g mesh sizes away is too far for double "
                  "precision to find where it meets the mesh; start it nearer along its direction",
                  dist / (2.0 * b.radius));
    throw InvalidArgument(what);
  }
  for (int a = 0; a < 3; ++a) {
    const double lo = b.box.lo[a] - b.pad, hi = b.box.hi[a] + b.pad;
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
  s0 -= b.pad;  // start a little before the box, end a little after it
  setEmbreeRay(rh, ray.origin + s0 * dir, dir, float((s1 - s0) * (1.0 + 1e-6) + b.pad));
  return true;
}

}  // namespace detail

struct PolySmurf::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  detail::EmbreeBox box;  // what embreeRay needs of the mesh's bounds
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

}  // namespace smurf
