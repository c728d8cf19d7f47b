#include "smurf/core/curvature.h"

#include <cmath>

namespace smurf {

Curvature curvatureFromShapeOperator(const Vec3& e1, const Vec3& e2, double s00, double s01,
                                     double s11) {
  // Eigenvalues m +- r of [[s00, s01], [s01, s11]]; hypot keeps r accurate when the
  // off-diagonal term dominates, and the angle form gives directions without cancellation.
  const double m = 0.5 * (s00 + s11);
  const double h = 0.5 * (s00 - s11);
  const double r = std::hypot(h, s01);
  const double theta = 0.5 * std::atan2(s01, h);  // angle of the k1 eigenvector from e1
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  Curvature k;
  k.k1 = m + r;
  k.k2 = m - r;
  k.dir1 = glm::normalize(c * e1 + s * e2);
  k.dir2 = glm::normalize(-s * e1 + c * e2);
  return k;
}

LevelSetGeometry levelSetGeometry(const Vec3& g, const Vec3 (&H)[3]) {
  LevelSetGeometry r;
  const double gl = glm::length(g);
  if (!(gl > 0.0)) return r;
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
