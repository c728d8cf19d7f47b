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

// The widest ray packet Embree traverses natively on this processor (16, 8), or 1 for none.
int packetWidth();

// Rays a packet traversal serves well: origins within 1/20 of the mesh size of the first's and
// directions within about 5.7 degrees of it (a camera's neighbouring pixels). Any rays give the
// same answers either way; this decides only the speed.
inline bool coherentRun(const Ray* rays, std::size_t n, double diagonal) {
  const Vec3 d0 = glm::normalize(rays[0].direction);
  const double near = 0.0025 * diagonal * diagonal;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 o = rays[k].origin - rays[0].origin;
    if (glm::dot(o, o) > near || glm::dot(glm::normalize(rays[k].direction), d0) < 0.995) return false;
  }
  return true;
}

// One Embree packet traversal (RTCRayHit8 or RTCRayHit16, N lanes) of rays[0, N), each
// converted as the one-ray path converts it (embreeRay; lanes whose ray misses the box are
// invalid) and numbered by its lane (ray.id), with `ctx` (coherent).
template <class Packet, int N>
void intersectPacket(RTCScene scene, const RayBox& box, const Smurf& mesh, const Ray* rays, RTCIntersectContext& ctx,
                     Packet& p, int* valid) {
  for (int k = 0; k < N; ++k) {
    RTCRayHit one;
    valid[k] = embreeRay(rays[k], box, mesh, one) ? -1 : 0;
    p.ray.org_x[k] = one.ray.org_x;
    p.ray.org_y[k] = one.ray.org_y;
    p.ray.org_z[k] = one.ray.org_z;
    p.ray.dir_x[k] = one.ray.dir_x;
    p.ray.dir_y[k] = one.ray.dir_y;
    p.ray.dir_z[k] = one.ray.dir_z;
    p.ray.tnear[k] = one.ray.tnear;
    p.ray.tfar[k] = one.ray.tfar;
    p.ray.time[k] = one.ray.time;
    p.ray.mask[k] = one.ray.mask;
    p.ray.id[k] = unsigned(k);
    p.ray.flags[k] = one.ray.flags;
    p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if constexpr (N == 16) rtcIntersect16(valid, scene, &ctx, &p);
  else rtcIntersect8(valid, scene, &ctx, &p);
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
