#pragma once
/// @file
/// Per-vertex normals and the orientation of triangle meshes.

#include <vector>

#include "smurf/mesh/mesh_io.h"

namespace smurf {

/// How vertex normals weight the normals of the faces around a vertex.
enum class NormalWeighting { Angle, Area };

/// Unit vertex normals: the face normals (v1 - v0) x (v2 - v0) around each vertex, weighted
/// by the face's angle at the vertex (Thurmer & Wuthrich) or by its area. Isolated vertices
/// get the zero vector.
std::vector<Vec3> vertexNormals(const TriangleMesh& mesh, NormalWeighting weighting = NormalWeighting::Angle);

/// True when the faces clearly enclose a negative volume, i.e. they are wound clockwise seen
/// from outside. The signed volume about a point c is V(c) = V0 - c . N (N = 0 for a closed
/// mesh; through holes V depends on c); the winding counts as inward only when V is negative
/// about the centre and every corner of the bounds and varies by less than half about them,
/// so that an open sheet (a height field) is never judged inward by accident.
bool isInwardWound(const TriangleMesh& mesh);

/// Reverses every face when isInwardWound(mesh); returns whether it did.
bool orientOutward(TriangleMesh& mesh);

}  // namespace smurf
