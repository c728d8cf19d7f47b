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

}  // namespace smurf
