// PolySmurf ray casting against raw Embree on the same rays, one thread, in both traversal
// modes (PolyOptions::robust, each against raw Embree in the same mode): first hits with
// position and interpolated normal, and all hits, for a 512x512 camera and 2e5 random rays
// on the bunny and lucy; and whole rendered pictures with 1 and 2 threads (the speed-up).
//
//   mesh_bench [data-dir]   (default ../shared/data)

#include <embree3/rtcore.h>
#include <smurf/smurf.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <span>
#include <vector>

#include "embree_buffers.h"

namespace {

using smurf::Vec3;

double seconds(const std::function<void()>& f) {
  double best = 1e300;
  for (int pass = 0; pass < 3; ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// The peer: what a user would write with Embree alone (float scene), in the traversal mode
// smurf runs in (default, or RTC_SCENE_FLAG_ROBUST), in two versions. Bare: the traversal
// only, first hits on a scene without any filter, all hits on one whose geometry has a
// counting filter (a filter on the geometry is called for every candidate, also by first-hit
// rays). Same output: what smurf's query returns, computed in single precision the way an
// Embree user would: for a first hit the position org + t dir and the Phong normal
// interpolated from float vertex normals through the user's own index array (rtcInterpolate
// would be slower: it is generic over buffers); for all hits every candidate (t, face)
// recorded by the filter and sorted by t (edge copies are not merged).
struct RawEmbree {
  RTCDevice device;
  RTCScene scene, counting, recording;
  std::vector<std::array<unsigned, 3>> triangles;
  std::vector<std::array<float, 3>> normals;
  // The filter's view of the context: Embree's, then the counter or the hit record.
  struct Context {
    RTCIntersectContext ctx;
    long* count;
    std::vector<std::pair<float, unsigned>>* hits;
  };
  enum class Filter { None, Counting, Recording };
  RTCScene build(const smurf::TriangleMesh& m, Filter filter, RTCSceneFlags flags) const {
    RTCScene s = rtcNewScene(device);
    rtcSetSceneFlags(s, flags);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    smurf::bench::setTriangleBuffers(g, m);
    if (filter == Filter::Counting) {
      rtcSetGeometryIntersectFilterFunction(g, [](const RTCFilterFunctionNArguments* args) {
        ++*reinterpret_cast<const Context*>(args->context)->count;
        args->valid[0] = 0;
      });
    } else if (filter == Filter::Recording) {
      rtcSetGeometryIntersectFilterFunction(g, [](const RTCFilterFunctionNArguments* args) {
        reinterpret_cast<const Context*>(args->context)->hits->emplace_back(RTCRayN_tfar(args->ray, args->N, 0),
                                                                            RTCHitN_primID(args->hit, args->N, 0));
        args->valid[0] = 0;
      });
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(s);
    return s;
  }
  RawEmbree(const smurf::TriangleMesh& m, const std::vector<Vec3>& vertexNormals, bool robust)
      : device(rtcNewDevice(nullptr)) {
    const RTCSceneFlags flags = robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE;
    scene = build(m, Filter::None, flags);
    counting = build(m, Filter::Counting, flags);
    recording = build(m, Filter::Recording, flags);
    for (const auto& t : m.triangles) triangles.push_back({t[0], t[1], t[2]});
    for (const Vec3& n : vertexNormals) normals.push_back({float(n.x), float(n.y), float(n.z)});
  }
  ~RawEmbree() {
    rtcReleaseScene(scene);
    rtcReleaseScene(counting);
    rtcReleaseScene(recording);
    rtcReleaseDevice(device);
  }
  static RTCRayHit embreeRay(const smurf::Ray& r) {
    RTCRayHit rh{};
    rh.ray.org_x = float(r.origin.x);
    rh.ray.org_y = float(r.origin.y);
    rh.ray.org_z = float(r.origin.z);
    rh.ray.dir_x = float(r.direction.x);
    rh.ray.dir_y = float(r.direction.y);
    rh.ray.dir_z = float(r.direction.z);
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    return rh;
  }
  // First hit: returns primID or -1. With `count`, counts every hit instead.
  long cast(const smurf::Ray& r, long* count) const {
    Context c{{}, count, nullptr};
    rtcInitIntersectContext(&c.ctx);
    RTCRayHit rh = embreeRay(r);
    rtcIntersect1(count ? counting : scene, &c.ctx, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : long(rh.hit.primID);
  }
  // First hit with position and Phong normal (same output): position.x + normal.x, or 0.
  float shade(const smurf::Ray& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = embreeRay(r);
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 0.0f;
    const auto& t = triangles[rh.hit.primID];
    const float u = rh.hit.u, v = rh.hit.v, w = 1.0f - u - v;
    float n[3];
    for (int a = 0; a < 3; ++a) n[a] = w * normals[t[0]][a] + u * normals[t[1]][a] + v * normals[t[2]][a];
    const float inverse = 1.0f / std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    return rh.ray.org_x + rh.ray.tfar * rh.ray.dir_x + n[0] * inverse;
  }
  // First hits with the same output as shade(), 16 consecutive rays in one packet
  // (rtcIntersect16, coherent): what an Embree user casts a camera's pixels with. The sum of
  // position.x + normal.x over the rays that hit.
  float shade16(const smurf::Ray* rays) const {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int k = 0; k < 16; ++k) {
      const RTCRayHit one = embreeRay(rays[k]);
      valid[k] = -1;
      rh.ray.org_x[k] = one.ray.org_x;
      rh.ray.org_y[k] = one.ray.org_y;
      rh.ray.org_z[k] = one.ray.org_z;
      rh.ray.dir_x[k] = one.ray.dir_x;
      rh.ray.dir_y[k] = one.ray.dir_y;
      rh.ray.dir_z[k] = one.ray.dir_z;
      rh.ray.tnear[k] = 0.0f;
      rh.ray.tfar[k] = one.ray.tfar;
      rh.ray.time[k] = 0.0f;
      rh.ray.mask[k] = one.ray.mask;
      rh.ray.id[k] = 0;
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene, &ctx, &rh);
    float sum = 0.0f;
    for (int k = 0; k < 16; ++k) {
      if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
      const auto& t = triangles[rh.hit.primID[k]];
      const float u = rh.hit.u[k], v = rh.hit.v[k], w = 1.0f - u - v;
      float n[3];
      for (int a = 0; a < 3; ++a) n[a] = w * normals[t[0]][a] + u * normals[t[1]][a] + v * normals[t[2]][a];
      const float inverse = 1.0f / std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      sum += rh.ray.org_x[k] + rh.ray.tfar[k] * rh.ray.dir_x[k] + n[0] * inverse;
    }
    return sum;
  }
  // All hits sorted by t (same output): the number of hits; `hits` is the caller's buffer.
  long sortedHits(const smurf::Ray& r, std::vector<std::pair<float, unsigned>>& hits) const {
    hits.clear();
    Context c{{}, nullptr, &hits};
    rtcInitIntersectContext(&c.ctx);
    RTCRayHit rh = embreeRay(r);
    rtcIntersect1(recording, &c.ctx, &rh);
    std::sort(hits.begin(), hits.end());
    return long(hits.size());
  }
};

// One traversal mode: smurf with PolyOptions::robust set so, against raw Embree in the same
// mode. Returns raw Embree's bare random first-hit time (for the price of robust mode).
double runMode(const std::filesystem::path& file, bool robust, const std::vector<smurf::Ray>& camRays,
               const std::vector<smurf::Ray>& randRays) {
  smurf::PolyOptions po;
  po.robust = robust;
  auto s = smurf::PolySmurf::load(file, po);
  RawEmbree raw(s->mesh(), s->vertexNormals(), robust);
  std::printf("%s traversal (PolyOptions::robust = %s; raw Embree %s)\n", robust ? "robust" : "default",
              robust ? "true" : "false", robust ? "with RTC_SCENE_FLAG_ROBUST" : "with default flags");
  std::printf("%-34s %14s %14s %6s %14s %6s\n", "query", "smurf rays/s", "Embree bare", "ratio", "same output",
              "ratio");
  auto row = [](const char* name, std::size_t rays, double smurf, double bare, double same) {
    std::printf("%-34s %14.0f %14.0f %6.2f %14.0f %6.2f\n", name, rays / smurf, rays / bare, bare / smurf,
                rays / same, same / smurf);
  };
  double bareRandom = 0.0;
  for (const auto& [name, rays] : {std::pair{"first hit, 512^2 camera", &camRays}, std::pair{"first hit, 2e5 random rays", &randRays}}) {
    volatile double sink = 0;
    const double ts = seconds([&] {
      for (const auto& r : *rays)
        if (auto p = s->firstHit(r)) sink = sink + p->position().x + p->normal().x;
    });
    const double te = seconds([&] {
      for (const auto& r : *rays) sink = sink + double(raw.cast(r, nullptr));
    });
    const double tn = seconds([&] {
      for (const auto& r : *rays) sink = sink + raw.shade(r);
    });
    row(name, rays->size(), ts, te, tn);
    if (rays == &randRays) bareRandom = te;
    // The same rays through the batch API, 256 at a time (a renderer's row of pixels).
    std::vector<std::optional<smurf::SmurfPoint>> batch(256);
    const double tb = seconds([&] {
      for (std::size_t b = 0; b < rays->size(); b += batch.size()) {
        const std::size_t n = std::min(batch.size(), rays->size() - b);
        s->firstHits(std::span(*rays).subspan(b, n), std::span(batch).first(n));
        for (std::size_t i = 0; i < n; ++i)
          if (batch[i]) sink = sink + batch[i]->position().x + batch[i]->normal().x;
      }
    });
    row("  the same, firstHits by 256", rays->size(), tb, te, tn);
    // Camera rays as an Embree user casts them, in coherent packets of 16 (rtcIntersect16):
    // smurf's batch against that, both with the same output (firstHits takes packets of the
    // native width for coherent runs in robust mode, rays one by one otherwise).
    if (rays == &camRays && rtcGetDeviceProperty(raw.device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) {
      const double tp = seconds([&] {
        for (std::size_t i = 0; i + 16 <= rays->size(); i += 16) sink = sink + raw.shade16(&(*rays)[i]);
      });
      std::printf("%-34s %14.0f %14s %6s %14.0f %6.2f\n", "  Embree in packets of 16", rays->size() / tp, "-", "-",
                  rays->size() / tp, tp / tb);
    }
  }
  // Where smurf's extra time on random first hits goes: raw Embree in this mode, then the
  // double-precision refinement of the face it found (smurf's own triangles and vertices:
  // memory Embree's traversal did not touch), then smurf's whole first hit without and with
  // the Phong normal. Each as a ratio to raw Embree's bare traversal.
  {
    volatile double sink = 0;
    const double n = double(randRays.size());
    const double bare = seconds([&] {
      for (const auto& r : randRays) sink = sink + double(raw.cast(r, nullptr));
    });
    const double refined = seconds([&] {
      for (const auto& r : randRays) {
        const long f = raw.cast(r, nullptr);
        if (f >= 0)
          if (auto h = s->refineHit(r, std::uint32_t(f))) sink = sink + h->t;
      }
    });
    const double hitOnly = seconds([&] {
      for (const auto& r : randRays)
        if (auto p = s->firstHit(r)) sink = sink + p->position().x;
    });
    const double withNormal = seconds([&] {
      for (const auto& r : randRays)
        if (auto p = s->firstHit(r)) sink = sink + p->position().x + p->normal().x;
    });
    std::printf("  breakdown, random first hits (ns/ray, ratio to bare Embree): bare %.0f; + double refinement %.0f (%.2f);\n"
                "  smurf position %.0f (%.2f); + Phong normal %.0f (%.2f)\n",
                1e9 * bare / n, 1e9 * refined / n, bare / refined, 1e9 * hitOnly / n, bare / hitOnly,
                1e9 * withNormal / n, bare / withNormal);
  }
  long hitsS = 0, hitsE = 0, hitsR = 0;
  const double ts = seconds([&] {
    hitsS = 0;
    for (const auto& r : randRays) hitsS += long(s->hitList(r).size());
  });
  const double te = seconds([&] {
    hitsE = 0;
    for (const auto& r : randRays) raw.cast(r, &hitsE);
  });
  std::vector<std::pair<float, unsigned>> buffer;
  const double tr = seconds([&] {
    hitsR = 0;
    for (const auto& r : randRays) hitsR += raw.sortedHits(r, buffer);
  });
  row("all hits, 2e5 random rays", randRays.size(), ts, te, tr);
  std::vector<smurf::HitList> lists(256);
  long hitsB = 0;
  const double tb = seconds([&] {
    hitsB = 0;
    for (std::size_t b = 0; b < randRays.size(); b += lists.size()) {
      const std::size_t n = std::min(lists.size(), randRays.size() - b);
      s->hitLists(std::span(randRays).subspan(b, n), std::span(lists).first(n));
      for (std::size_t i = 0; i < n; ++i) hitsB += long(lists[i].size());
    }
  });
  row("  the same, hitLists by 256", randRays.size(), tb, te, tr);
  if (hitsB != hitsS) std::printf("  (hitLists found %ld crossings, hitList %ld: they should agree)\n", hitsB, hitsS);
  if (hitsR != hitsE) std::printf("  (raw Embree recorded %ld hits and counted %ld: they should agree)\n", hitsR, hitsE);
  std::printf("  (all hits: smurf %ld crossings, raw Embree %ld candidate hits incl. edge duplicates)\n", hitsS, hitsE);
  return bareRandom;
}

void run(const std::filesystem::path& file) {
  auto s = smurf::PolySmurf::load(file);
  const smurf::Bounds b = s->bounds();
  const auto cam = smurf::Camera::framing(b, Vec3(0, 0, -1), Vec3(0, 1, 0), 30, 512, 512);
  std::vector<smurf::Ray> camRays, randRays;
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) camRays.push_back(cam.ray(x + 0.5, y + 0.5));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 200000; ++i) {
    const Vec3 o = b.center() + 0.75 * b.diagonal() * glm::normalize(Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5));
    const Vec3 t = b.lo + Vec3(U(rng), U(rng), U(rng)) * b.extent();
    randRays.push_back(smurf::Ray{o, glm::normalize(t - o)});
  }
  std::printf("\n%s: %zu triangles\n", file.filename().c_str(), s->mesh().triangles.size());
  const double robustBare = runMode(file, true, camRays, randRays);
  const double defaultBare = runMode(file, false, camRays, randRays);
  std::printf("raw Embree's robust traversal costs %.2fx the time of its default one (bare random first hits)\n",
              robustBare / defaultBare);
  // PolyOptions::bvhQuality: the same validated mesh built with Embree's SAH builder (Medium)
  // and its Morton builder (Low), robust traversal; construction (validation excluded: the
  // topology, normals and the Embree scene) and first hits with position and normal.
  {
    double build[2], camRate[2], randRate[2];
    for (int q = 0; q < 2; ++q) {
      smurf::PolyOptions po;
      po.bvhQuality = q == 0 ? smurf::BvhQuality::Medium : smurf::BvhQuality::Low;
      std::shared_ptr<smurf::PolySmurf> m;
      build[q] = seconds([&] { m = smurf::PolySmurf::fromValidatedMesh(s->mesh(), s->report(), s->name(), po); });
      volatile double sink = 0;
      auto rate = [&](const std::vector<smurf::Ray>& rays) {
        return double(rays.size()) / seconds([&] {
          for (const auto& r : rays)
            if (auto p = m->firstHit(r)) sink = sink + p->position().x + p->normal().x;
        });
      };
      camRate[q] = rate(camRays);
      randRate[q] = rate(randRays);
    }
    std::printf("BVH quality (robust): construction %.1f ms with Medium, %.1f ms with Low (%.2fx); first hits rays/s, 512^2 camera\n"
                "  %.0f against %.0f (Low %.2fx), 2e5 random rays %.0f against %.0f (Low %.2fx)\n",
                1e3 * build[0], 1e3 * build[1], build[0] / build[1], camRate[0], camRate[1], camRate[1] / camRate[0],
                randRate[0], randRate[1], randRate[1] / randRate[0]);
  }
  // Whole pictures through the renderer's tiles (TBB), 1 and 2 threads: the parallel
  // speed-up of a mesh scene (shaded: first hits + normals; transparent: full hit lists).
  const auto view = smurf::Camera::framing(b, Vec3(0, 0, -1), Vec3(0, 1, 0), 30, 768, 768);
  for (smurf::RenderMode mode : {smurf::RenderMode::Shaded, smurf::RenderMode::Transparent}) {
    double t[2];
    for (int threads : {1, 2}) {
      smurf::RenderOptions o;
      o.mode = mode;
      o.parallel.threads = threads;
      o.parallel.progress = false;
      t[threads - 1] = seconds([&] { (void)smurf::render(*s, view, o); });
    }
    std::printf("%-34s %10.0f rays/s 1 thread, %10.0f 2 threads: speed-up %.2f\n",
                mode == smurf::RenderMode::Shaded ? "render 768^2 shaded" : "render 768^2 transparent",
                768.0 * 768 / t[0], 768.0 * 768 / t[1], t[0] / t[1]);
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path data = argc > 1 ? argv[1] : "../shared/data";
  for (const char* f : {"meshes/bunny.ply", "meshes/lucy.ply"}) {
    if (std::filesystem::exists(data / f)) run(data / f);
    else std::printf("(%s not found)\n", (data / f).c_str());
  }
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "mesh_bench: %s\n", e.what());
  return 1;
}
