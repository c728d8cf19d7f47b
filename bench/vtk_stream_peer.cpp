// The VTK peer: what a user would write with VTK's vtkStreamSurface (see the header).
#include "vtk_stream_peer.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkLineSource.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStreamSurface.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <cmath>
#include <chrono>

VtkSurface runVtkStreamSurface(const smurf::SampledVectVolData& field, const smurf::Vec3& a, const smurf::Vec3& b, int seeds,
                            double time, bool iterative) {
  const smurf::Grid& g = field.grid();
  vtkNew<vtkImageData> image;
  image->SetDimensions(g.size[0], g.size[1], g.size[2]);
  image->SetSpacing(g.spacing.x, g.spacing.y, g.spacing.z);
  image->SetOrigin(g.origin.x, g.origin.y, g.origin.z);
  vtkNew<vtkFloatArray> vectors;
  vectors->SetName("velocity");
  vectors->SetNumberOfComponents(3);
  vectors->SetNumberOfTuples(vtkIdType(g.sampleCount()));
  for (std::size_t i = 0; i < g.sampleCount(); ++i) {
    vectors->SetTuple3(vtkIdType(i), field.samples()[3 * i], field.samples()[3 * i + 1], field.samples()[3 * i + 2]);
  }
  image->GetPointData()->SetVectors(vectors);
  vtkNew<vtkLineSource> line;
  line->SetPoint1(a.x, a.y, a.z);
  line->SetPoint2(b.x, b.y, b.z);
  line->SetResolution(seeds - 1);
  line->Update();
  // Arc length each seed needs to reach `time` (measured with smurf's integrator).
  double length = 0.0;
  for (int i = 0; i < seeds; ++i) {
    const smurf::Vec3 x = a + (double(i) / (seeds - 1)) * (b - a);
    length = std::max(length, smurf::traceStreamline(field, x, time).length);
  }
  vtkNew<vtkStreamSurface> surface;
  surface->SetInputData(image);
  surface->SetSourceData(line->GetOutput());
  surface->SetUseIterativeSeeding(iterative);
  surface->SetIntegrationDirectionToForward();
  surface->SetMaximumPropagation(1.001 * length);
  // Fourth-order Runge-Kutta with a step of a fifth of a cell (VTK's default unit), and
  // as many steps as that propagation takes (the simple mode was measured to run on to the
  // step limit otherwise, whatever the propagation limit).
  surface->SetIntegratorTypeToRungeKutta4();
  surface->SetInitialIntegrationStep(0.2);
  const double cell = std::min({g.spacing.x, g.spacing.y, g.spacing.z});
  surface->SetMaximumNumberOfSteps(vtkIdType(std::ceil(1.001 * length / (0.2 * cell))) + 2);
  const auto t0 = std::chrono::steady_clock::now();
  surface->Update();
  VtkSurface out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(surface->GetOutputPort());
  triangles->Update();
  vtkPolyData* poly = triangles->GetOutput();
  vtkDataArray* when = poly->GetPointData()->GetArray("IntegrationTime");
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    out.mesh.positions.emplace_back(p[0], p[1], p[2]);
  }
  vtkCellArray* polys = poly->GetPolys();
  polys->InitTraversal();
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  while (polys->GetNextCell(n, ids)) {
    if (n != 3) continue;
    bool late = false;
    for (int k = 0; k < 3 && when; ++k) late |= when->GetTuple1(ids[k]) > time * (1.0 + 1e-9);
    if (!late) out.mesh.triangles.push_back({std::uint32_t(ids[0]), std::uint32_t(ids[1]), std::uint32_t(ids[2])});
  }
  return out;
}
