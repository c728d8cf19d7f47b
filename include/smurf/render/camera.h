#pragma once
/// @file
/// A pinhole camera that makes one primary ray per pixel.

#include <optional>
#include <utility>

#include "smurf/core/bounds.h"
#include "smurf/core/ray.h"

namespace smurf {

/// A pinhole camera in world space. Pixel (0, 0) is the top-left corner of the image;
/// pixel centres are at half-integer coordinates.
class Camera {
 public:
  /// A camera at `eye` looking at `target`, `up` giving the image's upward direction, with
  /// a vertical field of view in degrees. Throws InvalidArgument for a non-finite or
  /// coincident eye/target, an up vector parallel to the view direction, a field of view
  /// outside (0, 180) or an image size below 1.
  Camera(const Vec3& eye, const Vec3& target, const Vec3& up, double verticalFovDegrees,
         int width, int height);

  /// A camera that shows all of `bounds` from the direction `viewDirection` (pointing from
  /// the eye towards the scene), with `up` as the image's upward direction.
  static Camera framing(const Bounds& bounds, const Vec3& viewDirection, const Vec3& up,
                        double verticalFovDegrees, int width, int height);

  /// The primary ray through image position (px, py) in pixels; unit direction, so t is
  /// the distance from the eye.
  Ray ray(double px, double py) const;

  /// The image position (in pixels) of a world point in front of the camera; empty for a
  /// point behind it.
  std::optional<std::pair<double, double>> project(const Vec3& world) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const Vec3& eye() const { return eye_; }
  /// The unit view direction (from the eye towards the target).
  const Vec3& forward() const { return forward_; }

 private:
  Vec3 eye_, forward_, right_, up_;
  double tanHalfFov_;
  int width_, height_;
};

}  // namespace smurf
