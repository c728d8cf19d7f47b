#pragma once
// The CGAL peer of mesh_curvature_bench (compiled only when CGAL is installed).
#include <smurf/smurf.h>

#include <vector>

// CGAL's Monge_via_jet_fitting at every vertex: a jet of `degree` (and a Monge form of
// degree 2) fitted to the vertex and its `rings`-ring, the vertex first (CGAL's origin),
// oriented by the vertex normal.
std::vector<smurf::Curvature> cgalJet(const smurf::PolySmurf& surface, int degree, int rings);
