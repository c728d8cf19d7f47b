#pragma once
// The VTK peer of mesh_curvature_bench (compiled only when VTK is installed).
#include <smurf/smurf.h>

#include <vector>

// VTK's vtkCurvatures (mean and Gaussian curvature per vertex; no directions) on the mesh,
// turned into principal curvatures k = H +- sqrt(max(H^2 - K, 0)) in smurf's signs. The
// directions are left zero.
std::vector<smurf::Curvature> runVtkCurvatures(const smurf::PolySmurf& surface);
