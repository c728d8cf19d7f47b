#pragma once
// The jet estimator's least-squares height fits (mesh_curvature.cpp) and their fast paths:
// moment sums over four points at once, four degree-4 fits solved in the lanes of one LDL^T,
// and an AVX2 build of both picked at run time (SMURF_BASELINE_CPU=1 forces the baseline;
// both builds give the same bits). heightFitReference is the plain scalar version, point by
// point and one fit at a time, that tests/mesh/mesh_curvature_test.cpp holds them against.

#include <cstdint>
#include <vector>

#include "../math/least_squares.h"
#include "smurf/core/vec.h"

namespace smurf::detail {

/// The smallest singular value ratio the fits accept (of the column-scaled matrix).
constexpr double kFitRcond = 1e-7;

/// The unknowns of a height fit of `degree`: the monomials x^i y^j, 1 <= i + j <= degree.
constexpr int fitColumns(int degree) { return (degree + 1) * (degree + 2) / 2 - 1; }

// The neighbours of a fit relative to its vertex: the vectors q, or (q null) the positions
// of the vertices ring[0 .. count) minus `origin`, so that the jet's fits read the mesh
// directly instead of a copy.
struct Neighbours {
  const Vec3* q = nullptr;
  const Vec3* positions = nullptr;
  const std::uint32_t* ring = nullptr;
  Vec3 origin{0.0};
  Vec3 operator[](int i) const { return q ? q[i] : positions[ring[i]] - origin; }
};

/// The least-squares height field of degree `degree` (2, 3 or 4) over the frame (e1, e2, n)
/// through the origin, of the `count` neighbours (lengths scaled by 1 / h, h their root mean
/// square distance): its coefficients of x^2, xy, y^2, x and y into `coef` (scaled units) and
/// h; false when the fit is ill-conditioned. `columns` is scratch (resized here).
bool heightFit(int degree, const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
               std::vector<double>& columns, double* coef, double& h);

/// Four degree-4 fits at once (the jet's usual case): each vertex's normal equations go into
/// one lane of `G` and `R` (jetGramLane), then one solve runs the four in the lanes
/// (jetSolveLanes; `ok` says which succeeded, the coefficients end R), each lane bit for bit
/// what heightFit(4, ...) computes for its vertex alone.
constexpr int kJetColumns = fitColumns(4);
struct JetLanes {
  Lanes G[kJetColumns * kJetColumns], R[kJetColumns];
  detail::LaneMask ok;
};
void jetGramLane(const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
                 std::vector<double>& columns, JetLanes& lanes, int lane, double& h);
void jetSolveLanes(JetLanes& lanes);

/// heightFit the plain way: the normal equations summed point by point in doubles, one fit at
/// a time, without lanes or the AVX2 build (the same unknowns, scaling and solver). It agrees
/// with heightFit to rounding, not bit for bit (the sums run in another order).
bool heightFitReference(int degree, const Neighbours& q, int count, const Vec3& e1, const Vec3& e2, const Vec3& n,
                        double* coef, double& h);

}  // namespace smurf::detail
