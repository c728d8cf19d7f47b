#pragma once
// Mesh files parsed from memory (readMesh reads the file, then calls this); also the entry
// point of the readers' fuzzer (tests/fuzz).

#include <string>

#include "smurf/mesh/mesh_io.h"
#include "vertex_faces.h"

namespace smurf::detail {

/// The mesh in `text`, a file of format `extension` (".obj", ".ply", ".off", ".stl", any
/// case); `file` names it in messages. As readMesh.
TriangleMesh parseMesh(const std::string& text, std::string extension, const std::string& file,
                       MeshReport& report, VertexFaceRows* rows = nullptr);

/// readMesh and validateMesh (triangles), also giving the final mesh's vertex-face rows
/// (PolySmurf hands them to its MeshTopology).
TriangleMesh readMesh(const std::filesystem::path& path, MeshReport& report, VertexFaceRows& rows);
TriangleMesh validateMesh(std::vector<Vec3> positions, const std::vector<std::array<std::uint32_t, 3>>& triangles,
                          const std::string& name, MeshReport& report, VertexFaceRows& rows);

}  // namespace smurf::detail
