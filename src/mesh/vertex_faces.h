#pragma once
// Every vertex's triangles as compressed rows (internal): shared by mesh validation and
// MeshTopology.

#include <array>
#include <cstdint>
#include <vector>

namespace smurf::detail {

// The triangles using vertex v are list[start[v], start[v + 1]), in face order (a face that
// uses v twice, twice); start has vertexCount + 1 entries. Indices must be below vertexCount.
// Large meshes are counted and filed on every thread (setMaxThreads caps them): the same rows.
void vertexFaceRows(const std::vector<std::array<std::uint32_t, 3>>& triangles, std::size_t vertexCount,
                    std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& list);

// The rows of one mesh, handed from validation (which makes them for its checks) to the mesh's
// MeshTopology, which would otherwise make them again. Empty: not made.
struct VertexFaceRows {
  std::vector<std::uint32_t> start, list;
};

}  // namespace smurf::detail
