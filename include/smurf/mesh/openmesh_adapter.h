#pragma once
/// @file
/// From an OpenMesh mesh to smurf, for programs that keep their meshes in OpenMesh.
///
/// Header-only and generic over the mesh type (TriMesh_ArrayKernelT, PolyMesh_ArrayKernelT,
/// with float or double points): include it where OpenMesh's own headers are included. The
/// smurf library does not link OpenMesh, and it reads mesh files itself (see mesh_io.h):
/// OpenMesh 9's OBJ, OFF and PLY readers hand every coordinate over in single precision
/// (docs/benchmarks.md, "Mesh loading": measured with bench/mesh_io_bench), which would put
/// a floor under the curvature estimators' accuracy.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "smurf/mesh/mesh_io.h"
#include "smurf/mesh/poly_smurf.h"

namespace smurf {

/// The vertices and faces of `mesh` (deleted elements skipped, the others renumbered in
/// order), validated and triangulated as readMesh does (degenerate and duplicate faces
/// removed, the other defects counted into `report`; a non-finite point is a FileError
/// naming `name`). Points are converted to double exactly.
template <class OpenMeshMesh>
TriangleMesh fromOpenMesh(const OpenMeshMesh& mesh, const std::string& name, MeshReport& report) {
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<Vec3> positions;
  positions.reserve(mesh.n_vertices());
  std::vector<std::uint32_t> renumbered(mesh.n_vertices(), kUnused);
  for (auto vh : mesh.vertices()) {  // skips deleted vertices
    const auto& p = mesh.point(vh);
    renumbered[std::size_t(vh.idx())] = std::uint32_t(positions.size());
    positions.emplace_back(double(p[0]), double(p[1]), double(p[2]));
  }
  std::vector<std::vector<std::uint32_t>> polygons;
  polygons.reserve(mesh.n_faces());
  for (auto fh : mesh.faces()) {  // skips deleted faces
    auto& polygon = polygons.emplace_back();
    for (auto vh : mesh.fv_range(fh)) polygon.push_back(renumbered[std::size_t(vh.idx())]);
  }
  return validateMesh(std::move(positions), polygons, name, report);
}

/// A PolySmurf of an OpenMesh mesh (see fromOpenMesh; `name` is used in messages).
template <class OpenMeshMesh>
std::shared_ptr<PolySmurf> polySmurfFromOpenMesh(const OpenMeshMesh& mesh, const std::string& name,
                                                 const PolyOptions& options = {}) {
  MeshReport report;
  TriangleMesh triangles = fromOpenMesh(mesh, name, report);
  return PolySmurf::fromValidatedMesh(std::move(triangles), report, name, options);
}

}  // namespace smurf
