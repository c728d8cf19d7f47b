#include "vertex_faces.h"

namespace smurf::detail {

void vertexFaceRows(const std::vector<std::array<std::uint32_t, 3>>& triangles, std::size_t vertexCount,
                    std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& list) {
  start.assign(vertexCount + 1, 0);
  for (const auto& t : triangles) {
    for (std::uint32_t v : t) ++start[v + 1];
  }
  for (std::size_t v = 0; v < vertexCount; ++v) start[v + 1] += start[v];
  list.resize(start[vertexCount]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    for (std::uint32_t v : triangles[f]) list[fill[v]++] = std::uint32_t(f);
  }
}

}  // namespace smurf::detail
