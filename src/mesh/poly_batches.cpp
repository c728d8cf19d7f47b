// PolySmurf's prefetching fast paths: rays in groups whose memory loads overlap (see
// poly_smurf.h). Each answers bit for bit what the one-ray path of poly_smurf.cpp answers, its
// plain reference (test PolySmurf.BatchesAreFirstHitAndHitListBitForBit); the prefetches are
// hints and change no result.

#include <algorithm>
#include <array>
#include <limits>
#include <span>

#include "embree_scene.h"
#include "smurf/mesh/poly_smurf.h"

namespace smurf {

using detail::CandidateFaces;
using detail::embreeRay;

// A face's corner positions, and with `normals` its vertex normals. Reading the face's
// vertex indices waits for them unless they are in the cache already (the recording filter
// and the batch functions fetch them first).
void PolySmurf::prefetchCorners(std::uint32_t face, bool normals) const {
  for (std::uint32_t v : mesh_.triangles[face]) {  // both ends: a Vec3 may straddle two lines
    __builtin_prefetch(&mesh_.positions[v]);
    __builtin_prefetch(reinterpret_cast<const char*>(&mesh_.positions[v]) + sizeof(Vec3) - 1);
    if (!normals) continue;
    __builtin_prefetch(&vertexNormals_[v]);
    __builtin_prefetch(reinterpret_cast<const char*>(&vertexNormals_[v]) + sizeof(Vec3) - 1);
  }
}

// Hit lists in groups of 32 rays, as intersectFirstMany: all traversals first (recording the
// candidates, whose vertex indices the filter prefetches; coherent runs as one packet, as
// there), then the candidates' corners prefetched, then each ray's crossings. A packet records
// a ray's candidates in another order, which the sort by t and face undoes, and containingHit
// settles the face of a crossing through an edge or a vertex; the results are those of
// intersectAll, bit for bit (tested as for first hits).
void PolySmurf::intersectAllMany(std::span<const Ray> rays, std::span<std::vector<Hit>> out) const {
  if (options_.backfaceCulling) return Smurf::intersectAllMany(rays, out);
  constexpr std::size_t kGroup = 32;
  std::array<CandidateFaces, kGroup> faces;
  const std::size_t width = options_.robust ? std::size_t(detail::packetWidth()) : 1;
  for (std::size_t begin = 0; begin < rays.size(); begin += kGroup) {
    const std::size_t n = std::min(kGroup, rays.size() - begin);
    for (std::size_t i = 0; i < n; ++i) {
      faces[i].count = 0;
      faces[i].more.clear();
    }
    for (std::size_t i = 0; i < n;) {
      const Ray* r = rays.data() + begin + i;
      if (width > 1 && i + width <= n && detail::coherentRun(r, width, diagonal_)) {
        traverseRecordingPacket(r, width, &faces[i]);
        i += width;
      } else {
        traverseRecording(*r, faces[i++]);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < faces[i].count; ++k) prefetchCorners(faces[i][k], false);
    }
    for (std::size_t i = 0; i < n; ++i) crossingsFrom(rays[begin + i], faces[i], out[begin + i]);
  }
}

namespace {

constexpr std::uint32_t kMiss = std::numeric_limits<std::uint32_t>::max();

// The faces a packet's rays end on (kMiss for none).
template <class Packet, int N>
void packetFaces(RTCScene scene, const detail::RayBox& box, const Smurf& mesh, const Ray* rays, std::uint32_t* face) {
  alignas(64) Packet p;
  alignas(64) int valid[N];
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  detail::intersectPacket<Packet, N>(scene, box, mesh, rays, ctx, p, valid);
  for (int k = 0; k < N; ++k) {
    face[k] = valid[k] && p.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID ? p.hit.primID[k] : kMiss;
  }
}

}  // namespace

// Many first hits, in groups: all traversals of a group first, each followed by a prefetch
// of its face's vertex indices; then each face's corners and vertex normals are prefetched;
// then the faces are refined. The refinement's cache misses then overlap with each other and
// with other rays' traversals instead of stalling each ray in turn. (A rolling pipeline, stages
// a few rays apart, was measured slower.) With robust traversal, rays that come in coherent
// runs of Embree's native packet width (16 or 8: a camera's pixels) are traversed as one packet,
// which Embree traverses about 3x faster than its rays one by one on camera rays. The packet's
// watertight traversal ends on the face the ray's own traversal ends on, or, through an edge
// or a vertex, on another face there (its leaves come in another order), which containingHit
// resolves to the same face; the results are those of intersectFirst, bit for bit (the test
// aims coherent runs at vertices and edge midpoints too). Embree's default traversal, whose
// cracks its one-ray and packet kernels need not share, always goes ray by ray.
void PolySmurf::intersectFirstMany(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const {
  if (options_.backfaceCulling) return Smurf::intersectFirstMany(rays, hits);
  constexpr std::size_t kGroup = 32;  // 16, 32 and 64 measured alike
  std::array<std::uint32_t, kGroup> face;
  const std::size_t width = options_.robust ? std::size_t(detail::packetWidth()) : 1;
  for (std::size_t begin = 0; begin < rays.size(); begin += kGroup) {
    const std::size_t n = std::min(kGroup, rays.size() - begin);
    for (std::size_t i = 0; i < n;) {
      const Ray* r = rays.data() + begin + i;
      if (width > 1 && i + width <= n && detail::coherentRun(r, width, diagonal_)) {
        if (width == 16) packetFaces<RTCRayHit16, 16>(embree_->scene, embree_->box, *this, r, &face[i]);
        else packetFaces<RTCRayHit8, 8>(embree_->scene, embree_->box, *this, r, &face[i]);
        for (std::size_t k = i; k < i + width; ++k) {
          if (face[k] != kMiss) __builtin_prefetch(&mesh_.triangles[face[k]]);
        }
        i += width;
        continue;
      }
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh;
      face[i] = kMiss;
      if (embreeRay(*r, embree_->box, *this, rh)) {
        rtcIntersect1(embree_->scene, &ctx, &rh);
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) face[i] = rh.hit.primID;
      }
      if (face[i] != kMiss) __builtin_prefetch(&mesh_.triangles[face[i]]);
      ++i;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (face[i] != kMiss) prefetchCorners(face[i], true);
    }
    for (std::size_t i = 0; i < n; ++i) {
      hits[begin + i] = finishFirst(rays[begin + i], face[i] != kMiss, face[i]);
    }
  }
}

}  // namespace smurf
