// PolySmurf's prefetching fast paths: rays in groups whose memory loads overlap (see
// poly_smurf.h). Each answers bit for bit what the one-ray path of poly_smurf.cpp answers, its
// plain reference (test PolySmurf.BatchesAreFirstHitAndHitListBitForBit); the prefetches are
// hints and change no result.

#include <algorithm>
#include <array>
#include <limits>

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
// candidates, whose vertex indices the filter prefetches), then the candidates' corners
// prefetched, then each ray's crossings. Results are those of intersectAll, bit for bit.
void PolySmurf::intersectAllMany(std::span<const Ray> rays, std::span<std::vector<Hit>> out) const {
  if (options_.backfaceCulling) return Smurf::intersectAllMany(rays, out);
  constexpr std::size_t kGroup = 32;
  std::array<CandidateFaces, kGroup> faces;
  for (std::size_t begin = 0; begin < rays.size(); begin += kGroup) {
    const std::size_t n = std::min(kGroup, rays.size() - begin);
    for (std::size_t i = 0; i < n; ++i) {
      faces[i].count = 0;
      faces[i].more.clear();
      traverseRecording(rays[begin + i], faces[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < faces[i].count; ++k) prefetchCorners(faces[i][k], false);
    }
    for (std::size_t i = 0; i < n; ++i) crossingsFrom(rays[begin + i], faces[i], out[begin + i]);
  }
}

// Many first hits, in groups: all traversals of a group first, each followed by a prefetch
// of its face's vertex indices; then each face's corners and vertex normals are prefetched;
// then the faces are refined. The refinement's cache misses (measured: most of smurf's time
// over Embree's on random rays, docs/benchmarks.md) then overlap with each other and with
// other rays' traversals instead of stalling each ray in turn. (A rolling pipeline, stages a
// few rays apart, was measured slower.) Results are those of intersectFirst, bit for bit.
void PolySmurf::intersectFirstMany(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const {
  if (options_.backfaceCulling) return Smurf::intersectFirstMany(rays, hits);
  constexpr std::size_t kGroup = 32;  // 16, 32 and 64 measured alike
  constexpr std::uint32_t kMiss = std::numeric_limits<std::uint32_t>::max();
  std::array<std::uint32_t, kGroup> face;
  for (std::size_t begin = 0; begin < rays.size(); begin += kGroup) {
    const std::size_t n = std::min(kGroup, rays.size() - begin);
    for (std::size_t i = 0; i < n; ++i) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh;
      face[i] = kMiss;
      if (!embreeRay(rays[begin + i], embree_->box, *this, rh)) continue;
      rtcIntersect1(embree_->scene, &ctx, &rh);
      face[i] = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.hit.primID : kMiss;
      if (face[i] != kMiss) __builtin_prefetch(&mesh_.triangles[face[i]]);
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
