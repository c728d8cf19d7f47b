#pragma once
/// @file
/// Regular sample grids: size, spacing and origin in world units.

#include <array>
#include <cstddef>
#include <string>

#include "smurf/core/bounds.h"

namespace smurf {

/// A regular grid of samples, x fastest, then y, then z. Sample (i, j, k) sits at
/// origin + (i * spacing.x, j * spacing.y, k * spacing.z) in world space.
struct Grid {
  std::array<int, 3> size{0, 0, 0};
  Vec3 spacing{1.0};
  Vec3 origin{0.0};

  std::size_t sampleCount() const {
    return std::size_t(size[0]) * std::size_t(size[1]) * std::size_t(size[2]);
  }
  std::size_t index(int i, int j, int k) const {
    return (std::size_t(k) * size[1] + j) * size[0] + i;
  }
  /// World position of the continuous index (i, j, k).
  Vec3 toWorld(const Vec3& index) const { return origin + index * spacing; }
  /// Continuous index of a world position.
  Vec3 toIndex(const Vec3& world) const { return (world - origin) / spacing; }
  /// World box spanned by the samples.
  Bounds bounds() const {
    return Bounds{origin, toWorld(Vec3(size[0] - 1, size[1] - 1, size[2] - 1))};
  }
  /// Throws InvalidArgument naming `what` when a size is below 2 or above 2^20, the sample
  /// count exceeds 2^34, or spacing / origin are not finite and positive.
  void validate(const std::string& what) const;
};

}  // namespace smurf
