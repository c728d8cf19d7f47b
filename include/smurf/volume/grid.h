#pragma once
/// @file
/// Regular sample grids: size, spacing, origin and the directions of the index axes, in world
/// units.

#include <array>
#include <cstddef>
#include <string>

#include <glm/mat3x3.hpp>

#include "smurf/core/bounds.h"

namespace smurf {

/// A regular grid of samples, x fastest, then y, then z. Sample (i, j, k) sits at
/// origin + direction * (i * spacing.x, j * spacing.y, k * spacing.z) in world space.
struct Grid {
  std::array<int, 3> size{0, 0, 0};
  Vec3 spacing{1.0};
  Vec3 origin{0.0};
  /// The world directions of the index axes i, j, k, as the columns of a matrix (the formats'
  /// direction cosines: NRRD space directions over their lengths, NIfTI's qform or sform,
  /// DICOM's orientation, MetaImage's TransformMatrix). The identity (the default) is an
  /// axis-aligned grid; any invertible matrix is allowed (rotations, mirrors, shears).
  glm::dmat3 direction{1.0};

  std::size_t sampleCount() const {
    return std::size_t(size[0]) * std::size_t(size[1]) * std::size_t(size[2]);
  }
  std::size_t index(int i, int j, int k) const {
    return (std::size_t(k) * size[1] + j) * size[0] + i;
  }
  /// True when the index axes are the world axes (direction is the identity).
  bool axisAligned() const { return direction == glm::dmat3(1.0); }
  /// The matrix from world offsets (from the origin) to index offsets: the inverse of
  /// direction * diag(spacing).
  glm::dmat3 indexFromWorld() const;
  /// World position of the continuous index (i, j, k).
  Vec3 toWorld(const Vec3& index) const {
    return axisAligned() ? origin + index * spacing : origin + direction * (index * spacing);
  }
  /// Continuous index of a world position.
  Vec3 toIndex(const Vec3& world) const {
    return axisAligned() ? (world - origin) / spacing : indexFromWorld() * (world - origin);
  }
  /// World box around the samples (for an oriented grid, the box of its eight corners).
  Bounds bounds() const;
  /// Throws InvalidArgument naming `what` when a size is below 2 or above 2^20, the sample
  /// count exceeds 2^34, spacing / origin are not finite and positive, or direction is not
  /// finite or not invertible.
  void validate(const std::string& what) const;
};

}  // namespace smurf
