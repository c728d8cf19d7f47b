#pragma once
/// @file
/// Axis-aligned boxes in world space.

#include <optional>
#include <utility>

#include "smurf/core/ray.h"

namespace smurf {

/// An axis-aligned box [lo, hi] in world space. A default box is empty.
struct Bounds {
  Vec3 lo{std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity()};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  Vec3 center() const { return 0.5 * (lo + hi); }
  Vec3 extent() const { return hi - lo; }
  /// Length of the diagonal (0 for an empty box).
  double diagonal() const;
  bool contains(const Vec3& p) const;
  /// The smallest box holding this one and `other`.
  Bounds merged(const Bounds& other) const;
  /// The box grown by `margin` on every side.
  Bounds padded(double margin) const;

  /// The parameter range [t0, t1] of `ray` inside the box, clipped to [tMin, tMax]
  /// (slab test, robust to zero direction components); empty when the ray misses.
  std::optional<std::pair<double, double>> clip(const Ray& ray) const;
};

}  // namespace smurf
