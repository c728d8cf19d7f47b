#include "vertex_faces.h"

#include <algorithm>

#include "../core/parallel_chunks.h"

namespace smurf::detail {

namespace {

// On one thread: count, running sums, then every face in order into its vertices' rows.
void rowsOnOneThread(const std::vector<std::array<std::uint32_t, 3>>& triangles, std::size_t vertexCount,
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

}  // namespace

// On several threads the faces are cut into a few consecutive blocks. Each block counts its
// corners per vertex; a vertex's row then takes the faces of block 0 first, then block 1's,
// and so on, each block's in order: the rows are in face order whatever the blocks are.
void vertexFaceRows(const std::vector<std::array<std::uint32_t, 3>>& triangles, std::size_t vertexCount,
                    std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& list) {
  constexpr std::size_t kMinFaces = 16384, kMaxBlocks = 8;  // at most 8 counts a vertex
  const std::size_t nt = triangles.size();
  const std::size_t blocks = std::min<std::size_t>({std::size_t(workerCount(0)), kMaxBlocks, nt / kMinFaces});
  if (blocks < 2) return rowsOnOneThread(triangles, vertexCount, start, list);
  const std::size_t per = (nt + blocks - 1) / blocks;
  std::vector<std::vector<std::uint32_t>> count(blocks);
  parallelChunks(blocks, 1, 0, [&](std::size_t first, std::size_t last) {
    for (std::size_t b = first; b < last; ++b) {
      reserveFaulted(count[b], vertexCount);
      count[b].assign(vertexCount, 0);
      for (std::size_t f = b * per; f < std::min(nt, (b + 1) * per); ++f) {
        for (std::uint32_t v : triangles[f]) ++count[b][v];
      }
    }
  });
  // Each vertex's row length, and each block's count turned into where its faces start in
  // the row.
  start.clear();
  reserveFaulted(start, vertexCount + 1);
  start.resize(vertexCount + 1);
  parallelChunks(vertexCount, 8192, 0, [&](std::size_t first, std::size_t last) {
    for (std::size_t v = first; v < last; ++v) {
      std::uint32_t sum = 0;
      for (std::size_t b = 0; b < blocks; ++b) {
        const std::uint32_t c = count[b][v];
        count[b][v] = sum;
        sum += c;
      }
      start[v + 1] = sum;
    }
  });
  start[0] = 0;
  for (std::size_t v = 0; v < vertexCount; ++v) start[v + 1] += start[v];
  list.clear();
  reserveFaulted(list, start[vertexCount]);
  list.resize(start[vertexCount]);
  parallelChunks(blocks, 1, 0, [&](std::size_t first, std::size_t last) {
    for (std::size_t b = first; b < last; ++b) {
      std::vector<std::uint32_t>& next = count[b];
      for (std::size_t f = b * per; f < std::min(nt, (b + 1) * per); ++f) {
        for (std::uint32_t v : triangles[f]) list[start[v] + next[v]++] = std::uint32_t(f);
      }
    }
  });
}

}  // namespace smurf::detail
