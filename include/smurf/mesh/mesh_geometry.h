#pragma once
/// @file
/// Per-vertex normals and the orientation of triangle meshes.

#include <optional>
#include <vector>

#include "smurf/mesh/mesh_io.h"
#include "smurf/mesh/mesh_topology.h"

namespace smurf {

/// How vertex normals weight the normals of the faces around a vertex.
enum class NormalWeighting { Angle, Area };

/// Unit vertex normals: the face normals (v1 - v0) x (v2 - v0) around each vertex, weighted
/// by the face's angle at the vertex (Thurmer & Wuthrich) or by its area. Isolated vertices
/// get the zero vector. On more than one thread (setMaxThreads caps them) computed vertex by
/// vertex, each sum in face order: the same bits as the one loop over the faces that runs on
/// one thread.
std::vector<Vec3> vertexNormals(const TriangleMesh& mesh, NormalWeighting weighting = NormalWeighting::Angle);
/// The same normals, from a topology of this mesh already made (its faces around each vertex);
/// InvalidArgument when its vertex or face count is not the mesh's.
std::vector<Vec3> vertexNormals(const TriangleMesh& mesh, const MeshTopology& topology,
                                NormalWeighting weighting = NormalWeighting::Angle);

/// True when the faces clearly enclose a negative volume, i.e. they are wound clockwise seen
/// from outside. The signed volume about a point c is V(c) = V0 - c . N (N = 0 for a closed
/// mesh; through holes V depends on c); the winding counts as inward only when V is negative
/// about the centre and every corner of the bounds and varies by less than half about them,
/// so that an open sheet (a height field) is never judged inward by accident.
bool isInwardWound(const TriangleMesh& mesh);

/// Reverses every face when isInwardWound(mesh); returns whether it did.
bool orientOutward(TriangleMesh& mesh);

/// The axis, +y or +z, that a model stands upright along, judged by what it would stand on:
/// along an axis, its feet are the vertices of the faces within 1% of its height above its
/// lowest point. It stands along the axis when the convex hull of its feet, seen along the
/// axis, covers at least a tenth of its bounding box's footprint and holds its centroid
/// (the faces' area-weighted centre): a statue on its base, an animal on its feet. When it
/// stands along both or neither (a sphere, a model lying on its side), std::nullopt.
std::optional<Vec3> standingUp(const TriangleMesh& mesh);

}  // namespace smurf
