#pragma once
/// @file
/// Principal curvatures and directions, and how smurf computes them from a shape operator.

#include "smurf/core/vec.h"

namespace smurf {

/// Curvature at a surface point.
///
/// Sign convention: curvature is positive where the surface bends away from its (outward)
/// normal, so a sphere of radius r has k1 = k2 = +1/r. k1 >= k2. dir1 and dir2 are unit
/// tangent vectors with (dir1, dir2, normal) right-handed; at an umbilic (k1 == k2) any
/// orthonormal tangent pair is returned and `umbilic` says so. Units: 1 / world length.
///
/// Where the curvature is undefined (no normal: a singular point of an implicit surface or a
/// level set, a degenerate parameterisation, an isolated mesh vertex) `defined` is false and
/// every number is NaN; it is never reported as the zero curvature of a flat point.
struct Curvature {
  double k1 = 0.0;  ///< maximum principal curvature
  double k2 = 0.0;  ///< minimum principal curvature
  Vec3 dir1{0.0};   ///< unit direction of k1
  Vec3 dir2{0.0};   ///< unit direction of k2
  /// False where the curvature is undefined (then all the numbers above are NaN).
  bool defined = true;
  /// True where k1 and k2 agree to rounding (k1 - k2 <= 1e-10 (|k1| + |k2|) / 2, a flat point
  /// included): dir1 and dir2 are then an arbitrary orthonormal tangent pair.
  bool umbilic = false;

  double gaussian() const { return k1 * k2; }
  double mean() const { return 0.5 * (k1 + k2); }
  /// The undefined curvature: NaNs, defined = false.
  static Curvature undefinedValue();
};

/// Principal curvatures and directions from a symmetric 2x2 shape operator
/// S = [[s00, s01], [s01, s11]] written in the orthonormal tangent basis (e1, e2), where
/// (e1, e2, n) is right-handed and S is signed by smurf's convention (a sphere gives
/// S = I / r). The eigen-decomposition is the closed form of the 2x2 case, accurate to
/// rounding also near umbilics.
Curvature curvatureFromShapeOperator(const Vec3& e1, const Vec3& e2, double s00, double s01,
                                     double s11);

/// Normal and curvature of the level set f = const through a point, from the gradient `g`
/// and the Hessian rows `H` of f there, for the level set oriented with normal g / |g|
/// (the side where f is smaller is inside). The shape operator is P H P / |g| in the
/// tangent plane, P = I - n n^T (Kindlmann et al. 2003's geometry tensor, signed for an
/// outward normal). For g = 0 (or a non-finite g) both are undefined: the normal is NaN and
/// the curvature Curvature::undefinedValue() (its `defined` false).
struct LevelSetGeometry {
  Vec3 normal{0.0};
  Curvature curvature{};
};
LevelSetGeometry levelSetGeometry(const Vec3& g, const Vec3 (&H)[3]);

/// The normal of levelSetGeometry alone: g / |g|, or NaNs where that is undefined.
Vec3 levelSetNormal(const Vec3& g);

}  // namespace smurf
