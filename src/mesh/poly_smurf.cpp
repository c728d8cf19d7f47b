// Case 7: triangle meshes (see poly_smurf.h).

#include "smurf/mesh/poly_smurf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "../core/parallel_chunks.h"
#include "embree_scene.h"
#include "mesh_parse.h"
#include "smurf/core/error.h"

namespace smurf {

using detail::CandidateFaces;
using detail::embreeRay;

namespace {

// The per-query state Embree's filter callback sees (RTCIntersectContext comes first, so a
// pointer to it is a pointer to this).
struct QueryContext {
  RTCIntersectContext embree;
  const PolySmurf* self;
  const Ray* ray;
  bool backfaceCulling;
  const std::vector<std::uint32_t>* skip;  // faces already reported by earlier passes
  double minT;                             // and the t they were reported at
  CandidateFaces* collect;                 // all-hits pass: record every candidate (by ray id), reject all
};

}  // namespace

namespace {

// Runs in Embree's traversal for every candidate triangle.
void filter(const RTCFilterFunctionNArguments* args) {
  auto* q = reinterpret_cast<QueryContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (!args->valid[i]) continue;
    const std::uint32_t face = RTCHitN_primID(args->hit, args->N, i);
    if (q->collect) {  // refined after the traversal (see traverseRecording)
      q->collect[RTCRayN_id(args->ray, args->N, i)].push(face);  // the lane's own list
      __builtin_prefetch(&q->self->mesh().triangles[face]);  // its indices, while Embree goes on
      args->valid[i] = 0;
      continue;
    }
    const bool culled = q->backfaceCulling && !q->self->facesRay(face, q->ray->direction);
    const bool done = q->skip && std::find(q->skip->begin(), q->skip->end(), face) != q->skip->end();
    const auto h = culled || done ? std::nullopt : q->self->refineHit(*q->ray, face);
    if (!h || h->t < q->minT) args->valid[i] = 0;  // Embree goes on to the next candidate
  }
}

}  // namespace

// One Embree device for the process: a device costs milliseconds the first time (its thread
// pool and tables) and holds nothing per mesh. Each scene keeps the device alive (Embree
// counts its references), so meshes may outlive this holder at exit. Embree's builds run on
// oneTBB and so follow setMaxThreads, like the library's own loops.
RTCDevice detail::sharedEmbreeDevice() {
  struct Holder {
    RTCDevice device = rtcNewDevice(nullptr);
    ~Holder() {
      if (device) rtcReleaseDevice(device);
    }
  };
  static const Holder holder;  // created once, by the first thread to get here
  if (!holder.device) throw Error("PolySmurf: Embree device creation failed");
  return holder.device;
}

int detail::packetWidth() {
  static const int width = [] {
    const RTCDevice device = sharedEmbreeDevice();
    if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) return 16;
    if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) return 8;
    return 1;
  }();
  return width;
}

// load and fromMesh hand validation's vertex-face rows on to the topology (the same rows it
// would make again: for lucy's 100k faces 3.8 ms on one thread and 3.3 ms on two, most of it
// faulting in 1.4 MB of fresh memory).
std::shared_ptr<PolySmurf> PolySmurf::load(const std::filesystem::path& meshFile,
                                           const PolyOptions& options) {
  MeshReport report;
  detail::VertexFaceRows rows;
  TriangleMesh mesh = detail::readMesh(meshFile, report, rows);
  return std::make_shared<PolySmurf>(Key{}, std::move(mesh), report, meshFile.filename().string(), options,
                                     std::move(rows));
}

std::shared_ptr<PolySmurf> PolySmurf::fromMesh(TriangleMesh mesh, const std::string& name,
                                               const PolyOptions& options) {
  MeshReport report;
  detail::VertexFaceRows rows;
  TriangleMesh valid = detail::validateMesh(std::move(mesh.positions), mesh.triangles, name, report, rows);
  return std::make_shared<PolySmurf>(Key{}, std::move(valid), report, name, options, std::move(rows));
}

std::shared_ptr<PolySmurf> PolySmurf::fromValidatedMesh(TriangleMesh mesh, MeshReport report,
                                                        const std::string& name,
                                                        const PolyOptions& options) {
  return std::make_shared<PolySmurf>(Key{}, std::move(mesh), std::move(report), name, options);
}

PolySmurf::PolySmurf(Key key, TriangleMesh mesh, MeshReport report, std::string name, const PolyOptions& options)
    : PolySmurf(key, std::move(mesh), report, std::move(name), options, detail::VertexFaceRows{}) {}

PolySmurf::PolySmurf(Key, TriangleMesh mesh, MeshReport report, std::string name, const PolyOptions& options,
                     detail::VertexFaceRows&& rows)
    : mesh_(std::move(mesh)), report_(report), name_(std::move(name)), options_(options),
      embree_(std::make_unique<Embree>()) {
  if (mesh_.triangles.empty()) throw InvalidArgument("PolySmurf '" + name_ + "': no triangles");
  for (const Vec3& p : mesh_.positions) bounds_ = bounds_.merged(Bounds{p, p});
  diagonal_ = bounds_.diagonal();
  if (options_.orientOutward) report_.orientationFlipped = smurf::orientOutward(mesh_);
  closed_ = report_.boundaryLoops == 0 && report_.nonManifoldEdges == 0;
  // The topology and the vertex normals beside the Embree scene (neither needs the other):
  // each one's serial stretches leave the other thread work (lucy's surface phase on 2
  // threads: 0.093-0.101 s one after the other, 0.083-0.086 s side by side).
  auto topologyAndNormals = [&] {
    // After any flip: rings turn around the outward normal (a flip keeps each vertex's faces).
    topology_ = MeshTopology(mesh_, std::move(rows));
    vertexNormals_ = smurf::vertexNormals(mesh_, topology_, options_.weighting);
  };
  detail::parallelInvoke(0, topologyAndNormals, [this] { buildScene(); });
}

// The Embree scene, built once; queries are thread-safe from here on.
void PolySmurf::buildScene() {
  const std::size_t nv = mesh_.positions.size(), nt = mesh_.triangles.size();
  const RTCDevice device = detail::sharedEmbreeDevice();
  embree_->scene = rtcNewScene(device);
  if (!embree_->scene) throw Error("PolySmurf '" + name_ + "': Embree scene creation failed");
  embree_->box = detail::RayBox(bounds_);
  // Filters are passed per query (only the queries that need one pay for it).
  rtcSetSceneFlags(embree_->scene, options_.robust ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
                                                  : RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  const RTCBuildQuality quality = options_.bvhQuality == BvhQuality::Low ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM;
  rtcSetSceneBuildQuality(embree_->scene, quality);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(geom, quality);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (!vb || !ib) throw Error("PolySmurf '" + name_ + "': Embree buffer allocation failed");
  for (std::size_t i = 0; i < nv; ++i) {
    for (int a = 0; a < 3; ++a) vb[3 * i + a] = float(mesh_.positions[i][a]);
  }
  for (std::size_t i = 0; i < nt; ++i) {
    for (int a = 0; a < 3; ++a) ib[3 * i + a] = mesh_.triangles[i][a];
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(embree_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(embree_->scene);
}

PolySmurf::~PolySmurf() = default;

Vec3 PolySmurf::faceNormal(std::size_t f) const {
  const auto& t = mesh_.triangles[f];
  return glm::normalize(glm::cross(mesh_.positions[t[1]] - mesh_.positions[t[0]],
                                   mesh_.positions[t[2]] - mesh_.positions[t[0]]));
}

bool PolySmurf::facesRay(std::uint32_t f, const Vec3& direction) const {
  const auto& t = mesh_.triangles[f];
  const Vec3& a = mesh_.positions[t[0]];
  return glm::dot(glm::cross(mesh_.positions[t[1]] - a, mesh_.positions[t[2]] - a), direction) < 0.0;
}

// The hit with triangle `face` in double precision: t from its plane, barycentrics there.
std::optional<Hit> PolySmurf::refineHit(const Ray& ray, std::uint32_t face) const {
  Hit h;
  double facing = 0.0;
  if (!refineInto(ray, face, h, facing)) return std::nullopt;
  return h;
}

// refineHit into h; false where it has no hit. `facing` is the dot product of the face's
// (unnormalised) normal with the ray's direction: negative where facesRay is true, the same
// bits as it computes.
bool PolySmurf::refineInto(const Ray& ray, std::uint32_t face, Hit& h, double& facing) const {
  const auto& t = mesh_.triangles[face];
  const Vec3& a = mesh_.positions[t[0]];
  const Vec3 e1 = mesh_.positions[t[1]] - a, e2 = mesh_.positions[t[2]] - a;
  const Vec3 n = glm::cross(e1, e2);
  facing = glm::dot(n, ray.direction);
  if (facing == 0.0) return false;  // the ray lies in the triangle's plane
  h.t = glm::dot(n, a - ray.origin) / facing;
  if (!(h.t > ray.tMin && h.t < ray.tMax)) return false;
  const Vec3 p = ray.at(h.t) - a;
  const double nn = glm::dot(n, n);
  h.u = glm::dot(glm::cross(p, e2), n) / nn;  // weight of vertex 1
  h.v = glm::dot(glm::cross(e1, p), n) / nn;  // weight of vertex 2
  h.primitive = face;
  h.member = 0;
  return true;
}

// Embree's single-precision traversal can report a face next to the one the ray crosses
// (a ray through or near a vertex or an edge): its plane's t is then off by the dihedral
// angle's second-order amount (1e-7 relative measured on an icosphere's vertices), and the
// point lies just outside it. Walk across the edge opposite the most negative barycentric
// weight while that brings the point closer to inside, and take the face that holds it.
// h is the hit; `facing` as refineInto's, of h's face. False where the face has no hit.
//
// A point within 1e-12 of an edge or a vertex (in barycentric weight) is held by every face
// there, and which of them Embree reports depends on its traversal (one ray or a packet, whose
// leaves come in another order): such a hit goes to the face around the corners that holds it
// best, whichever face the walk ended on (canonicalFace).
bool PolySmurf::containingHit(const Ray& ray, std::uint32_t face, Hit& h, double& facing) const {
  if (!refineInto(ray, face, h, facing)) return false;
  double inside = std::min({1.0 - h.u - h.v, h.u, h.v});
  if (inside >= 1e-12) return true;  // most hits: inside the face, away from its edges
  if (inside < -1e-12) {
    walkToContaining(ray, h, facing);
    inside = std::min({1.0 - h.u - h.v, h.u, h.v});
  }
  if (inside >= -1e-12 && inside < 1e-12) canonicalFace(ray, h, facing, inside);
  return true;
}

// Among the faces around h's corners, the one that holds h's point best (the largest smallest
// barycentric weight; the lower index on a tie). Every face at the point's edge or vertex is
// among them, and a face that does not touch that edge or vertex holds the point by less than
// -1e-12 (on a mesh whose edges are longer than 1e-12 of its faces' size), so the choice does
// not depend on which of the faces there h was found on.
void PolySmurf::canonicalFace(const Ray& ray, Hit& h, double& facing, double inside) const {
  const auto corners = mesh_.triangles[h.primitive];
  for (std::uint32_t v : corners) {
    for (std::uint32_t g : topology_.faces(v)) {
      if (g == h.primitive) continue;
      Hit other;
      double otherFacing = 0.0;
      if (!refineInto(ray, g, other, otherFacing)) continue;
      const double w = std::min({1.0 - other.u - other.v, other.u, other.v});
      if (w > inside || (w == inside && g < h.primitive)) {
        h = other;
        facing = otherFacing;
        inside = w;
      }
    }
  }
}

void PolySmurf::walkToContaining(const Ray& ray, Hit& h, double& facing) const {
  auto worst = [](const Hit& x, int& corner) {
    const double w[3] = {1.0 - x.u - x.v, x.u, x.v};
    corner = int(std::min_element(w, w + 3) - w);
    return w[corner];
  };
  int corner = 0;
  for (int step = 0; step < 8; ++step) {
    const double inside = worst(h, corner);
    if (inside >= -1e-12) break;  // in the face, to rounding
    // Edge e joins corners e and e + 1: the one opposite corner c is (c + 1) % 3.
    const std::uint32_t g = topology_.across(h.primitive, (corner + 1) % 3);
    if (g == MeshTopology::kNone) break;
    Hit next;
    double nextFacing = 0.0;
    int unused = 0;
    if (!refineInto(ray, g, next, nextFacing) || !(worst(next, unused) > inside)) break;
    h = next;
    facing = nextFacing;
  }
}

namespace {

// Hits in order along the ray; equal t (copies of one crossing) by face, so that merging them
// is deterministic.
bool alongRay(const Hit& a, const Hit& b) { return a.t < b.t || (a.t == b.t && a.primitive < b.primitive); }


}  // namespace

// One Embree traversal: the nearest face whose double-precision hit is valid, not culled,
// not in `skip` and not before minT (the filter decides each candidate in double precision).
std::optional<Hit> PolySmurf::nearest(const Ray& ray, const std::vector<std::uint32_t>* skip,
                                      double minT) const {
  QueryContext q{{}, this, &ray, options_.backfaceCulling, skip, minT, nullptr};
  rtcInitIntersectContext(&q.embree);
  q.embree.filter = filter;
  RTCRayHit rh;
  if (!embreeRay(ray, embree_->box, *this, rh)) return std::nullopt;
  rtcIntersect1(embree_->scene, &q.embree, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return refineHit(ray, rh.hit.primID);
}

// Hits one after another (Embree's "next hit" by multiple passes): each pass finds the
// nearest face not yet reported at or beyond the last hit's t, and a pass restarted at the
// last hit looks for anything left. The careful path, taken when the one-pass list below
// is not self-consistent, and with back-face culling (whose lists cannot be checked).
void PolySmurf::hitsByPasses(const Ray& ray, std::vector<Hit>& out) const {
  const std::size_t first = out.size();
  std::vector<std::uint32_t> reported;
  double last = -std::numeric_limits<double>::infinity();
  const double tol = 1e-9 * diagonal_ / glm::length(ray.direction), merge = crossingTolerance(ray);
  for (std::size_t pass = 0; pass <= mesh_.triangles.size(); ++pass) {
    auto h = nearest(ray, &reported, last - tol);
    if (!h && !out.empty()) {
      // Embree sees the ray in single precision from its origin; far from the origin that
      // ray can slip past the mesh (measured: the exit after an entry through a vertex). A
      // ray restarted at the last hit, rounded afresh, finds what is left.
      const Ray rest{ray.at(last), ray.direction, tol, ray.tMax - last};
      if (auto r = nearest(rest, &reported, -std::numeric_limits<double>::infinity())) {
        h = refineHit(ray, r->primitive);
      }
    }
    if (!h) break;
    reported.push_back(h->primitive);
    last = std::max(last, h->t);
    addCrossing(*h, merge, out, first);
  }
}

// A ray through an edge or a vertex meets every triangle there, at t that differ only by
// rounding (and Embree's single-precision test accepts faces a hair outside): hits on faces
// sharing a vertex within 1e-7 of the mesh size along the ray are one crossing, reported on
// the face that holds it best (largest smallest barycentric). Hits on faces that share no
// vertex are separate sheets and stay separate however close. mergeCrossing: true when h
// (at or after last along the ray) is last's crossing, which then keeps the better of the
// two; `tol` is crossingTolerance. addCrossing appends h to the crossings out[first, end)
// unless it merges into the last of them.
bool PolySmurf::mergeCrossing(Hit& last, const Hit& h, double tol) const {
  if (!sameCrossing(last, h, tol)) return false;
  if (holdsBetter(h, last)) last = h;
  return true;
}

bool PolySmurf::sameCrossing(const Hit& last, const Hit& h, double tol) const {
  const auto& a = mesh_.triangles[last.primitive];
  const auto& b = mesh_.triangles[h.primitive];
  bool adjacent = false;
  for (std::uint32_t x : a) adjacent |= x == b[0] || x == b[1] || x == b[2];
  return adjacent && !(h.t - last.t > tol);
}

// True when h lies further inside its face than g does in its own (larger smallest barycentric).
bool PolySmurf::holdsBetter(const Hit& h, const Hit& g) {
  auto inside = [](const Hit& q) { return std::min({1.0 - q.u - q.v, q.u, q.v}); };
  return inside(h) > inside(g);
}

void PolySmurf::addCrossing(const Hit& h, double tol, std::vector<Hit>& out, std::size_t first) const {
  if (out.size() == first || !mergeCrossing(out.back(), h, tol)) out.push_back(h);
}

// How far apart along the ray (in t) two hits of one crossing may lie: 1e-7 of the mesh size.
double PolySmurf::crossingTolerance(const Ray& ray) const {
  return 1e-7 * diagonal_ / glm::length(ray.direction);
}

// One traversal whose filter records every candidate face and rejects it. The faces are
// refined in double precision afterwards, not inside the traversal: their triangles and
// corners are then independent loads that the processor overlaps, where inside the traversal
// each candidate's cache misses stalled it in turn.
void PolySmurf::traverseRecording(const Ray& ray, CandidateFaces& faces) const {
  QueryContext q{{}, this, &ray, false, nullptr, -std::numeric_limits<double>::infinity(), &faces};
  rtcInitIntersectContext(&q.embree);
  q.embree.filter = filter;
  RTCRayHit rh;
  if (embreeRay(ray, embree_->box, *this, rh)) rtcIntersect1(embree_->scene, &q.embree, &rh);
}

// traverseRecording for `width` (detail::packetWidth()) coherent rays as one Embree packet:
// faces[k] receives ray k's candidates.
void PolySmurf::traverseRecordingPacket(const Ray* rays, std::size_t width, CandidateFaces* faces) const {
  QueryContext q{{}, this, nullptr, false, nullptr, -std::numeric_limits<double>::infinity(), faces};
  rtcInitIntersectContext(&q.embree);
  q.embree.filter = filter;
  alignas(64) int valid[16];
  if (width == 16) {
    alignas(64) RTCRayHit16 p;
    detail::intersectPacket<RTCRayHit16, 16>(embree_->scene, embree_->box, *this, rays, q.embree, p, valid);
  } else {
    alignas(64) RTCRayHit8 p;
    detail::intersectPacket<RTCRayHit8, 8>(embree_->scene, embree_->box, *this, rays, q.embree, p, valid);
  }
}

void PolySmurf::allCandidates(const Ray& ray, std::vector<Hit>& all) const {
  CandidateFaces faces;
  traverseRecording(ray, faces);
  for (std::size_t i = 0; i < faces.count; ++i) {
    if (auto h = refineHit(ray, faces[i])) all.push_back(*h);
  }
}

// Along a ray, crossings alternate between entering (against the face normal) and leaving,
// and a ray with no end leaves last.
bool PolySmurf::crossingsAlternate(const Ray& ray, const std::vector<Hit>& out, std::size_t first) const {
  for (std::size_t i = first; i < out.size(); ++i) {
    const bool entering = facesRay(out[i].primitive, ray.direction);
    if (i > first && entering == facesRay(out[i - 1].primitive, ray.direction)) return false;
    if (i + 1 == out.size() && std::isinf(ray.tMax) && entering) return false;
  }
  return true;
}

// On a closed mesh: is the ray's start inside? The crossings of the ray going back from there
// (one recording traversal) are odd in number exactly when it is. Empty when the ray has no
// start (tMin = -inf) or the backward ray is itself not self-consistent.
std::optional<bool> PolySmurf::startsInside(const Ray& ray) const {
  if (!std::isfinite(ray.tMin)) return std::nullopt;
  const Ray back{ray.at(ray.tMin), -ray.direction, 0.0, std::numeric_limits<double>::infinity()};
  std::vector<Hit> all, crossings;
  allCandidates(back, all);
  std::sort(all.begin(), all.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
  const double merge = crossingTolerance(back);
  for (const Hit& h : all) addCrossing(h, merge, crossings, 0);
  if (!crossingsAlternate(back, crossings, 0)) return std::nullopt;
  return crossings.size() % 2 == 1;
}

// The last resort for a ray whose crossings Embree's single-precision traversal cannot all
// see (measured: a ray exactly through a vertex, far from its origin, slipping between the
// vertex's faces in every pass). Candidate faces come from the hits found so far and from
// four rays offset sideways by 1e-6 of the mesh size, which pass beside the vertex and meet
// one of its faces; every face around a vertex of a candidate is then tested against the
// ray itself in double precision, a hit counting when its barycentrics are no further than
// 1e-12 outside the triangle, and the crossings are rebuilt from those tests alone.
void PolySmurf::rescueCrossings(const Ray& ray, std::vector<Hit>& out, std::size_t first) const {
  std::vector<std::uint32_t> candidates;
  for (std::size_t i = first; i < out.size(); ++i) candidates.push_back(out[i].primitive);
  const Vec3 d = glm::normalize(ray.direction), a = anyPerpendicular(d), b = glm::cross(d, a);
  const double offset = 1e-6 * diagonal_;
  std::vector<Hit> found;
  for (const Vec3& side : {a, -a, b, -b}) {
    Ray beside = ray;
    beside.origin += offset * side;
    found.clear();
    allCandidates(beside, found);
    for (const Hit& h : found) candidates.push_back(h.primitive);
  }
  std::vector<std::uint32_t> faces;
  for (std::uint32_t f : candidates) {
    for (std::uint32_t v : mesh_.triangles[f]) {
      for (std::uint32_t g : topology_.faces(v)) faces.push_back(g);
    }
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::vector<Hit> exact;
  for (std::uint32_t f : faces) {
    const auto h = refineHit(ray, f);
    if (h && std::min({1.0 - h->u - h->v, h->u, h->v}) >= -1e-12) exact.push_back(*h);
  }
  std::sort(exact.begin(), exact.end(), alongRay);
  out.resize(first);
  const double merge = crossingTolerance(ray);
  for (const Hit& h : exact) addCrossing(h, merge, out, first);
}

void PolySmurf::intersectAll(const Ray& ray, std::vector<Hit>& out) const {
  if (options_.backfaceCulling) return hitsByPasses(ray, out);
  CandidateFaces faces;
  traverseRecording(ray, faces);
  for (std::size_t k = 0; k < faces.count; ++k) prefetchCorners(faces[k], false);  // all at once
  crossingsFrom(ray, faces, out);
}

// The crossings of `ray` from the candidate faces of its recording traversal: refined in
// double precision, sorted, with the copies of a crossing through an edge or a vertex merged.
void PolySmurf::crossingsFrom(const Ray& ray, const CandidateFaces& faces, std::vector<Hit>& out) const {
  // Refined on the stack (most rays have a few candidates) with each face's side, sorted and
  // merged there, then appended to `out`.
  struct Crossing {  // no initialisers: the array below is not cleared for every ray
    Hit hit;
    bool entering;
  };
  constexpr std::size_t kLocal = 32;
  union Local {
    Local() {}
    Crossing at[kLocal];
  } local;
  std::vector<Crossing> spill;
  if (faces.count > kLocal) spill.resize(faces.count);
  Crossing* c = faces.count > kLocal ? spill.data() : local.at;
  std::size_t n = 0;
  for (std::size_t i = 0; i < faces.count; ++i) {
    double facing = 0.0;
    if (containingHit(ray, faces[i], c[n].hit, facing)) c[n++].entering = facing < 0.0;
  }
  std::sort(c, c + n, [](const Crossing& a, const Crossing& b) { return alongRay(a.hit, b.hit); });
  std::size_t end = 0;  // c[0, end) holds the crossings so far
  if (n > 1) {
    const double tol = crossingTolerance(ray);
    for (std::size_t i = 0; i < n; ++i) {
      if (end > 0 && sameCrossing(c[end - 1].hit, c[i].hit, tol)) {
        if (holdsBetter(c[i].hit, c[end - 1].hit)) c[end - 1] = c[i];
      } else {
        c[end++] = c[i];
      }
    }
  } else {
    end = n;
  }
  // Along a ray, crossings alternate between entering (against the face normal) and leaving,
  // and a ray with no end leaves last (crossingsAlternate, from the sides refined above).
  bool alternate = end == 0 || !(std::isinf(ray.tMax) && c[end - 1].entering);
  for (std::size_t i = 1; i < end && alternate; ++i) alternate = c[i].entering != c[i - 1].entering;
  const std::size_t first = out.size();
  if (alternate) {
    out.reserve(first + end);
    for (std::size_t i = 0; i < end; ++i) out.push_back(c[i].hit);
  } else {
    // Where Embree's single-precision traversal lost a crossing (measured at vertices, far
    // from the ray origin) the crossings stop alternating, and the careful multi-pass path
    // redoes the ray. An open mesh can break the pattern legitimately (a ray through a hole):
    // it then just takes the careful path.
    hitsByPasses(ray, out);
    alternate = closed_ && crossingsAlternate(ray, out, first);
  }
  // On a closed mesh, crossings that still do not alternate have lost one, and so has a ray
  // whose first crossing leaves although it starts outside.
  if (closed_ && (!alternate || (out.size() > first && leavesFromOutside(ray, facesRay(out[first].primitive, ray.direction))))) {
    rescueCrossings(ray, out, first);
  }
}

// A closed mesh's first crossing (entering or not) leaves only when the ray starts inside; a
// lost entry looks the same, and the ray's start tells them apart.
bool PolySmurf::leavesFromOutside(const Ray& ray, bool entering) const {
  return !entering && startsInside(ray) == false;
}

// The plain traversal (no filter), then the nearest face in double precision. Should the
// double-precision hit fall outside (tMin, tMax) — Embree sees the ray with a little slack at
// both ends — the filtered traversal decides.
std::optional<Hit> PolySmurf::intersectFirst(const Ray& ray) const {
  if (options_.backfaceCulling) return nearest(ray, nullptr, -std::numeric_limits<double>::infinity());
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  if (!embreeRay(ray, embree_->box, *this, rh)) return std::nullopt;
  rtcIntersect1(embree_->scene, &ctx, &rh);
  const bool hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  // The corners and their normals at once: the refinement waits for the corners, and the
  // normals (wanted by most callers next) then arrive in the same wait, not after it.
  if (hit) prefetchCorners(rh.hit.primID, true);
  return finishFirst(ray, hit, rh.hit.primID);
}

// What the plain traversal's face (if any) becomes in double precision.
std::optional<Hit> PolySmurf::finishFirst(const Ray& ray, bool embreeHit, std::uint32_t face) const {
  if (!embreeHit) return std::nullopt;
  Hit h;
  double facing = 0.0;
  if (!containingHit(ray, face, h, facing)) return nearest(ray, nullptr, -std::numeric_limits<double>::infinity());
  // A closed mesh left first from outside: an entry was lost; the hit list finds it.
  if (closed_ && leavesFromOutside(ray, facing < 0.0)) {
    std::vector<Hit> hits;
    intersectAll(ray, hits);
    if (!hits.empty()) return hits.front();
  }
  return h;
}

const MeshCurvature& PolySmurf::curvature() const {
  std::call_once(curvatureOnce_, [this] {
    curvature_ = estimateCurvature(mesh_, topology_, vertexNormals_, options_.curvature);
  });
  return curvature_;
}

void PolySmurf::evaluate(const SmurfPoint& p, Quantities wanted) const {
  if (wanted.contains(Quantity::Position)) setPosition(p, rayPoint(p));
  const Hit& h = p.hit();
  if (wanted.contains(Quantity::Normal)) {
    const auto& t = mesh_.triangles[h.primitive];
    const Vec3 n = (1.0 - h.u - h.v) * vertexNormals_[t[0]] + h.u * vertexNormals_[t[1]] +
                   h.v * vertexNormals_[t[2]];
    const double l = glm::length(n);
    setNormal(p, l > 0.0 ? n / l : faceNormal(h.primitive));  // Phong, or flat where it cancels
  }
  if (wanted.contains(Quantity::Curvature)) {
    setCurvature(p, curvature().interpolate(mesh_, h.primitive, h.u, h.v, p.normal()));
  }
}

// The surface-curve walk (SMURF paper, case 7). The cutting plane through the start point
// has normal m = n x tangent; each vertex gets the sign of its distance to it, zero counting
// as positive (a symbolic perturbation that every face sees alike), so each face the curve
// crosses has exactly two edges with a sign change and the walk enters through one and
// leaves through the other. A closed curve (the plane cuts a closed mesh in a loop) is
// detected when the walk re-enters the start face, and the distance is taken modulo its
// length, so no distance makes the walk run forever.
std::optional<SmurfPoint> PolySmurf::stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance,
                                               double /*tolerance: the walk is exact*/) const {
  const std::uint32_t start = from.hit().primitive;
  if (start >= mesh_.triangles.size()) {
    throw InvalidArgument("PolySmurf '" + name_ + "': step from a point without a face of this mesh");
  }
  const Vec3 p0 = from.position();
  const Vec3 m = glm::normalize(glm::cross(from.normal(), tangent));
  auto positive = [&](std::uint32_t v) { return glm::dot(m, mesh_.positions[v] - p0) >= 0.0; };
  // Where the plane crosses edge e of face f (its end points have opposite signs).
  auto crossing = [&](std::uint32_t f, int e) {
    const Vec3 &a = mesh_.positions[mesh_.triangles[f][e]], &b = mesh_.positions[mesh_.triangles[f][(e + 1) % 3]];
    const double sa = glm::dot(m, a - p0), sb = glm::dot(m, b - p0);
    return a + (sa / (sa - sb)) * (b - a);
  };
  auto changes = [&](std::uint32_t f, int e) {
    return positive(mesh_.triangles[f][e]) != positive(mesh_.triangles[f][(e + 1) % 3]);
  };
  // The exit edge of the start face: the crossing ahead along the tangent.
  int firstExit = -1;
  double ahead = -std::numeric_limits<double>::infinity();
  for (int e = 0; e < 3; ++e) {
    if (!changes(start, e)) continue;
    const double d = glm::dot(crossing(start, e) - p0, tangent);
    if (d > ahead) {
      ahead = d;
      firstExit = e;
    }
  }
  if (firstExit < 0) return std::nullopt;  // the plane holds the face (normal ~ tangent)
  auto finish = [&](std::uint32_t f, const Vec3& x) -> std::optional<SmurfPoint> {
    const auto& t = mesh_.triangles[f];
    const Vec3 &a = mesh_.positions[t[0]], &b = mesh_.positions[t[1]], &c = mesh_.positions[t[2]];
    const Vec3 n = glm::cross(b - a, c - a);
    const double nn = glm::dot(n, n);
    Hit h;
    h.u = std::clamp(glm::dot(glm::cross(x - a, c - a), n) / nn, 0.0, 1.0);
    h.v = std::clamp(glm::dot(glm::cross(b - a, x - a), n) / nn, 0.0, 1.0 - h.u);
    h.primitive = f;
    return makePoint(from, (1.0 - h.u - h.v) * a + h.u * b + h.v * c, h);
  };
  double remaining = distance;
  bool wrapped = false;
  for (;;) {
    std::uint32_t f = start;
    int exit = firstExit;
    Vec3 cur = p0;
    bool restart = false;
    for (std::size_t crossed = 0;; ++crossed) {
      const Vec3 q = crossing(f, exit);
      const double len = glm::length(q - cur);
      if (remaining <= len) return finish(f, len > 0.0 ? cur + (remaining / len) * (q - cur) : cur);
      remaining -= len;
      cur = q;
      const std::uint32_t g = topology_.across(f, exit);
      if (g == MeshTopology::kNone) return std::nullopt;  // a boundary: the curve ends
      // Enter g through the shared edge; leave through its other sign-changing edge.
      const auto& ft = mesh_.triangles[f];
      const std::uint32_t a = ft[exit], b = ft[(exit + 1) % 3];
      int entry = -1, next = -1;
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t x = mesh_.triangles[g][e], y = mesh_.triangles[g][(e + 1) % 3];
        if ((x == a && y == b) || (x == b && y == a)) {
          entry = e;
        } else if (changes(g, e)) {
          next = e;
        }
      }
      if (entry < 0 || next < 0) return std::nullopt;  // inconsistent input (cannot happen on valid faces)
      f = g;
      exit = next;
      if (f == start && !wrapped) {
        // Back in the start face: the plane curve is closed. Its length is what was walked
        // plus the rest of the way to p0; walk the distance modulo that from p0 again.
        const double loop = (distance - remaining) + glm::length(p0 - cur);
        if (remaining > glm::length(p0 - cur) && loop > 0.0) {
          remaining = std::fmod(distance, loop);
          wrapped = true;
          restart = true;
          break;
        }
      }
      if (crossed > 4 * mesh_.triangles.size() + 16) {
        throw NumericalError("PolySmurf '" + name_ + "': the step walk did not close or end");
      }
    }
    if (!restart) break;
  }
  return std::nullopt;
}

}  // namespace smurf
