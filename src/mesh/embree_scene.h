#pragma once
// What poly_smurf.cpp and poly_batches.cpp share of the Embree side of PolySmurf: the scene,
// a ray in Embree's terms, and one ray's candidate faces.

#include <embree3/rtcore.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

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

// The ray as Embree's single-precision traversal sees it.
inline RTCRayHit embreeRay(const Ray& ray) {
  // Embree sees the ray from tMin on (it needs tnear >= 0) with a little slack at both ends;
  // the double-precision refinement decides the open interval (tMin, tMax) exactly.
  const double t0 = std::isfinite(ray.tMin) ? ray.tMin : 0.0;
  const Vec3 o = ray.origin + t0 * ray.direction;
  RTCRayHit rh{};
  rh.ray.org_x = float(o.x);
  rh.ray.org_y = float(o.y);
  rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(ray.direction.x);
  rh.ray.dir_y = float(ray.direction.y);
  rh.ray.dir_z = float(ray.direction.z);
  rh.ray.tnear = 0.0f;
  const double span = ray.tMax - t0;
  rh.ray.tfar = std::isfinite(span) ? float(span * (1.0 + 1e-6) + 1e-6) : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xffffffffu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace detail

}  // namespace smurf
