// Implicit-surface hit-list throughput against the closed-form quartic solve and a plain
// Sturm-sequence root isolation, on the same rays, single thread. Prints rays/s, the ratio
// to the closed form, and the root error of each method against a long-double reference.
//
//   hitlist_bench [rays]   (default 200000)

#include <smurf/smurf.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

#include "../tests/support/quartic.h"
#include "../tests/support/sturm.h"

namespace {

using smurf::Ray;
using smurf::Vec3;

struct Result {
  double raysPerSecond;
  std::size_t hits;
  double maxError;   // max |t - t_ref| over matched roots (world units, unit directions)
  long countMismatches;
};

// Best of three timed passes; the roots of the last pass are checked against the reference.
Result run(const std::vector<Ray>& rays, const std::vector<std::vector<long double>>& ref,
           const std::function<void(const Ray&, std::vector<double>&)>& cast) {
  std::vector<double> roots;
  double best = 1e300;
  std::size_t hits = 0;
  for (int pass = 0; pass < 3; ++pass) {
    hits = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const Ray& r : rays) {
      roots.clear();
      cast(r, roots);
      hits += roots.size();
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  double maxError = 0.0;
  long mismatches = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    roots.clear();
    cast(rays[i], roots);
    if (roots.size() != ref[i].size()) {
      ++mismatches;
      continue;
    }
    for (std::size_t k = 0; k < roots.size(); ++k) {
      maxError = std::max(maxError, double(std::fabs(roots[k] - ref[i][k])));
    }
  }
  return {double(rays.size()) / best, hits, maxError, mismatches};
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 200000;
  const double R = 1.0, r = 0.4;
  auto implicitTorus = smurf::AnaSmurf::torus(R, r);
  auto paramTorus = smurf::AnaSmurf::parametricTorus(R, r);
  // The same torus written so that it is not a polynomial (0 * sqrt(..) is exactly 0): the
  // general interval path, which every non-polynomial callable takes.
  const double k = R * R - r * r, fourR2 = 4.0 * R * R;
  auto generalTorus = smurf::AnaSmurf::implicit(
      [k, fourR2](const auto& p) {
        const auto rho2 = smurf::sqr(p.x) + smurf::sqr(p.y);
        return (smurf::sqr(rho2 + smurf::sqr(p.z) + k) - fourR2 * rho2) / fourR2 +
               0.0 * smurf::sqrt(1.0 + rho2);
      },
      implicitTorus->bounds(), {}, "torus (interval path)");

  // Random rays from a sphere of radius 2.5 aimed into the torus' box: most hit 2 or 4 times.
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(-1.4, 1.4), Z(-0.4, 0.4);
  std::vector<Ray> rays(n);
  std::vector<std::vector<long double>> ref(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 o = 2.5 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    rays[i] = Ray{o, glm::normalize(Vec3(U(rng), U(rng), Z(rng)) - o)};
    ref[i] = smurf::testing::torusRoots<long double>(o.x, o.y, o.z, rays[i].direction.x,
                                                     rays[i].direction.y, rays[i].direction.z, R, r);
  }

  const Result closed = run(rays, ref, [&](const Ray& ray, std::vector<double>& out) {
    for (double t : smurf::testing::torusRoots<double>(ray.origin.x, ray.origin.y, ray.origin.z,
                                                       ray.direction.x, ray.direction.y,
                                                       ray.direction.z, R, r)) {
      if (t > ray.tMin) out.push_back(t);
    }
  });
  // A plain double-precision root isolation of the same quartic (Sturm sequences, then
  // Newton), on the part of the ray inside the torus' box, as ours.
  const smurf::Bounds box = implicitTorus->bounds();
  const Result sturm = run(rays, ref, [&](const Ray& ray, std::vector<double>& out) {
    const auto range = box.clip(ray);
    if (!range) return;
    const auto c = smurf::testing::torusQuartic<double>(ray.origin.x, ray.origin.y, ray.origin.z,
                                                        ray.direction.x, ray.direction.y,
                                                        ray.direction.z, R, r);
    smurf::testing::SturmIsolator<4>(c.data(), 4).roots(range->first, range->second, out);
  });
  const Result ours = run(rays, ref, [&](const Ray& ray, std::vector<double>& out) {
    for (const smurf::Hit& h : implicitTorus->hitList(ray)) out.push_back(h.t);
  });
  const Result general = run(rays, ref, [&](const Ray& ray, std::vector<double>& out) {
    for (const smurf::Hit& h : generalTorus->hitList(ray)) out.push_back(h.t);
  });
  std::vector<std::vector<long double>> firstRef(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!ref[i].empty()) firstRef[i] = {ref[i].front()};
  }
  const Result first = run(rays, firstRef, [&](const Ray& ray, std::vector<double>& out) {
    if (auto p = implicitTorus->firstHit(ray)) out.push_back(p->hit().t);
  });
  const std::size_t nParam = std::min<std::size_t>(n, 20000);
  std::vector<Ray> fewRays(rays.begin(), rays.begin() + nParam);
  std::vector<std::vector<long double>> fewRef(ref.begin(), ref.begin() + nParam);
  const Result param = run(fewRays, fewRef, [&](const Ray& ray, std::vector<double>& out) {
    for (const smurf::Hit& h : paramTorus->hitList(ray)) out.push_back(h.t);
  });

  std::printf("torus R=%.1f r=%.1f, %zu random rays (%zu for the parametric torus), one thread\n",
              R, r, n, nParam);
  std::printf("%-40s %12s %10s %12s %10s\n", "method", "rays/s", "vs closed", "max |dt|",
              "miscounts");
  auto row = [&](const char* name, const Result& x) {
    std::printf("%-40s %12.0f %10.3f %12.2e %10ld\n", name, x.raysPerSecond,
                x.raysPerSecond / closed.raysPerSecond, x.maxError, x.countMismatches);
  };
  row("closed-form quartic (Ferrari, double)", closed);
  row("Sturm-sequence isolation (double)", sturm);
  row("AnaSmurf implicit hitList (polynomial)", ours);
  row("  the same on the interval path", general);
  row("AnaSmurf implicit firstHit", first);
  row("AnaSmurf parametric hitList", param);
  std::printf("miscounts: rays whose number of roots differs from the long-double reference\n");
  std::printf("AnaSmurf implicit hitList / Sturm isolation: %.2f\n",
              ours.raysPerSecond / sturm.raysPerSecond);
  return 0;
}
