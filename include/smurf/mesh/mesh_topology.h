#pragma once
/// @file
/// Adjacency of a triangle mesh: the faces around each vertex, ordered one-rings, the
/// neighbour across each edge, k-ring neighbourhoods and boundary flags.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "smurf/mesh/mesh_io.h"

namespace smurf {

namespace detail {
struct VertexFaceRows;  // (internal: validation's rows, src/mesh/vertex_faces.h)
}

/// Built once from a TriangleMesh (compressed rows, no per-vertex allocation). Non-manifold
/// input is accepted: an edge used by more than two faces has no neighbour across it (it is
/// treated like a boundary edge by the walks that use it), and a vertex whose faces form
/// several fans gets the faces of all fans but no ordered ring.
class MeshTopology {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;

  MeshTopology() = default;  ///< no vertices
  explicit MeshTopology(const TriangleMesh& mesh);
  /// (Internal) The same, taking over the vertex-face rows that validating `mesh` made.
  MeshTopology(const TriangleMesh& mesh, detail::VertexFaceRows&& rows);

  std::size_t vertexCount() const { return boundary_.size(); }
  std::size_t faceCount() const { return across_.size(); }

  /// Faces using vertex v.
  std::span<const std::uint32_t> faces(std::uint32_t v) const {
    return {faceList_.data() + faceStart_[v], faceList_.data() + faceStart_[v + 1]};
  }
  /// The vertices sharing an edge with v, counter-clockwise seen from outside (around the
  /// normal) when v is manifold; at a boundary vertex the ring starts and ends on the two
  /// boundary neighbours. Unordered for a non-manifold vertex (ringOrdered(v) is false).
  std::span<const std::uint32_t> ring(std::uint32_t v) const {
    return {ringList_.data() + ringStart_[v], ringList_.data() + ringStart_[v + 1]};
  }
  bool ringOrdered(std::uint32_t v) const { return ordered_[v]; }
  /// True for a vertex on an edge used by exactly one face.
  bool boundary(std::uint32_t v) const { return boundary_[v]; }
  const std::vector<bool>& boundaryVertices() const { return boundary_; }
  /// The face across edge e of face f (edge e runs from corner e to corner e + 1), or kNone
  /// at a boundary or non-manifold edge.
  std::uint32_t across(std::uint32_t f, int e) const { return across_[f][e]; }

  /// The vertices within `rings` edges of v (v first, then ring by ring), appended to `out`
  /// after clearing it. `mark` is scratch of vertexCount() entries, all different from
  /// `stamp` on entry (pass an increasing stamp per call to avoid clearing it).
  void kRing(std::uint32_t v, int rings, std::vector<std::uint32_t>& out,
             std::vector<std::uint32_t>& mark, std::uint32_t stamp) const;

 private:
  std::vector<std::uint32_t> faceStart_, faceList_, ringStart_, ringList_;
  std::vector<std::array<std::uint32_t, 3>> across_;
  std::vector<bool> boundary_, ordered_;
};

}  // namespace smurf
