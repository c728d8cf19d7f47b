#pragma once
// Mesh files parsed from memory (readMesh reads the file, then calls this); also the entry
// point of the readers' fuzzer (tests/fuzz).

#include <string>

#include "smurf/mesh/mesh_io.h"

namespace smurf::detail {

/// The mesh in `text`, a file of format `extension` (".obj", ".ply", ".off", ".stl", any
/// case); `file` names it in messages. As readMesh.
TriangleMesh parseMesh(const std::string& text, std::string extension, const std::string& file,
                       MeshReport& report);

}  // namespace smurf::detail
