// IsoSmurf first-hit ray casting: rays/s for a 512x512 camera on the lobster CT and on a
// sampled sphere (256^3), with and without empty-space skipping, on 1 and 2 threads; the
// sphere's hit error against the exact sphere beside it.
//
//   iso_bench [data-dir]   (default ../shared/data)

#include <smurf/smurf.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

namespace {

using smurf::Vec3;

struct Run {
  double raysPerSecond;
  long hits;
};

Run timeFirstHits(const smurf::Smurf& s, const smurf::Camera& cam, int threads) {
  std::vector<char> hit(std::size_t(cam.width()) * cam.height());
  smurf::ParallelOptions po;
  po.threads = threads;
  double best = 1e300;
  for (int pass = 0; pass < 3; ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    smurf::parallelForPixels(cam.width(), cam.height(), [&](int x, int y) {
      hit[std::size_t(y) * cam.width() + x] = s.firstHit(cam.ray(x + 0.5, y + 0.5)).has_value();
    }, po);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  long hits = 0;
  for (char h : hit) hits += h;
  return {double(hit.size()) / best, hits};
}

void table(const char* name, const std::shared_ptr<const smurf::ScalVolData>& v, double iso,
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

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path data = argc > 1 ? argv[1] : "../shared/data";
  const std::filesystem::path lobsterFile = data / "volumes/lobster_301x324x56_uint8.raw";
  if (std::filesystem::exists(lobsterFile)) {
    auto lobster = smurf::readRaw(lobsterFile, smurf::parseRawFormat("301x324x56:uint8:little:1,1,1.4"));
    const auto cam = smurf::Camera::framing(lobster->grid().bounds(), Vec3(0, 0, 1), Vec3(0, -1, 0), 30, 512, 512);
    table("lobster CT", lobster, 50.0, cam, nullptr);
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
  auto sphere = std::make_shared<smurf::ScalVolData>(g, std::move(s), "sphere");
  // Framed on the ball, so that most rays hit it.
  const auto cam = smurf::Camera::framing(smurf::Bounds{c - Vec3(0.8 * R), c + Vec3(0.8 * R)},
                                          Vec3(-0.3, -0.4, -1), Vec3(0, 1, 0), 30, 512, 512);
  table("sampled sphere (R - |x - c|, R = 100)", sphere, 0.0, cam,
        [&](const Vec3& x) { return glm::length(x - c) - R; });
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "iso_bench: %s\n", e.what());
  return 1;
}
