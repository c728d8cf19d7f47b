// What shared ownership of the surface costs a point, on one and on two threads: first hits
// with position and normal on a mesh (the cheapest query there is; only the camera rays that
// hit, so that every ray makes a point), made through the surface
// itself (each point takes a reference on the surface's one control block) and through a
// SurfaceLease per thread (each thread counts on its own). Prints ns a ray and the ratio to
// the lease on one thread, best of `repeats` runs each.
//
//   ownership_bench [mesh-file] [repeats]   (default ../shared/data/meshes/bunny.ply, 9)

#include <smurf/smurf.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <thread>
#include <vector>

namespace {

using smurf::Ray;
using smurf::Vec3;

// Best time of `repeats` runs of `body` on `threads` threads (each thread its share of the
// rays), in ns a ray.
double best(int repeats, int threads, std::size_t rays, const std::function<double(int, int)>& body) {
  double bestSeconds = 1e300;
  double sink = 0.0;
  for (int r = 0; r < repeats; ++r) {
    std::vector<double> sums(threads, 0.0);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back([&, t] { sums[t] = body(t, threads); });
    for (auto& th : pool) th.join();
    bestSeconds = std::min(bestSeconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (double s : sums) sink += s;
  }
  if (sink == 42.0) std::printf(" ");  // keep the work
  return bestSeconds / double(rays) * 1e9 * threads;  // per ray per thread
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string file = argc > 1 ? argv[1] : "../shared/data/meshes/bunny.ply";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 9;
  const auto mesh = smurf::PolySmurf::load(file);
  const smurf::Smurf& surface = *mesh;
  const auto camera = smurf::Camera::framing(surface.bounds(), Vec3(0, 0, -1), Vec3(0, 1, 0), 30, 512, 512);
  std::vector<Ray> rays;
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) {
      const Ray r = camera.ray(x + 0.5, y + 0.5);
      if (surface.firstHit(r)) rays.push_back(r);
    }
  auto direct = [&](int t, int n) {
    double s = 0.0;
    for (std::size_t i = std::size_t(t); i < rays.size(); i += std::size_t(n)) {
      if (const auto p = surface.firstHit(rays[i])) s += p->position().x + p->normal().y;
    }
    return s;
  };
  auto leased = [&](int t, int n) {
    const smurf::SurfaceLease lease(surface);
    double s = 0.0;
    for (std::size_t i = std::size_t(t); i < rays.size(); i += std::size_t(n)) {
      if (const auto p = lease.firstHit(rays[i])) s += p->position().x + p->normal().y;
    }
    return s;
  };
  std::printf("%s: %zu camera rays that hit; first hit + position + normal, ns a ray and thread (best of %d)\n",
              file.c_str(), rays.size(), repeats);
  const double lease1 = best(repeats, 1, rays.size(), leased);
  const double direct1 = best(repeats, 1, rays.size(), direct);
  const double lease2 = best(repeats, 2, rays.size(), leased);
  const double direct2 = best(repeats, 2, rays.size(), direct);
  std::printf("%-36s %8.1f ns  %5.2fx\n", "1 thread, SurfaceLease", lease1, 1.0);
  std::printf("%-36s %8.1f ns  %5.2fx\n", "1 thread, through the surface", direct1, direct1 / lease1);
  std::printf("%-36s %8.1f ns  %5.2fx\n", "2 threads, a SurfaceLease each", lease2, lease2 / lease1);
  std::printf("%-36s %8.1f ns  %5.2fx\n", "2 threads, through the surface", direct2, direct2 / lease1);
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "ownership_bench: %s\n", e.what());
  return 1;
}
