// Mesh adjacency (see mesh_topology.h).

#include "smurf/mesh/mesh_topology.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "vertex_faces.h"
#include "../core/parallel_chunks.h"

namespace smurf {

namespace {

// The ring of v from its faces' turns (a, b), each face (v, a, b) turning counter-clockwise
// around v from a to b: chaining a -> b from a start that is no face's b (or anywhere on a
// closed fan) orders the ring. A chain that does not use every face means several fans: then
// false, and the ring holds the neighbours sorted. `sorted` is scratch.
bool orderRing(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& turns,
               std::vector<std::uint32_t>& ring, std::vector<std::uint32_t>& sorted) {
  ring.clear();
  bool ok = !turns.empty();
  if (ok) {
    std::uint32_t start = turns[0].first;
    for (const auto& [a, b] : turns) {
      const bool isTarget = std::any_of(turns.begin(), turns.end(), [a = a](const auto& q) { return q.second == a; });
      if (!isTarget) start = a;
    }
    std::uint32_t cur = start;
    for (std::size_t k = 0; k < turns.size() && ok; ++k) {
      ring.push_back(cur);
      const auto it = std::find_if(turns.begin(), turns.end(), [cur](const auto& q) { return q.first == cur; });
      const auto again = it == turns.end() ? it : std::find_if(it + 1, turns.end(), [cur](const auto& q) { return q.first == cur; });
      if (it == turns.end() || again != turns.end()) {
        ok = false;
        break;
      }
      cur = it->second;
    }
    if (ok && cur != start) ring.push_back(cur);  // an open fan ends on its last b
    // Every face used once: the ring has as many entries as faces (closed) or one more.
    if (ok) ok = ring.size() == turns.size() || (ring.size() == turns.size() + 1 && cur != start);
    if (ok) {
      sorted.assign(ring.begin(), ring.end());
      std::sort(sorted.begin(), sorted.end());
      ok = std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
    }
  }
  if (!ok) {
    ring.clear();
    for (const auto& [a, b] : turns) {
      ring.push_back(a);
      ring.push_back(b);
    }
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  }
  return ok;
}

}  // namespace

// One pass, vertex by vertex in chunks on every core: each vertex's faces are read once, for
// the faces across the edges that start at it and for its ordered ring. What it finds is
// written per face edge or per chunk and gathered in order, so the result does not depend on
// the threads.
MeshTopology::MeshTopology(const TriangleMesh& mesh) : MeshTopology(mesh, detail::VertexFaceRows{}) {}

MeshTopology::MeshTopology(const TriangleMesh& mesh, detail::VertexFaceRows&& rows) {
  const std::size_t nv = mesh.positions.size(), nt = mesh.triangles.size();
  if (rows.start.size() == nv + 1 && rows.list.size() == 3 * nt) {  // validation's, for this mesh
    faceStart_ = std::move(rows.start);
    faceList_ = std::move(rows.list);
  } else {
    detail::vertexFaceRows(mesh.triangles, nv, faceStart_, faceList_);
  }
  detail::reserveFaulted(across_, nt);
  across_.assign(nt, {kNone, kNone, kNone});
  std::vector<std::uint8_t> open(3 * nt, 0);  // edge e of face f has no other face: open[3 f + e]
  constexpr std::size_t kGrain = 8192;
  struct Chunk {
    std::vector<std::uint32_t> rings, sizes;
    std::vector<std::uint8_t> ordered;
  };
  std::vector<Chunk> chunks(detail::numberedChunkCount(nv, kGrain));
  detail::parallelNumberedChunks(nv, kGrain, 0, [&](std::size_t index, std::size_t begin, std::size_t end) {
    Chunk& c = chunks[index];
    std::vector<std::array<std::uint32_t, 3>> around;  // the triangles of v's faces, in its row's order
    std::vector<std::pair<std::uint32_t, std::uint32_t>> turns;
    std::vector<std::uint32_t> ring, scratch;
    for (std::size_t vi = begin; vi < end; ++vi) {
      const auto v = std::uint32_t(vi);
      const auto row = faces(v);
      around.clear();
      turns.clear();
      for (std::uint32_t f : row) {
        const auto& t = around.emplace_back(mesh.triangles[f]);
        const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        turns.emplace_back(t[(k + 1) % 3], t[(k + 2) % 3]);
      }
      // The face across each edge (v, b) of v's faces: the one other face around v that also
      // uses b; none when the edge has one face (boundary) or more than two. A face that uses
      // v at two corners (a degenerate one) is in the row twice, once for each edge from v.
      int e = -1;
      for (std::size_t i = 0; i < row.size(); ++i) {
        const std::uint32_t f = row[i];
        const auto& t = around[i];
        e = i > 0 && row[i - 1] == f ? e + 1 : 0;
        while (t[e] != v) ++e;
        const std::uint32_t b = t[(e + 1) % 3];
        std::uint32_t other = kNone;
        int count = 1;
        for (std::size_t j = 0; j < row.size(); ++j) {
          if (row[j] == f) continue;
          const auto& s = around[j];
          if (s[0] == b || s[1] == b || s[2] == b) {
            other = row[j];
            ++count;
          }
        }
        if (count == 2) across_[f][e] = other;
        if (count == 1) open[3 * f + std::size_t(e)] = 1;
      }
      c.ordered.push_back(orderRing(turns, ring, scratch));
      c.rings.insert(c.rings.end(), ring.begin(), ring.end());
      c.sizes.push_back(std::uint32_t(ring.size()));
    }
  });
  boundary_.assign(nv, false);
  for (std::size_t f = 0; f < nt; ++f) {
    for (int e = 0; e < 3; ++e) {
      if (open[3 * f + std::size_t(e)]) boundary_[mesh.triangles[f][e]] = boundary_[mesh.triangles[f][(e + 1) % 3]] = true;
    }
  }
  // The rings joined in vertex order: the offsets first, then every chunk's rings copied to
  // their place on every core.
  ringStart_.assign(nv + 1, 0);
  ordered_.assign(nv, false);
  std::vector<std::size_t> chunkStart(chunks.size() + 1, 0);
  std::size_t v = 0;
  for (std::size_t k = 0; k < chunks.size(); ++k) {
    const Chunk& c = chunks[k];
    chunkStart[k + 1] = chunkStart[k] + c.rings.size();
    for (std::size_t i = 0; i < c.sizes.size(); ++i, ++v) {
      ordered_[v] = c.ordered[i] != 0;
      ringStart_[v + 1] = ringStart_[v] + c.sizes[i];
    }
  }
  detail::reserveFaulted(ringList_, chunkStart.back());
  ringList_.resize(chunkStart.back());
  detail::parallelChunks(chunks.size(), 1, 0, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) std::copy(chunks[k].rings.begin(), chunks[k].rings.end(), ringList_.begin() + std::ptrdiff_t(chunkStart[k]));
  });
}

void MeshTopology::kRing(std::uint32_t v, int rings, std::vector<std::uint32_t>& out,
                         std::vector<std::uint32_t>& mark, std::uint32_t stamp) const {
  out.clear();
  out.push_back(v);
  mark[v] = stamp;
  std::size_t begin = 0;
  for (int r = 0; r < rings; ++r) {
    const std::size_t end = out.size();
    for (std::size_t i = begin; i < end; ++i) {
      for (std::uint32_t w : ring(out[i])) {
        if (mark[w] != stamp) {
          mark[w] = stamp;
          out.push_back(w);
        }
      }
    }
    begin = end;
  }
}

}  // namespace smurf
