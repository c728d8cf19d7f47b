#pragma once
/// @file
/// The small hit record of the first (hot) phase of a ray cast.

#include <cstdint>

namespace smurf {

/// What a ray cast finds before anything is computed: the ray parameter t and whatever the
/// surface type needs to come back to that point later (the second phase, SmurfPoint).
///
/// Meaning of the fields per surface family:
///   - implicit AnaSmurf: t only (the point is ray.at(t));
///   - parametric AnaSmurf: (u, v) parameters;
///   - meshes: `primitive` = face, (u, v) barycentrics;
///   - stream surfaces: (u, v) = (seed parameter s, time);
///   - a SmurfSet: `member` says which surface of the set was hit.
struct Hit {
  double t = 0.0;
  double u = 0.0;
  double v = 0.0;
  std::uint32_t primitive = 0;
  std::uint32_t member = 0;
};

}  // namespace smurf
