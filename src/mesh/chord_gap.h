#pragma once
// How far a smooth surface bulges out of a mesh edge whose ends lie on it: about h theta / 8
// for an edge of length h whose vertex normals differ by theta (the sagitta of a circular arc
// through the ends with those normals). Stream surfaces' shells and smooth silhouettes' probes
// are sized by it.

#include <algorithm>
#include <cmath>

#include "smurf/core/vec.h"

namespace smurf::detail {

inline double chordGap(const Vec3& a, const Vec3& b, const Vec3& na, const Vec3& nb) {
  return glm::length(b - a) * std::acos(std::clamp(glm::dot(na, nb), -1.0, 1.0)) / 8.0;
}

}  // namespace smurf::detail
