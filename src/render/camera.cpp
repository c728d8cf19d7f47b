#include "smurf/render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "smurf/core/error.h"

namespace smurf {

namespace {

// The image size (at least 1x1) and the vertical field of view (in (0, 180) degrees).
void checkView(const char* who, double verticalFovDegrees, int width, int height) {
  if (width < 1 || height < 1) {
    throw InvalidArgument(std::string(who) + ": image size must be at least 1x1, got " + std::to_string(width) + "x" +
                          std::to_string(height));
  }
  if (!(verticalFovDegrees > 0.0 && verticalFovDegrees < 180.0)) {
    std::ostringstream s;
    s << who << ": vertical field of view must lie in (0, 180) degrees, got " << verticalFovDegrees;
    throw InvalidArgument(s.str());
  }
}

}  // namespace

Camera::Camera(const Vec3& eye, const Vec3& target, const Vec3& up, double verticalFovDegrees,
               int width, int height)
    : eye_(eye), width_(width), height_(height) {
  if (!isFinite(eye) || !isFinite(target) || !isFinite(up)) {
    throw InvalidArgument("Camera: eye, target and up must be finite");
  }
  checkView("Camera", verticalFovDegrees, width, height);
  const Vec3 view = target - eye;
  if (glm::length(view) == 0.0) throw InvalidArgument("Camera: eye and target coincide");
  forward_ = glm::normalize(view);
  const Vec3 r = glm::cross(forward_, up);
  if (glm::length(r) < 1e-12 * glm::length(up)) {
    throw InvalidArgument("Camera: up must not be parallel to the view direction");
  }
  right_ = glm::normalize(r);
  up_ = glm::cross(right_, forward_);
  tanHalfFov_ = std::tan(0.5 * verticalFovDegrees * std::numbers::pi / 180.0);
}

Camera Camera::framing(const Bounds& bounds, const Vec3& viewDirection, const Vec3& up,
                       double verticalFovDegrees, int width, int height) {
  if (bounds.empty()) throw InvalidArgument("Camera::framing: empty bounds");
  if (!isFinite(viewDirection) || glm::length(viewDirection) == 0.0) {
    throw InvalidArgument("Camera::framing: view direction must be finite and non-zero");
  }
  // The field of view and the size first: the camera below would blame the eye they make.
  checkView("Camera::framing", verticalFovDegrees, width, height);
  const double radius = 0.5 * bounds.diagonal();
  if (!isFinite(bounds.lo) || !isFinite(bounds.hi) || !std::isfinite(radius)) {
    std::ostringstream s;
    s << "Camera::framing: the surface's bounds (" << bounds.lo.x << ", " << bounds.lo.y << ", " << bounds.lo.z
      << ") to (" << bounds.hi.x << ", " << bounds.hi.y << ", " << bounds.hi.z
      << ") are too large to frame: their diagonal overflows";
    throw InvalidArgument(s.str());
  }
  const double halfFov = 0.5 * verticalFovDegrees * std::numbers::pi / 180.0;
  const double aspect = double(width) / double(height);
  // The bounding sphere fits the narrower of the two fields of view.
  const double half = std::min(halfFov, std::atan(std::tan(halfFov) * aspect));
  const double distance = radius / std::sin(half);
  const Vec3 c = bounds.center();
  if (!std::isfinite(distance) || !isFinite(c - distance * glm::normalize(viewDirection))) {
    throw InvalidArgument("Camera::framing: the surface is too large to frame from a finite eye");
  }
  return Camera(c - distance * glm::normalize(viewDirection), c, up, verticalFovDegrees, width,
                height);
}

Ray Camera::ray(double px, double py) const {
  const double sx = (2.0 * px / width_ - 1.0) * tanHalfFov_ * double(width_) / height_;
  const double sy = (1.0 - 2.0 * py / height_) * tanHalfFov_;
  return Ray{eye_, glm::normalize(forward_ + sx * right_ + sy * up_)};
}

std::optional<std::pair<double, double>> Camera::project(const Vec3& world) const {
  const Vec3 v = world - eye_;
  const double z = glm::dot(v, forward_);
  if (!(z > 0.0)) return std::nullopt;
  const double sx = glm::dot(v, right_) / z, sy = glm::dot(v, up_) / z;
  const double aspect = double(width_) / height_;
  return std::make_pair((sx / (tanHalfFov_ * aspect) + 1.0) * 0.5 * width_,
                        (1.0 - sy / tanHalfFov_) * 0.5 * height_);
}

}  // namespace smurf
