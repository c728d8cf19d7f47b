#pragma once
/// @file
/// SmurfPoint: the lazily filled second phase of a query, and the Quantity flags it takes.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>

#include "smurf/core/curvature.h"
#include "smurf/core/hit.h"
#include "smurf/core/ray.h"

namespace smurf {

class Smurf;

/// A quantity a SmurfPoint can compute; combine with `|` into Quantities.
enum class Quantity : std::uint8_t {
  Position = 1u << 0,   ///< world-space position
  Normal = 1u << 1,     ///< unit outward normal (needs Position)
  Curvature = 1u << 2,  ///< principal curvatures and directions (needs Normal)
};

/// A set of Quantity flags: `Quantity::Normal | Quantity::Curvature`.
class Quantities {
 public:
  constexpr Quantities() = default;
  constexpr Quantities(Quantity q) : bits_(static_cast<std::uint8_t>(q)) {}  // NOLINT: implicit by design
  /// Every quantity.
  static constexpr Quantities all() { return fromBits(0x7); }

  constexpr bool contains(Quantity q) const { return (bits_ & static_cast<std::uint8_t>(q)) != 0; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr Quantities operator|(Quantities o) const { return fromBits(bits_ | o.bits_); }
  constexpr Quantities operator&(Quantities o) const { return fromBits(bits_ & o.bits_); }
  /// The quantities of this set that are not in `o`.
  constexpr Quantities without(Quantities o) const { return fromBits(bits_ & ~o.bits_); }
  constexpr Quantities& operator|=(Quantities o) { return *this = *this | o; }
  constexpr bool operator==(const Quantities&) const = default;

 private:
  static constexpr Quantities fromBits(unsigned b) {
    Quantities q;
    q.bits_ = static_cast<std::uint8_t>(b & 0x7u);
    return q;
  }
  std::uint8_t bits_ = 0;
};
constexpr Quantities operator|(Quantity a, Quantity b) { return Quantities(a) | Quantities(b); }

/// A point on a surface whose properties are computed on first request and then kept.
///
/// Only surfaces make SmurfPoints (Smurf::firstHit, point, pointAt, step, and the families'
/// own queries). A SmurfPoint holds shared ownership of the surface that made it, so it stays
/// valid after every other reference to the surface is gone. Asking for curvature pulls in
/// the normal it needs; nothing is computed that nobody asked for, and nothing twice.
///
/// Like the Smurf hierarchy it mirrors, each surface family keeps its own typed per-point
/// record inside the point (gradient and Hessian for implicit and iso-surfaces, partial
/// derivatives for parametric surfaces; a mesh point needs nothing beyond its hit); it has no
/// heap memory of its own.
///
/// Undefined quantities: at a singular point (zero gradient, degenerate parameterisation) the
/// normal is undefined: normalDefined() is false and normal() returns NaNs; the curvature
/// then has Curvature::defined false. Neither is ever reported as a zero vector.
///
/// @warning position(), normal(), curvature() and prefetch() are const but fill the point's
/// caches: calling them on one SmurfPoint from two threads at once is a data race. Give each
/// thread its own copy (copies carry what was already computed, and share the surface).
class SmurfPoint {
 public:
  /// World-space position.
  Vec3 position() const {
    if (!ready_.contains(Quantity::Position)) ensure(Quantity::Position);
    return position_;
  }
  /// Unit outward normal (see the surface type for which side is inside); NaNs where the
  /// normal is undefined (normalDefined()).
  Vec3 normal() const {
    if (!ready_.contains(Quantity::Normal)) ensure(Quantity::Normal);
    return normal_;
  }
  /// False where the surface has no normal at this point (computes it if needed).
  bool normalDefined() const;
  /// Principal curvatures and directions (DESIGN.md's sign convention); Curvature::defined
  /// is false where they are undefined, Curvature::umbilic where the directions are arbitrary.
  Curvature curvature() const;
  /// Computes several quantities at once (a family may share work between them).
  void prefetch(Quantities wanted) const;

  /// True when `q` has already been computed (for tests and diagnostics).
  bool has(Quantity q) const { return ready_.contains(q); }
  /// The hit record the point was made from (t, and the family's (u, v), face, member).
  const Hit& hit() const { return hit_; }
  /// The surface that made this point.
  const Smurf& surface() const { return *surface_; }
  /// Shared ownership of that surface.
  const std::shared_ptr<const Smurf>& surfacePtr() const { return surface_; }

  /// Only surfaces hold this key; it lets them make a point in place (inside a
  /// std::optional, without a copy of its caches), which a private constructor cannot.
  class Key {
    Key() = default;
    friend class Smurf;
  };
  SmurfPoint(Key, std::shared_ptr<const Smurf> surface, const Ray& ray, const Hit& hit)
      : SmurfPoint(std::move(surface), ray, hit.t, hit) {}

 private:
  friend class Smurf;  // surfaces make points and fill their caches

  /// The largest per-family record a point holds (Smurf::pointData checks at compile time).
  static constexpr std::size_t kDataBytes = 128;

  SmurfPoint(std::shared_ptr<const Smurf> surface, const Ray& ray, const Hit& hit)
      : SmurfPoint(std::move(surface), ray, hit.t, hit) {}
  // A point found along `ray` at its parameter rayT, reported to the caller as `hit` (whose t
  // is on the caller's own ray: Smurf re-expresses rays with extreme numbers near the surface).
  SmurfPoint(std::shared_ptr<const Smurf> surface, const Ray& ray, double rayT, const Hit& hit)
      : surface_(std::move(surface)), origin_(ray.origin), direction_(ray.direction), hit_(hit), rayT_(rayT) {}
  SmurfPoint(std::shared_ptr<const Smurf> surface, const Vec3& position, const Hit& hit);
  void ensure(Quantities wanted) const;

  std::shared_ptr<const Smurf> surface_;
  Vec3 origin_;     // of the ray that found the point (the position itself otherwise)
  Vec3 direction_;  // of that ray (zero otherwise)
  Hit hit_;
  double rayT_ = 0.0;  // the point's parameter on that ray (hit_.t unless the ray was reframed)
  mutable Quantities ready_;
  mutable bool normalDefined_ = true;
  mutable Vec3 position_{0.0};
  mutable Vec3 normal_{0.0};
  mutable Curvature curvature_{};
  alignas(8) mutable std::byte data_[kDataBytes]{};
};

}  // namespace smurf
