#pragma once
// The reconstruction kernels' weights and their separable sums over a gathered voxel
// neighbourhood (4^3 coefficients, [k][j][i], taps -1..2 about the cell's lower corner): one
// piece of arithmetic for every sampled field, dense (SampledScalVolData) or sparse
// (SparseScalVolData), so that both reconstruct the same values bit for bit.

#include <cstdint>

#include <glm/mat3x3.hpp>

#include "smurf/volume/kernel.h"
#include "smurf/volume/scal_vol_data.h"

namespace smurf::detail {

// Weights of the 1D kernel for taps at offsets -1, 0, 1, 2 from the cell's lower sample, at
// fraction t in [0, 1].
inline void valueWeights(Kernel k, double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t;
  switch (k) {
    case Kernel::Trilinear:
      w[0] = 0; w[1] = 1 - t; w[2] = t; w[3] = 0;
      return;
    case Kernel::CatmullRom:
      w[0] = 0.5 * (-t3 + 2 * t2 - t);
      w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
      w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
      w[3] = 0.5 * (t3 - t2);
      return;
    case Kernel::BSpline:
    case Kernel::BSplineInterpolating: {
      const double s = 1 - t;
      w[0] = s * s * s / 6;
      w[1] = (3 * t3 - 6 * t2 + 4) / 6;
      w[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
      w[3] = t3 / 6;
      return;
    }
  }
}

// First and second derivatives of those weights with respect to t.
inline void derivativeWeights(Kernel k, double t, double d[4], double dd[4]) {
  const double t2 = t * t;
  switch (k) {
    case Kernel::Trilinear:
      d[0] = 0; d[1] = -1; d[2] = 1; d[3] = 0;
      dd[0] = dd[1] = dd[2] = dd[3] = 0;
      return;
    case Kernel::CatmullRom:
      d[0] = 0.5 * (-3 * t2 + 4 * t - 1);
      d[1] = 0.5 * (9 * t2 - 10 * t);
      d[2] = 0.5 * (-9 * t2 + 8 * t + 1);
      d[3] = 0.5 * (3 * t2 - 2 * t);
      dd[0] = 0.5 * (-6 * t + 4);
      dd[1] = 0.5 * (18 * t - 10);
      dd[2] = 0.5 * (-18 * t + 8);
      dd[3] = 0.5 * (6 * t - 2);
      return;
    case Kernel::BSpline:
    case Kernel::BSplineInterpolating: {
      const double s = 1 - t;
      d[0] = -0.5 * s * s;
      d[1] = 0.5 * (3 * t2 - 4 * t);
      d[2] = 0.5 * (-3 * t2 + 2 * t + 1);
      d[3] = 0.5 * t2;
      dd[0] = s;
      dd[1] = 3 * t - 2;
      dd[2] = -3 * t + 1;
      dd[3] = t;
      return;
    }
  }
}

// The trilinear value at fractions t of a cell whose corners c are [k][j][i] (x fastest), in
// double: the differences of float samples taken in float would lose up to half an ulp of
// the float difference (6e-9 of a unit step at values near 1), and the hot path would then
// disagree with the neighbourhood kernels' sums at that level.
inline double trilinearValue(const double (&c)[8], const double* t) {
  const double c00 = c[0] + t[0] * (c[1] - c[0]);
  const double c10 = c[2] + t[0] * (c[3] - c[2]);
  const double c01 = c[4] + t[0] * (c[5] - c[4]);
  const double c11 = c[6] + t[0] * (c[7] - c[6]);
  const double c0 = c00 + t[1] * (c10 - c00), c1 = c01 + t[1] * (c11 - c01);
  return c0 + t[2] * (c1 - c0);
}

// A new volume identity for VoxelCache keys (unique over the process, never 0).
std::uint64_t nextVolumeId();

// Value, gradient and Hessian in index units of the kernel over neighbourhood `n` at the
// fractions `frac` inside the cell.
struct IndexSample {
  double v, gx, gy, gz, hxx, hxy, hyy, hxz, hyz, hzz;
};
IndexSample kernelSample(const double* n, Kernel kernel, const double (&frac)[3]);
// The value and gradient alone (the Hessian entries zero), summed in the same order as
// kernelSample (identical results).
IndexSample kernelGradient(const double* n, Kernel kernel, const double (&frac)[3]);
// The value alone, summed in the same order as kernelSample (identical results).
double kernelValue(const double* n, Kernel kernel, const double (&frac)[3]);

// Index-space derivatives to world space through the world-to-index matrix M (g -> M^T g,
// H -> M^T H M); an axis whose `inside` is false contributes nothing (a clamped field is
// constant along it).
FieldSample worldSample(const IndexSample& s, const bool (&inside)[3], const glm::dmat3& toIndex);

}  // namespace smurf::detail
