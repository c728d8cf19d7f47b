#pragma once
/// @file
/// Streamlines of a vector field: classic RK4 with a fixed step and adaptive Dormand-Prince
/// 5(4) with error control, both stopping at domain exit, at critical points and at a
/// maximum time or length.

#include <cstddef>
#include <limits>
#include <vector>

#include "smurf/volume/vect_vol_data.h"

namespace smurf {

enum class Integrator {
  RK4,           ///< classic fourth-order Runge-Kutta, fixed step
  DormandPrince  ///< embedded 5(4) pair, adaptive step, local error control
};

/// Why an integration ended.
enum class StopReason {
  Time,           ///< reached the requested time
  Length,         ///< reached maxLength
  LeftDomain,     ///< the next step would leave the field's domain
  CriticalPoint,  ///< |v| fell below minSpeed
  Steps           ///< maxSteps used up
};
const char* stopReasonName(StopReason reason);

struct IntegrationOptions {
  Integrator method = Integrator::DormandPrince;
  /// RK4: the step in time; Dormand-Prince: the first trial step. 0: 1e-3 of the domain's
  /// diagonal divided by the field's maxSpeed().
  double step = 0.0;
  /// Dormand-Prince: the local error allowed per step, as a fraction of the domain's
  /// diagonal (absolute, in world length). On a sampled field (smooth inside each cell only,
  /// on a regular or a curvilinear grid) a step also ends at a cell's face where running past
  /// it would cost the position more than a tenth of that, or the flow map's derivative more
  /// than a tenth of the tolerance relative (VectVolData::cellOf), and each step's stages
  /// evaluate one cell's reconstruction.
  double tolerance = 1e-10;
  /// Arc length limit: the integration stops on the streamline where its arc length (the
  /// steps' quadrature of |v| dt) reaches it.
  double maxLength = std::numeric_limits<double>::infinity();
  /// Critical points: the integration stops where |v| < minSpeed. 0: 1e-9 maxSpeed().
  double minSpeed = 0.0;
  std::size_t maxSteps = 1'000'000;
};

/// A traced streamline: points and the times they are reached (both directions allowed:
/// a negative duration integrates backwards).
struct Streamline {
  std::vector<Vec3> points;
  std::vector<double> times;
  double length = 0.0;  ///< arc length: each step's quadrature of |v| dt (its own order)
  StopReason stop = StopReason::Time;
};

/// Traces from `seed` for `duration` (negative: backwards in time). The seed is the first
/// point; a seed outside the domain gives one point and LeftDomain. Throws InvalidArgument
/// for a non-finite seed or duration or bad options.
Streamline traceStreamline(const VectVolData& field, const Vec3& seed, double duration,
                           const IntegrationOptions& options = {});

/// Where the particle at `seed` is after `duration` (the end of traceStreamline without
/// storing the points). `stop` says whether it got there (Time) or why not; `position` and
/// `time` are then the last point reached.
struct FlowEnd {
  Vec3 position{0.0};
  double time = 0.0;
  double length = 0.0;
  StopReason stop = StopReason::Time;
};
FlowEnd advect(const VectVolData& field, const Vec3& seed, double duration,
               const IntegrationOptions& options = {});

/// advect, and how the end point moves as the seed moves along `direction`: the derivative
/// of the flow map applied to it, from the variational equation dw/dt = J(x) w (J the field's
/// Jacobian, VectVolData::sample) integrated beside the position. The steps are the
/// position's, so `end` is advect's to the bit; the derivative's error is not controlled. It
/// is about the position's, relative: on smooth fields (the closed forms of the saddle and
/// screw flows in tests/stream/streamline_test.cpp) and on sampled ones, whose steps end at the
/// cells' faces (1e-8 against the same at 1e-14 on that test's trilinear field). Where the
/// integration stops early, the derivative is that of the last point reached. Throws
/// InvalidArgument as advect does, or for a non-finite direction.
struct FlowEndDerivative {
  FlowEnd end;
  Vec3 derivative{0.0};
};
FlowEndDerivative advectWithDerivative(const VectVolData& field, const Vec3& seed, const Vec3& direction,
                                       double duration, const IntegrationOptions& options = {});

}  // namespace smurf
