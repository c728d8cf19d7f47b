#pragma once
/// @file
/// SmurfPoint: the lazily filled second phase of a query.

#include <array>
#include <cstdint>

#include "smurf/core/curvature.h"
#include "smurf/core/hit.h"
#include "smurf/core/ray.h"

namespace smurf {

class Smurf;

/// Quantities a SmurfPoint can hold; combine with `|` for SmurfPoint::prefetch.
enum class Quantity : std::uint8_t {
  Position = 1u << 0,   ///< world-space position
  Normal = 1u << 1,     ///< unit outward normal (needs Position)
  Curvature = 1u << 2,  ///< principal curvatures and directions (needs Normal)
  Derivatives1 = 1u << 3,  ///< surface-specific first derivatives (in Memory)
  Derivatives2 = 1u << 4,  ///< surface-specific second derivatives (in Memory)
};
using Quantities = std::uint8_t;
constexpr Quantities operator|(Quantity a, Quantity b) {
  return static_cast<Quantities>(static_cast<Quantities>(a) | static_cast<Quantities>(b));
}
constexpr Quantities operator|(Quantities a, Quantity b) {
  return static_cast<Quantities>(a | static_cast<Quantities>(b));
}
constexpr Quantities bit(Quantity q) { return static_cast<Quantities>(q); }

/// A point on a surface whose properties are computed on first request and then kept.
///
/// A SmurfPoint is a small value (no heap memory) owned by one thread. It refers to the
/// surface it came from, which must outlive it. Asking for curvature pulls in the normal
/// it needs; nothing is computed that nobody asked for, and nothing is computed twice.
///
/// Like the Smurf hierarchy it mirrors, each surface family keeps its own per-point memory
/// in `Memory` (documented by the family: gradient and Hessian for implicit and iso
/// surfaces, partial derivatives for parametric surfaces, face data for meshes).
///
/// @warning Not safe to share between threads while it is being filled (its caches are
/// mutable); copy it instead — copies carry what was already computed.
class SmurfPoint {
 public:
  /// Per-point memory of the surface family: five vectors and two scalars whose meaning
  /// the family defines.
  struct Memory {
    std::array<Vec3, 5> vec{};
    std::array<double, 2> scalar{};
  };

  /// A point found by a ray cast (position is ray.at(hit.t) unless the family refines it).
  SmurfPoint(const Smurf& surface, const Ray& ray, const Hit& hit);
  /// A point at a known position (e.g. the result of Smurf::step).
  SmurfPoint(const Smurf& surface, const Vec3& position, const Hit& hit);

  /// World-space position.
  Vec3 position() const;
  /// Unit outward normal (see the surface type for which side is inside).
  Vec3 normal() const;
  /// Principal curvatures and directions (DESIGN.md's sign convention).
  Curvature curvature() const;
  /// Computes several quantities at once (a family may share work between them).
  void prefetch(Quantities wanted) const;

  /// True when `q` has already been computed (for tests and diagnostics).
  bool has(Quantity q) const { return (ready_ & bit(q)) != 0; }
  const Hit& hit() const { return hit_; }
  const Ray& ray() const { return ray_; }
  const Smurf& surface() const { return *surface_; }

 private:
  friend class Smurf;  // families fill the caches through Smurf's protected accessors
  void ensure(Quantities wanted) const;

  const Smurf* surface_;
  Ray ray_;
  Hit hit_;
  mutable Quantities ready_ = 0;
  mutable Vec3 position_{0.0};
  mutable Vec3 normal_{0.0};
  mutable Curvature curvature_{};
  mutable Memory memory_{};
};

}  // namespace smurf
