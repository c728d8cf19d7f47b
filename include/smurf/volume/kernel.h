#pragma once
/// @file
/// Reconstruction kernels for sampled scalar data.

#include <string>

namespace smurf {

/// How a sampled field is reconstructed between the samples.
enum class Kernel {
  Trilinear,   ///< C0, exact for trilinear functions; second derivatives only mixed terms
  CatmullRom,  ///< interpolating cubic (C1), reproduces quadratics
  BSpline,     ///< cubic B-spline (C2), approximating: smooths the data
  BSplineInterpolating,  ///< cubic B-spline on prefiltered coefficients: interpolates, C2,
                         ///< reproduces cubics up to the grid's border (not-a-knot ends:
                         ///< the coefficients continue by cubic extrapolation beyond it)
};

/// "trilinear", "catmull-rom", "bspline", "bspline-interp"; throws InvalidArgument.
Kernel parseKernel(const std::string& name);
const char* kernelName(Kernel k);

/// Samples on each side of a cell that a kernel reads (1 for trilinear, 2 for cubics).
inline int kernelRadius(Kernel k) { return k == Kernel::Trilinear ? 1 : 2; }

}  // namespace smurf
