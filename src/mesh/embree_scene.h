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

#include "../core/ray_frame.h"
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

// The process's Embree device, made on first use; Error when Embree cannot make one.
RTCDevice sharedEmbreeDevice();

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
// ray (detail::ordinaryRay: its start within 16 mesh sizes, a direction of ordinary
// length) goes as it is, from ray.at(tMin). Any other is first framed near the padded box in
// double precision (detail::frameRay): Embree refuses coordinates beyond about 1.8e18 (its
// validity check aborts the process), a ray with tMin = -inf has no start, and float cannot
// hold every direction scale. Smurf's queries frame such rays before they get here; this is
// for rays that are ordinary for a larger surface (a SmurfSet holding the mesh). False for a
// ray that misses the box (nothing to traverse); InvalidArgument for a ray from so far away
// (about 1e12 mesh sizes) that double precision cannot tell where it meets the box, or whether.
inline bool embreeRay(const Ray& ray, const RayBox& b, const Smurf& mesh, RTCRayHit& rh) {
  rh = RTCRayHit{};
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  if (!b.finite()) return false;  // no faces
  if (ordinaryRay(ray, b)) {
    const double span = ray.tMax - ray.tMin;
    setEmbreeRay(rh, ray.at(ray.tMin), ray.direction,
                 std::isfinite(span) ? float(span * (1.0 + 1e-6) + 1e-6) : std::numeric_limits<float>::infinity());
    return true;
  }
  const auto frame = frameRay(ray, b, mesh);
  if (!frame) return false;  // misses the box
  setEmbreeRay(rh, frame->local.origin, frame->local.direction, float(frame->local.tMax * (1.0 + 1e-6) + b.pad));
  return true;
}

}  // namespace detail

struct PolySmurf::Embree {
  RTCScene scene = nullptr;  // on detail::sharedEmbreeDevice()
  detail::RayBox box;        // what embreeRay needs of the mesh's bounds
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
  }
};

}  // namespace smurf
