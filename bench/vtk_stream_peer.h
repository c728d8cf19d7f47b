#pragma once
// The VTK peer of stream_surface_bench (compiled only when VTK is installed).
#include <smurf/smurf.h>

struct VtkSurface {
  smurf::TriangleMesh mesh;  // triangulated, cut at the integration time
  double seconds = 0.0;      // vtkStreamSurface's Update() alone
};

// vtkStreamSurface on the same regular-grid samples as `field`, seeded with `seeds` points
// on the segment a-b, propagated (by arc length, VTK's limit) far enough for every seed to
// reach `time`, with VTK's default integrator and step settings otherwise; simple or
// iterative seeding. Vertices past `time` (VTK's IntegrationTime) are cut off.
VtkSurface runVtkStreamSurface(const smurf::SampledVectVolData& field, const smurf::Vec3& a, const smurf::Vec3& b, int seeds,
                            double time, bool iterative);
