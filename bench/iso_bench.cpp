// IsoSmurf first-hit ray casting: rays/s for a 512x512 camera on the lobster CT and on a
// sampled sphere (256^3), with and without empty-space skipping, on 1 and 2 threads; the
// sphere's hit error against the exact sphere beside it; the same samples as an OpenVDB tree
// (SparseScalVolData) against the dense grid.
//
//   iso_bench [data-dir]   (default ../shared/data)

#include <smurf/smurf.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include <unistd.h>

#ifdef SMURF_HAVE_OPENVDB
#include <openvdb/openvdb.h>
#include <openvdb/tools/RayIntersector.h>
#include <openvdb/tools/SignedFloodFill.h>
#endif

namespace {

using smurf::Vec3;

struct Run {
  double raysPerSecond;
  long hits;
};

// First hits per pixel; with `shade`, also the normal and curvature a curvature picture needs.
Run timeFirstHits(const smurf::Smurf& s, const smurf::Camera& cam, int threads, bool shade = false) {
  std::vector<char> hit(std::size_t(cam.width()) * cam.height());
  smurf::ParallelOptions po;
  po.threads = threads;
  double best = 1e300;
  for (int pass = 0; pass < 3; ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    smurf::parallelForPixels(cam.width(), cam.height(), [&](int x, int y) {
      const auto p = s.firstHit(cam.ray(x + 0.5, y + 0.5));
      if (p && shade) (void)p->curvature(), (void)p->normal();
      hit[std::size_t(y) * cam.width() + x] = p.has_value();
    }, po);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  long hits = 0;
  for (char h : hit) hits += h;
  return {double(hit.size()) / best, hits};
}

void table(const char* name, const std::shared_ptr<const smurf::SampledScalVolData>& v, double iso,
           const smurf::Camera& cam, const std::function<double(const Vec3&)>& error) {
  smurf::IsoOptions skip, noskip;
  noskip.emptySpaceSkipping = false;
  auto a = smurf::IsoSmurf::create(v, iso, skip);
  auto b = smurf::IsoSmurf::create(v, iso, noskip);
  const Run a1 = timeFirstHits(*a, cam, 1), a2 = timeFirstHits(*a, cam, 2);
  const Run b1 = timeFirstHits(*b, cam, 1), b2 = timeFirstHits(*b, cam, 2);
  std::printf("\n%s: %dx%dx%d, iso %.4g, %.1f%% of %d^3-cell blocks active, %dx%d camera, %ld hits\n",
              name, v->grid().size[0], v->grid().size[1], v->grid().size[2], iso,
              100.0 * a->activeBlockFraction(), a->options().blockSize, cam.width(), cam.height(), a1.hits);
  std::printf("%-34s %14s %14s %10s\n", "trilinear exact, first hit", "1 thread", "2 threads", "speed-up");
  std::printf("%-34s %12.0f/s %12.0f/s %10.2f\n", "with empty-space skipping", a1.raysPerSecond, a2.raysPerSecond,
              a2.raysPerSecond / a1.raysPerSecond);
  std::printf("%-34s %12.0f/s %12.0f/s %10.2f\n", "without", b1.raysPerSecond, b2.raysPerSecond,
              b2.raysPerSecond / b1.raysPerSecond);
  std::printf("%-34s %14.2f %14.2f\n", "skipping / not skipping", a1.raysPerSecond / b1.raysPerSecond,
              a2.raysPerSecond / b2.raysPerSecond);
  if (error) {
    double sum = 0, mx = 0;
    long n = 0;
    for (int y = 0; y < cam.height(); y += 4) {
      for (int x = 0; x < cam.width(); x += 4) {
        if (auto p = a->firstHit(cam.ray(x + 0.5, y + 0.5))) {
          const double e = std::fabs(error(p->position()));
          sum += e * e;
          mx = std::max(mx, e);
          ++n;
        }
      }
    }
    std::printf("hit distance to the exact surface: RMS %.2e, max %.2e voxels (%ld rays)\n",
                std::sqrt(sum / n), mx, n);
  }
}

// Cubic kernels: the per-thread voxel-neighbourhood cache on and off (same hits, digit for
// digit: IsoRealData.VoxelCacheChangesNoResult), first hit + normal + curvature per pixel.
void cacheTable(const std::shared_ptr<const smurf::SampledScalVolData>& v, double iso, const smurf::Camera& cam) {
  std::printf("\nlobster CT, cubic kernels, first hit + normal + curvature per pixel, %dx%d camera\n",
              cam.width(), cam.height());
  std::printf("%-34s %14s %14s %10s\n", "kernel, voxel cache", "1 thread", "2 threads", "speed-up");
  for (smurf::Kernel k : {smurf::Kernel::CatmullRom, smurf::Kernel::BSplineInterpolating}) {
    double one[2];
    for (bool cached : {false, true}) {
      smurf::IsoOptions o;
      o.kernel = k;
      o.voxelCache = cached;
      auto s = smurf::IsoSmurf::create(v, iso, o);
      const Run r1 = timeFirstHits(*s, cam, 1, true), r2 = timeFirstHits(*s, cam, 2, true);
      one[cached] = r1.raysPerSecond;
      std::printf("%-34s %12.0f/s %12.0f/s %10.2f\n",
                  (std::string(smurf::kernelName(k)) + (cached ? ", cache" : ", no cache")).c_str(),
                  r1.raysPerSecond, r2.raysPerSecond, r2.raysPerSecond / r1.raysPerSecond);
    }
    std::printf("%-34s %14.2f\n", "cache / no cache (1 thread)", one[1] / one[0]);
  }
}

// Hit position and normal errors of first hits against the exact sphere, over every 4th pixel.
struct Accuracy {
  double rms = 0, max = 0, normalMaxDeg = 0;
  long rays = 0;
};
Accuracy sphereAccuracy(const smurf::Camera& cam, const Vec3& c, double R,
                        const std::function<bool(const smurf::Ray&, Vec3&, Vec3&)>& cast) {
  Accuracy a;
  double sum = 0;
  for (int y = 0; y < cam.height(); y += 4) {
    for (int x = 0; x < cam.width(); x += 4) {
      Vec3 p, n;
      if (!cast(cam.ray(x + 0.5, y + 0.5), p, n)) continue;
      const double e = std::fabs(glm::length(p - c) - R);
      sum += e * e;
      a.max = std::max(a.max, e);
      const double cosang = std::clamp(glm::dot(glm::normalize(n), glm::normalize(p - c)), -1.0, 1.0);
      a.normalMaxDeg = std::max(a.normalMaxDeg, std::acos(cosang) * 180 / 3.14159265358979);
      ++a.rays;
    }
  }
  a.rms = std::sqrt(sum / std::max(1L, a.rays));
  return a;
}

#ifdef SMURF_HAVE_OPENVDB
// The peer: OpenVDB's level-set ray intersector on a narrow band (3 voxels each side) built
// from the same samples (OpenVDB's sign: negative inside).
void openvdbPeer(const smurf::SampledScalVolData& v, const smurf::Camera& cam, const Vec3& c, double R,
                 double oursRaysPerSecond, const Accuracy& ours) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(3.0f);
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  auto acc = grid->getAccessor();
  const smurf::Grid& g = v.grid();
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const float d = -v.sample(i, j, k);
        if (std::fabs(d) < 3.0f) acc.setValue(openvdb::Coord(i, j, k), d);
      }
  openvdb::tools::signedFloodFill(grid->tree());
  openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid> isect(*grid);
  auto cast = [&](const smurf::Ray& r, Vec3& p, Vec3& n) {
    openvdb::math::Ray<double> ray(openvdb::Vec3d(r.origin.x, r.origin.y, r.origin.z),
                                   openvdb::Vec3d(r.direction.x, r.direction.y, r.direction.z));
    openvdb::Vec3d xyz, nrm;
    double t;
    if (!isect.intersectsWS(ray, xyz, nrm, t)) return false;
    p = Vec3(xyz[0], xyz[1], xyz[2]);
    n = Vec3(nrm[0], nrm[1], nrm[2]);
    return true;
  };
  double best = 1e300;
  long hits = 0;
  for (int pass = 0; pass < 3; ++pass) {
    hits = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int y = 0; y < cam.height(); ++y)
      for (int x = 0; x < cam.width(); ++x) {
        Vec3 p, n;
        hits += cast(cam.ray(x + 0.5, y + 0.5), p, n);
      }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double rate = double(cam.width()) * cam.height() / best;
  const Accuracy a = sphereAccuracy(cam, c, R, cast);
  std::printf("\npeer, same samples and camera, one thread:\n");
  std::printf("%-44s %12s %8s %10s %10s %12s\n", "method", "rays/s", "ratio", "RMS err", "max err", "normal max");
  std::printf("%-44s %10.0f/s %8.2f %10.2e %10.2e %10.3f deg\n", "smurf IsoSmurf trilinear exact + skipping",
              oursRaysPerSecond, 1.0, ours.rms, ours.max, ours.normalMaxDeg);
  std::printf("%-44s %10.0f/s %8.2f %10.2e %10.2e %10.3f deg\n", "OpenVDB LevelSetRayIntersector (band 3)", rate,
              rate / oursRaysPerSecond, a.rms, a.max, a.normalMaxDeg);
  std::printf("(errors in voxels against the exact sphere; %ld OpenVDB hits)\n", hits);
}
#endif

// The same samples dense and sparse (written as an OpenVDB grid by writeVdb, read back as its
// tree by readVdb): trilinear exact first hits on one thread, alternating runs, and the memory
// each holds.
void sparseTable(const char* name, const std::shared_ptr<const smurf::SampledScalVolData>& dense, double iso,
                 const smurf::Camera& cam) {
  if (!smurf::vdbSupported()) {
    std::printf("\n(%s: smurf built without OpenVDB: no sparse row)\n", name);
    return;
  }
  const auto path = std::filesystem::temp_directory_path() / ("smurf-iso-bench-" + std::to_string(::getpid()) + ".vdb");
  smurf::writeVdb(*dense, path);
  const auto sparse = smurf::readVdb(path);
  std::filesystem::remove(path);
  const auto a = smurf::IsoSmurf::create(dense, iso), b = smurf::IsoSmurf::create(sparse, iso);
  double da = 0, db = 0;
  long ha = 0, hb = 0;
  for (int round = 0; round < 3; ++round) {
    const Run ra = timeFirstHits(*a, cam, 1), rb = timeFirstHits(*b, cam, 1);
    da = std::max(da, ra.raysPerSecond);
    db = std::max(db, rb.raysPerSecond);
    ha = ra.hits;
    hb = rb.hits;
  }
  std::printf("\n%s, the same samples dense and as an OpenVDB tree (%zu leaves, %.1f MB against %.1f MB dense), one "
              "thread, trilinear exact first hits:\n",
              name, sparse->leafCount(), double(sparse->memoryBytes()) * 1e-6, double(dense->samples().bytes()) * 1e-6);
  std::printf("%-34s %12.0f/s  (%ld hits)\n", "dense (SampledScalVolData)", da, ha);
  std::printf("%-34s %12.0f/s  (%ld hits)\n", "sparse (SparseScalVolData)", db, hb);
  std::printf("%-34s %14.2f\n", "sparse / dense", db / da);
}

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path data = argc > 1 ? argv[1] : "../shared/data";
  const std::filesystem::path lobsterFile = data / "volumes/lobster_301x324x56_uint8.raw";
  if (std::filesystem::exists(lobsterFile)) {
    auto lobster = smurf::readRaw(lobsterFile, smurf::parseRawFormat("301x324x56:uint8:little:1,1,1.4"));
    const auto cam = smurf::Camera::framing(lobster->grid().bounds(), Vec3(0, 0, 1), Vec3(0, -1, 0), 30, 512, 512);
    table("lobster CT", lobster, 50.0, cam, nullptr);
    cacheTable(lobster, 50.0, cam);
    sparseTable("lobster CT", lobster, 50.0, cam);
  } else {
    std::printf("(lobster skipped: %s not found)\n", lobsterFile.c_str());
  }
  smurf::Grid g;
  g.size = {256, 256, 256};
  const Vec3 c(127.3, 128.1, 127.7);
  const double R = 100.0;
  std::vector<float> s(g.sampleCount());
  for (int k = 0; k < 256; ++k)
    for (int j = 0; j < 256; ++j)
      for (int i = 0; i < 256; ++i) s[g.index(i, j, k)] = float(R - glm::length(Vec3(i, j, k) - c));
  auto sphere = std::make_shared<smurf::SampledScalVolData>(g, std::move(s), "sphere");
  // Framed on the ball, so that most rays hit it.
  const auto cam = smurf::Camera::framing(smurf::Bounds{c - Vec3(0.8 * R), c + Vec3(0.8 * R)},
                                          Vec3(-0.3, -0.4, -1), Vec3(0, 1, 0), 30, 512, 512);
  table("sampled sphere (R - |x - c|, R = 100)", sphere, 0.0, cam,
        [&](const Vec3& x) { return glm::length(x - c) - R; });
  {  // A narrow band: the distance clamped to 3 voxels, as a level set stores it (sparse: tiles
     // inside and outside, leaves along the band).
    std::vector<float> band(sphere->samples().toFloats());
    for (float& v : band) v = std::clamp(v, -3.0f, 3.0f);
    sparseTable("sampled sphere, a band of 3 voxels", std::make_shared<smurf::SampledScalVolData>(g, std::move(band), "band"),
                0.0, cam);
  }
  auto iso = smurf::IsoSmurf::create(sphere, 0.0);
  const Accuracy ours = sphereAccuracy(cam, c, R, [&](const smurf::Ray& r, Vec3& p, Vec3& n) {
    const auto h = iso->firstHit(r);
    if (!h) return false;
    p = h->position();
    n = h->normal();
    return true;
  });
#ifdef SMURF_HAVE_OPENVDB
  openvdbPeer(*sphere, cam, c, R, timeFirstHits(*iso, cam, 1).raysPerSecond, ours);
#else
  std::printf("\n(OpenVDB not found at build time: run scripts/setup-peers.sh and rebuild for the peer)\n");
  (void)ours;
#endif
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "iso_bench: %s\n", e.what());
  return 1;
}
