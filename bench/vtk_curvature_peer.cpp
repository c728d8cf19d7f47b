// The VTK peer: what a user would write with VTK's vtkCurvatures (see the header).
#include "vtk_curvature_peer.h"

#include <vtkCellArray.h>
#include <vtkCurvatures.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <cmath>

std::vector<smurf::Curvature> runVtkCurvatures(const smurf::PolySmurf& surface) {
  const auto& m = surface.mesh();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto& p : m.positions) points->InsertNextPoint(p.x, p.y, p.z);
  vtkNew<vtkCellArray> cells;
  for (const auto& t : m.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(cells);
  vtkNew<vtkCurvatures> mean, gauss;
  mean->SetInputData(poly);
  mean->SetCurvatureTypeToMean();
  mean->Update();
  gauss->SetInputData(poly);
  gauss->SetCurvatureTypeToGaussian();
  gauss->Update();
  vtkDataArray* H = mean->GetOutput()->GetPointData()->GetArray("Mean_Curvature");
  vtkDataArray* K = gauss->GetOutput()->GetPointData()->GetArray("Gauss_Curvature");
  std::vector<smurf::Curvature> out(m.positions.size());
  for (std::size_t v = 0; v < out.size() && H && K; ++v) {
    const double h = H->GetTuple1(vtkIdType(v)), k = K->GetTuple1(vtkIdType(v));
    const double d = std::sqrt(std::max(h * h - k, 0.0));
    out[v].k1 = h + d;
    out[v].k2 = h - d;
  }
  return out;
}
