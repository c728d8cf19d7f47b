#pragma once
// Internal: a streamline's accepted states, for the stream surface's patches (flow_patches.h).

#include <vector>

#include "smurf/stream/streamline.h"

namespace smurf::detail {

/// One accepted state of an integration: the time, the position, the field's value there and,
/// when a direction was carried along, the flow map's derivative applied to it (else zero).
struct FlowState {
  double t;
  Vec3 x, v, w;
};

/// The states of the streamline from `seed` for `duration`, the seed first, with the
/// positions of advect (the same steps); with `direction`, the variational equation is
/// integrated beside them (advectWithDerivative's). Returns why the integration ended.
StopReason traceFlowStates(const VectVolData& field, const Vec3& seed, const Vec3* direction, double duration,
                           const IntegrationOptions& options, std::vector<FlowState>& out);

}  // namespace smurf::detail
