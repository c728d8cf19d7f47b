#include "smurf/core/curvature.h"

#include <cmath>
#include <limits>

namespace smurf {

Curvature curvatureFromShapeOperator(const Vec3& e1, const Vec3& e2, double s00, double s01,
                                     double s11) {
  // Eigenvalues m +- r of [[s00, s01], [s01, s11]]. The k1 eigenvector is at the angle
  // theta = atan2(s01, h) / 2 from e1; its cosine and sine come from cos 2 theta = h / r by
  // the half-angle formulas, each branch taking the one without cancellation (1 + |h| / r)
  // and the other from sin 2 theta = 2 sin theta cos theta (no trigonometric calls: they were
  // 4% of the jet estimator's time and more of the faster ones').
  const double m = 0.5 * (s00 + s11);
  const double h = 0.5 * (s00 - s11);
  double r = std::sqrt(h * h + s01 * s01);
  if (!(r > 1e-150 && r < 1e150)) r = std::hypot(h, s01);  // the squares under- or overflow
  double c = 1.0, s = 0.0;  // an umbilic (r = 0): any frame, e1's
  if (r > 0.0) {
    const double cos2 = h / r, sin2 = s01 / r;  // of 2 theta
    if (h >= 0.0) {
      c = std::sqrt(0.5 * (1.0 + cos2));  // theta in [-pi/4, pi/4]: c >= 1 / sqrt 2
      s = sin2 / (2.0 * c);
    } else {
      s = std::copysign(std::sqrt(0.5 * (1.0 - cos2)), s01);  // |theta| > pi/4, its sign s01's
      c = sin2 / (2.0 * s);
    }
  }
  Curvature k;
  k.k1 = m + r;
  k.k2 = m - r;
  k.dir1 = glm::normalize(c * e1 + s * e2);
  k.dir2 = glm::normalize(-s * e1 + c * e2);
  k.umbilic = 2.0 * r <= 1e-10 * 0.5 * (std::fabs(k.k1) + std::fabs(k.k2));  // Curvature::umbilic
  return k;
}

Curvature Curvature::undefinedValue() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Curvature k;
  k.k1 = k.k2 = nan;
  k.dir1 = k.dir2 = Vec3(nan);
  k.defined = false;
  return k;
}

namespace {

bool usableGradientLength(double length) {
  return length > 0.0 && length < std::numeric_limits<double>::infinity();
}

}  // namespace

Vec3 levelSetNormal(const Vec3& g) {
  const double gl = glm::length(g);
  return usableGradientLength(gl) ? g / gl : Vec3(std::numeric_limits<double>::quiet_NaN());
}

LevelSetGeometry levelSetGeometry(const Vec3& g, const Vec3 (&H)[3]) {
  LevelSetGeometry r;
  const double gl = glm::length(g);
  if (!usableGradientLength(gl)) {
    r.normal = Vec3(std::numeric_limits<double>::quiet_NaN());
    r.curvature = Curvature::undefinedValue();
    return r;
  }
  r.normal = g / gl;
  const Vec3 e1 = anyPerpendicular(r.normal);
  const Vec3 e2 = glm::cross(r.normal, e1);
  auto form = [&](const Vec3& a, const Vec3& b) {
    return glm::dot(a, Vec3(glm::dot(H[0], b), glm::dot(H[1], b), glm::dot(H[2], b))) / gl;
  };
  r.curvature = curvatureFromShapeOperator(e1, e2, form(e1, e1), form(e1, e2), form(e2, e2));
  return r;
}

}  // namespace smurf
