#pragma once
// What the benchmarks that run raw Embree share: a mesh's triangles in Embree's own buffers.

#include <embree3/rtcore.h>

#include "smurf/mesh/mesh_io.h"

namespace smurf::bench {

// The mesh's vertices (as float) and triangles in new vertex and index buffers of `g`.
inline void setTriangleBuffers(RTCGeometry g, const TriangleMesh& m) {
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
  auto* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangles.size()));
  for (std::size_t k = 0; k < m.positions.size(); ++k)
    for (int a = 0; a < 3; ++a) v[3 * k + a] = float(m.positions[k][a]);
  for (std::size_t k = 0; k < m.triangles.size(); ++k)
    for (int a = 0; a < 3; ++a) i[3 * k + a] = m.triangles[k][a];
}

}  // namespace smurf::bench
