#pragma once
/// @file
/// Vector types at the smurf interface: double precision everywhere.

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

namespace smurf {

/// A point or vector in world space (double precision; lengths in world units).
using Vec3 = glm::dvec3;

/// True when all three components are finite (no NaN, no infinity).
bool isFinite(const Vec3& v);

/// Some unit vector perpendicular to the unit vector `n` (continuous away from n = -z).
/// Used to build a tangent frame where no preferred direction exists (umbilics).
Vec3 anyPerpendicular(const Vec3& n);

}  // namespace smurf
