// Stream surfaces against their closed forms, one thread: triangles, build time, the
// maximum distance of the vertices to the exact surface, the error between the vertices
// (rays along the exact normal through 2000 exact surface points: distance of the mesh hit,
// and the rays that find no mesh: holes), and the mesh's rim (edges used by one triangle; a
// watertight strip has only its outer rim, T-junctions and unshared strips add more).
// With VTK installed (Debian libvtk9-dev, found by CMake) vtkStreamSurface runs on the same
// sampled field and seed points in the same run, simple and iterative, its output cut at
// the same integration time (VTK limits propagation by arc length). Then the fronts of the
// ABC flow and the blunt fin against a fine re-integration, refined hits on the blunt fin's
// StreamSmurf (curvilinearRays), and streamlines of the real curvilinear fields
// (curvilinearStreamlines).
// Then ray queries on a StreamSmurf of the analytic screw flow (rayQueries below): rays per
// second with hits refined onto the true surface and with the mesh's own hits, the hits'
// distance from the closed form, and the true crossings that the hit lists miss. Last, refined
// hits' normals on the ABC flow, analytic and sampled, against the flow map's derivative
// integrated at 1e-13 (sampledNormals). Between them, streamlines of the ABC flow sampled at
// three resolutions: their cost and their errors (sampledStreamlines).
//
//   stream_surface_bench [data-dir]   (default ../shared/data, for the curvilinear fields)

#include <smurf/smurf.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <tuple>

#ifdef SMURF_HAVE_VTK
#include "vtk_stream_peer.h"
#endif

namespace {

using namespace smurf;
constexpr double kPi = 3.14159265358979323846;

struct Flow {
  std::string name;
  std::function<Vec3(const Vec3&)> v;
  Bounds box;
  std::array<int, 3> dims;
  Vec3 seedA, seedB;
  int seeds;
  double time;
  // First-order distance of p to the exact surface: |F(p)| / |grad F(p)| of an implicit form.
  std::function<double(const Vec3&)> distance;
  // The exact surface x(s, t) and whether the flow keeps that point in the domain.
  std::function<Vec3(double, double)> exact;
  std::function<bool(double, double)> inside;
};

// The surface error between vertices: rays along the exact normal through 2000 points of
// the exact surface meet the mesh how far from them (and how many miss: holes).
std::pair<double, int> meshError(const Flow& f, const TriangleMesh& m) {
  if (m.triangles.empty()) return {0.0, 2000};
  PolyOptions po;
  po.orientOutward = false;
  const auto mesh = PolySmurf::fromMesh(m, f.name, po);
  double worst = 0.0;
  int missed = 0;
  for (int i = 0; i < 2000; ++i) {
    const double s = 0.02 + 0.96 * std::fmod(i * 0.6180339887498949, 1.0), t = f.time * (0.02 + 0.96 * (i + 0.5) / 2000);
    if (!f.inside(s, t)) continue;
    const double h = 1e-6;
    const Vec3 xs = (f.exact(s + h, t) - f.exact(s - h, t)) / (2 * h), xt = (f.exact(s, t + h) - f.exact(s, t - h)) / (2 * h);
    const Vec3 n = glm::normalize(glm::cross(xt, xs)), p = f.exact(s, t);
    const auto hit = mesh->firstHit(Ray{p + 0.05 * n, -n, 0.0, 0.1});
    if (!hit) {
      ++missed;
      continue;
    }
    worst = std::max(worst, glm::length(hit->position() - p));
  }
  return {worst, missed};
}

std::shared_ptr<SampledVectVolData> sampled(const Flow& f) {
  Grid g;
  g.size = f.dims;
  g.origin = f.box.lo;
  g.spacing = (f.box.hi - f.box.lo) / Vec3(f.dims[0] - 1, f.dims[1] - 1, f.dims[2] - 1);
  std::vector<float> samples;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const Vec3 w = f.v(g.toWorld(Vec3(i, j, k)));
        samples.insert(samples.end(), {float(w.x), float(w.y), float(w.z)});
      }
  return std::make_shared<SampledVectVolData>(g, std::move(samples), f.name);
}

int rimEdges(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> use;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++use[std::minmax(t[k], t[(k + 1) % 3])];
  int once = 0;
  for (const auto& [e, n] : use) once += n == 1;
  return once;
}

void row(const char* who, std::size_t triangles, double seconds, double error, std::pair<double, int> between, int rim,
         std::size_t loops) {
  std::printf("  %-16s %10zu %9.3f %12.2e %12.2e %7d %10d %7zu\n", who, triangles, seconds, error, between.first,
              between.second, rim, loops);
}

void run(const Flow& f) {
  const auto field = sampled(f);
  std::printf("\n%s: sampled %dx%dx%d, seed of %d points, t up to %.4g\n", f.name.c_str(), f.dims[0], f.dims[1], f.dims[2],
              f.seeds, f.time);
  std::printf("  %-16s %10s %9s %12s %12s %7s %10s %7s\n", "", "triangles", "seconds", "vertex err", "between err",
              "holes", "rim edges", "loops");
  // The same seed points as the peer, and a finer front (more seeds on the same curve).
  for (int seeds : {f.seeds, 3 * f.seeds}) {
    StreamSurfaceOptions o;
    o.maxTime = f.time;
    o.seeds = seeds;
    const auto t0 = std::chrono::steady_clock::now();
    const StreamSurface s = buildStreamSurface(*field, SeedCurve::line(f.seedA, f.seedB), o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double error = 0.0;
    for (const Vec3& p : s.mesh.positions) error = std::max(error, f.distance(p));
    MeshReport report;
    std::vector<std::vector<std::uint32_t>> polys;
    for (const auto& t : s.mesh.triangles) polys.push_back({t[0], t[1], t[2]});
    const TriangleMesh valid = validateMesh(s.mesh.positions, polys, f.name, report);
    const std::string who = "smurf, " + std::to_string(seeds) + " seeds";
    row(who.c_str(), s.mesh.triangles.size(), seconds, error, meshError(f, s.mesh), rimEdges(valid), report.boundaryLoops);
  }
#ifdef SMURF_HAVE_VTK
  for (bool iterative : {false, true}) {
    const VtkSurface v = runVtkStreamSurface(*field, f.seedA, f.seedB, f.seeds, f.time, iterative);
    double e = 0.0;
    for (const Vec3& p : v.mesh.positions) e = std::max(e, f.distance(p));
    MeshReport r;
    std::vector<std::vector<std::uint32_t>> vp;
    for (const auto& t : v.mesh.triangles) vp.push_back({t[0], t[1], t[2]});
    std::size_t loops = 0;
    int rim = 0;
    if (!v.mesh.triangles.empty()) {
      const TriangleMesh vv = validateMesh(v.mesh.positions, vp, "vtk", r);
      loops = r.boundaryLoops;
      rim = rimEdges(vv);
    }
    row(iterative ? "VTK iterative" : "VTK simple", v.mesh.triangles.size(), v.seconds, e, meshError(f, v.mesh), rim, loops);
  }
#else
  std::printf("  (VTK not found at configure time: vtkStreamSurface not measured)\n");
#endif
}

// Flows without a closed form: every vertex against a fine re-integration (Dormand-Prince
// at 1e-13 of the domain diagonal) from the seed curve at its own s, for its own t.
void reintegrate(const std::string& name, const std::shared_ptr<VectVolData>& field, const SeedCurve& seed, double time) {
  StreamSurfaceOptions o;
  o.maxTime = time;
  o.seeds = 24;
  const auto t0 = std::chrono::steady_clock::now();
  const StreamSurface s = buildStreamSurface(*field, seed, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  IntegrationOptions fine;
  fine.tolerance = 1e-13;
  double worst = 0.0;
  for (std::size_t i = 0; i < s.mesh.positions.size(); ++i) {
    const FlowEnd e = advect(*field, seed.at(s.s[i]), s.t[i], fine);
    if (e.stop == StopReason::Time) worst = std::max(worst, glm::length(e.position - s.mesh.positions[i]));
  }
  std::printf("\n%s: %zu triangles in %.3f s, %zu inserted, %zu tears; vertices vs a fine re-integration: max %.2e\n",
              name.c_str(), s.mesh.triangles.size(), seconds, s.inserted, s.tears, worst);
}


// Refined hits on a StreamSmurf of the blunt fin (the front of reintegrate's row): 100 random
// rays through the mesh's box, their hit lists and normals, lists a second, and the largest
// distance of a hit from a fine re-integration (1e-13) of its own (s, t).
void curvilinearRays(const std::shared_ptr<VectVolData>& field, const SeedCurve& seed, double time) {
  StreamSmurfOptions o;
  o.surface.maxTime = time;
  o.surface.seeds = 24;
  const auto sm = StreamSmurf::create(field, seed, o);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const Bounds box = sm->mesh().bounds();
  std::vector<Ray> rays;
  for (int i = 0; i < 100; ++i) {
    const Vec3 target = box.lo + Vec3(U(rng), U(rng), U(rng)) * box.extent();
    const Vec3 dir = glm::normalize(Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5));
    rays.push_back(Ray{target - 10.0 * dir, dir, 0.0, 20.0});
  }
  std::vector<SmurfPoint> points;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Ray& ray : rays) {
    const HitList list = sm->hitList(ray);
    for (std::size_t k = 0; k < list.size(); ++k) {
      points.push_back(sm->point(list, k));
      (void)points.back().normal();
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  IntegrationOptions fine;
  fine.tolerance = 1e-13;
  double worst = 0.0;
  for (const SmurfPoint& q : points) {
    const auto [s, t] = sm->parameters(q);
    const FlowEnd e = advect(*field, seed.at(s), t, fine);
    if (e.stop == StopReason::Time) worst = std::max(worst, glm::length(e.position - q.position()));
  }
  std::printf("  refined hits: 100 random rays, %zu hits, %.0f lists/s with normals; hits vs a fine re-integration: max %.2e\n",
              points.size(), double(rays.size()) / seconds, worst);
}

// Streamlines of the real curvilinear fields (data/vectors): one from every 4th cell in each
// direction, for the time a particle at the largest speed takes to cross 0.3 of the diagonal:
// us per streamline (advect, one pass), and against the same at a tolerance of 1e-13 the
// largest and the median distance of the ends (of those that reach the time) and the largest
// relative error of the flow map's derivative.
void curvilinearStreamlines(const std::filesystem::path& data) {
  const auto dir = data / "vectors";
  if (!std::filesystem::exists(dir / "combxyz.bin")) return;
  std::printf("\nstreamlines of the real curvilinear fields, a seed in every 4th cell, one thread\n");
  std::printf("  %-20s %6s %9s %10s %11s %11s %11s\n", "field", "seeds", "us/line", "tolerance", "max end err", "median err",
              "derivative");
  const std::pair<const char*, std::shared_ptr<SampledVectVolData>> fields[] = {
      {"blunt fin", readPlot3d(dir / "bluntfinxyz.bin", dir / "bluntfinq.bin")},
      {"combustor", readPlot3d(dir / "combxyz.bin", dir / "combq.bin")},
      {"office", readVtkVectors(dir / "office.binary.vtk")}};
  for (const auto& [name, f] : fields) {
    IntegrationOptions fine;
    fine.tolerance = 1e-13;
    const double time = 0.3 * f->bounds().diagonal() / f->maxSpeed();
    const Grid& g = f->grid();
    std::vector<Vec3> seeds;
    for (int k = 1; k + 1 < g.size[2]; k += 4)
      for (int j = 1; j + 1 < g.size[1]; j += 4)
        for (int i = 1; i + 1 < g.size[0]; i += 4) seeds.push_back(f->toWorld(Vec3(i + 0.37, j + 0.41, k + 0.29)));
    const auto t0 = std::chrono::steady_clock::now();
    double sink = 0.0;
    for (const Vec3& seed : seeds) sink += advect(*f, seed, time).position.x;
    const double us = 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(seeds.size());
    std::vector<double> errs;
    double derivative = 0.0;
    for (const Vec3& seed : seeds) {
      const FlowEndDerivative d = advectWithDerivative(*f, seed, Vec3(0.3, 0.2, 0.1), time);
      const FlowEndDerivative e = advectWithDerivative(*f, seed, Vec3(0.3, 0.2, 0.1), time, fine);
      if (d.end.stop != StopReason::Time || e.end.stop != StopReason::Time) continue;
      errs.push_back(glm::length(d.end.position - e.end.position));
      derivative = std::max(derivative, glm::length(d.derivative - e.derivative) / glm::length(e.derivative));
    }
    std::sort(errs.begin(), errs.end());
    std::printf("  %-20s %6zu %9.1f %10.2e %11.2e %11.2e %11.2e%s\n", name, seeds.size(), us,
                IntegrationOptions{}.tolerance * f->bounds().diagonal(), errs.empty() ? 0.0 : errs.back(),
                errs.empty() ? 0.0 : errs[errs.size() / 2], derivative, std::isfinite(sink) ? "" : " (not finite)");
  }
}

// The helicoid x(s, t) = ((0.5 + s) cos t, (0.5 + s) sin t, c t) swept by the screw flow
// v = (-y, x, c) from the seed line (0.5, 0, 0)-(1.5, 0, 0) over t in [0, 2 pi].
constexpr double kScrew = 0.2;
Vec3 helicoidAt(double s, double t) { return Vec3((0.5 + s) * std::cos(t), (0.5 + s) * std::sin(t), kScrew * t); }
Vec3 helicoidNormal(double s, double t) {
  const Vec3 v(-(0.5 + s) * std::sin(t), (0.5 + s) * std::cos(t), kScrew), xs(std::cos(t), std::sin(t), 0.0);
  return glm::normalize(glm::cross(v, xs));
}

// Crossings of a ray with the helicoid patch: sign changes of the azimuth's offset from the
// nearest sheet at 20000 samples, bisected.
std::vector<double> helicoidCrossings(const Ray& ray) {
  auto phi = [&](double l) {
    const Vec3 x = ray.at(l);
    return std::remainder(std::atan2(x.y, x.x) - x.z / kScrew, 2 * kPi);
  };
  std::vector<double> out;
  const int n = 19999;
  double pl = ray.tMin, pv = phi(pl);
  for (int i = 1; i <= n; ++i) {
    const double l = ray.tMin + (ray.tMax - ray.tMin) * i / n, v = phi(l);
    if (pv * v < 0.0 && std::fabs(pv - v) < 1.0) {  // not the azimuth's jump by 2 pi
      double a = pl, b = l;
      for (int k = 0; k < 80; ++k) (phi(a) * phi(0.5 * (a + b)) <= 0.0 ? b : a) = 0.5 * (a + b);
      const Vec3 x = ray.at(0.5 * (a + b));
      const double r = std::hypot(x.x, x.y), t = x.z / kScrew;
      if (r > 0.5 && r < 1.5 && t > 0.0 && t < 2 * kPi) out.push_back(0.5 * (a + b));
    }
    pl = l;
    pv = v;
  }
  return out;
}

// What StreamSmurf::create costs beside the advancing front it runs (buildStreamSurface
// alone): the first create of the process (which also makes the process's Embree device and
// starts oneTBB's workers), then the best of five more. The rest of create is the mesh's
// PolySmurf: validation, topology, vertex normals and the Embree scene. Run before anything
// else in this program has made a mesh.
void createCost() {
  const auto screw = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(0.2)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 3)}, "screw");
  struct Case {
    const char* name;
    std::shared_ptr<const VectVolData> field;
    SeedCurve seed;
    double time;
  };
  const Case cases[] = {{"helicoid (screw flow)", screw, SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1.5, 0, 0)), 2 * kPi},
                        {"ABC flow", VectVolData::builtin("abc"), SeedCurve::line(Vec3(2, 3, 2), Vec3(4, 3, 2)), 4.0}};
  auto ms = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::printf("\nStreamSmurf::create against the advancing front alone (buildStreamSurface), 16 seeds, one thread\n");
  std::printf("  %-22s %9s %10s %12s %7s %12s %7s\n", "", "triangles", "front ms", "first create", "ratio",
              "create again", "ratio");
  bool first = true;
  for (const Case& c : cases) {
    StreamSmurfOptions o;
    o.surface.maxTime = c.time;
    o.surface.seeds = 16;
    std::size_t triangles = 0;
    const double once = first ? ms([&] { triangles = StreamSmurf::create(c.field, c.seed, o)->mesh().mesh().triangles.size(); })
                              : 0.0;
    double front = 1e300, again = 1e300;
    for (int pass = 0; pass < 5; ++pass) {
      front = std::min(front, ms([&] { triangles = buildStreamSurface(*c.field, c.seed, o.surface).mesh.triangles.size(); }));
      again = std::min(again, ms([&] { (void)StreamSmurf::create(c.field, c.seed, o); }));
    }
    if (first) {
      std::printf("  %-22s %9zu %10.2f %12.2f %7.1f %12.2f %7.1f\n", c.name, triangles, front, once, once / front, again,
                  again / front);
    } else {
      std::printf("  %-22s %9zu %10.2f %12s %7s %12.2f %7.1f\n", c.name, triangles, front, "-", "-", again, again / front);
    }
    first = false;
  }
}

// Streamlines of the ABC flow sampled at 32^3, 64^3 and 128^3 (trilinear), one thread: us per
// streamline (best of 3 rounds of 200 seeds, t = 2), its accepted steps, and the end point's
// and the flow map's derivative's (relative) largest error over the 200 seeds against the same
// integration at a tolerance of 1e-14. The default tolerance is 1e-10 of the diagonal
// (1.09e-9 here).
void sampledStreamlines() {
  const auto abc = VectVolData::builtin("abc");
  std::printf("\nstreamlines of the ABC flow sampled (trilinear), t = 2, one thread\n");
  std::printf("  %-8s %10s %8s %12s %14s %9s\n", "samples", "us/line", "steps", "end err", "derivative err", "compared");
  for (int n : {32, 64, 128}) {
    Grid g;
    g.size = {n, n, n};
    g.origin = abc->bounds().lo;
    g.spacing = abc->bounds().extent() / Vec3(n - 1.0);
    std::vector<float> samples;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const Vec3 w = *abc->value(g.toWorld(Vec3(i, j, k)));
          samples.insert(samples.end(), {float(w.x), float(w.y), float(w.z)});
        }
    const SampledVectVolData field(g, std::move(samples), "abc sampled");
    auto seed = [](int i) { return Vec3(2.5 + 0.007 * i, 3.5 - 0.005 * i, 2.0 + 0.01 * i); };
    double best = 1e300, sink = 0.0;
    for (int round = 0; round < 3; ++round) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < 200; ++i) sink += advect(field, seed(i), 2.0).position.x;
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 200);
    }
    IntegrationOptions fine;
    fine.tolerance = 1e-14;
    double endErr = 0.0, derivErr = 0.0;
    std::size_t steps = 0;
    int compared = 0;
    for (int i = 0; i < 200; ++i) {
      const Vec3 w(0.3, 0.2, -0.1);
      const FlowEndDerivative d = advectWithDerivative(field, seed(i), w, 2.0);
      const FlowEndDerivative r = advectWithDerivative(field, seed(i), w, 2.0, fine);
      steps += traceStreamline(field, seed(i), 2.0).points.size() - 1;
      if (d.end.stop != StopReason::Time || r.end.stop != StopReason::Time) continue;
      ++compared;
      endErr = std::max(endErr, glm::length(d.end.position - r.end.position));
      derivErr = std::max(derivErr, glm::length(d.derivative - r.derivative) / glm::length(r.derivative));
    }
    std::printf("  %5d^3 %10.1f %8.1f %12.2e %14.2e %9d%s\n", n, best * 1e6, steps / 200.0, endErr, derivErr, compared,
                std::isfinite(sink) ? "" : " (not finite)");
  }
}

// What a streamline costs, with and without the flow map's derivative (advectWithDerivative:
// the variational equation beside the position), on a cheap field (the screw flow) and one
// dominated by its sines (ABC): microseconds per integration, best of three rounds of 20,000.
// StreamSmurf takes dx/ds by a central difference (two streamlines) where it wants the tangent
// alone, and from the derivative where it wants the point and the tangent.
void derivativeCost() {
  const auto screw = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(kScrew)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 3)}, "screw");
  std::printf("\none streamline, one thread: us per integration (best of 3 rounds of 20,000)\n");
  std::printf("  %-12s %8s %16s %16s\n", "field", "advect", "with derivative", "ratio");
  const std::tuple<const char*, std::shared_ptr<const VectVolData>, Vec3, double> cases[] = {
      {"screw, t = pi", screw, Vec3(1, 0, 0), kPi}, {"ABC, t = 3", VectVolData::builtin("abc"), Vec3(1, 1, 1), 3.0}};
  for (const auto& [name, field, x0, time] : cases) {
    double best[2] = {1e300, 1e300}, sink = 0.0;
    for (int round = 0; round < 3; ++round) {
      for (int with = 0; with < 2; ++with) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < 20000; ++i) {
          const Vec3 seed = x0 + Vec3(1e-6 * i, 0, 0);
          sink += with ? advectWithDerivative(*field, seed, Vec3(1, 0, 0), time).derivative.x
                       : advect(*field, seed, time).position.x;
        }
        best[with] = std::min(best[with], std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    }
    std::printf("  %-12s %8.2f %16.2f %16.2f%s\n", name, best[0] / 20000 * 1e6, best[1] / 20000 * 1e6, best[1] / best[0],
                std::isfinite(sink) ? "" : " (not finite)");
  }
}

void rayQueries() {
  const auto screw = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(kScrew)};
  }, Bounds{Vec3(-3, -3, -1), Vec3(3, 3, 3)}, "screw");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Ray> camera, grazing;
  for (int i = 0; i < 1000; ++i) {  // slanted rays from above through the helicoid's region
    const Vec3 target(1.6 * U(rng) - 0.8, 1.6 * U(rng) - 0.8, 0.1 + 1.2 * U(rng));
    const Vec3 from = target + Vec3(5 * U(rng) - 2.5, 5 * U(rng) - 2.5, 3.0);
    camera.push_back(Ray{from, glm::normalize(target - from), 0.0, 8.0});
  }
  for (int i = 0; i < 300; ++i) {  // 0.2-1 degree from the tangent plane at a surface point
    const double s = 0.05 + 0.9 * U(rng), t = (0.1 + 0.8 * U(rng)) * 2 * kPi;
    const Vec3 p = helicoidAt(s, t), n = helicoidNormal(s, t);
    const Vec3 xs(std::cos(t), std::sin(t), 0.0), v = glm::normalize(glm::cross(n, xs));
    const double a = 2 * kPi * U(rng), alpha = (0.2 + 0.8 * U(rng)) * kPi / 180;
    const Vec3 d = glm::normalize(std::cos(alpha) * (std::cos(a) * xs + std::sin(a) * v) - std::sin(alpha) * n);
    grazing.push_back(Ray{p - 0.3 * d, d, 0.0, 0.6});
  }
  std::printf("\nray queries on the helicoid of the analytic screw flow (16 seeds, t to 2 pi), one thread\n");
  std::printf("  %-22s %-8s %12s %12s %12s %11s %9s %8s\n", "", "rays", "lists/s", "firsts/s", "worst err", "normal err",
              "crossings", "missed");
  for (bool refine : {true, false}) {
    StreamSmurfOptions o;
    o.surface.maxTime = 2 * kPi;
    o.surface.seeds = 16;
    o.refineHits = refine;
    const auto sm = StreamSmurf::create(screw, SeedCurve::line(Vec3(0.5, 0, 0), Vec3(1.5, 0, 0)), o);
    for (const auto& [name, rays] : {std::pair<const char*, const std::vector<Ray>&>{"camera", camera}, {"grazing", grazing}}) {
      sm->firstHit(rays.front());  // the first refined query builds the shell: not timed
      std::size_t hits = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (const Ray& r : rays) hits += sm->hitList(r).size();
      const auto t1 = std::chrono::steady_clock::now();
      for (const Ray& r : rays) hits += bool(sm->firstHit(r));
      const auto t2 = std::chrono::steady_clock::now();
      double worst = 0.0, worstNormal = 0.0;  // position: distance; normal: sine of the angle
      int crossings = 0, missed = 0;
      for (const Ray& r : rays) {
        const HitList list = sm->hitList(r);
        for (std::size_t k = 0; k < list.size(); ++k) {
          const SmurfPoint q = sm->point(list, k);
          const auto [hs, ht] = sm->parameters(q);
          worst = std::max(worst, glm::length(q.position() - helicoidAt(hs, ht)));
          worstNormal = std::max(worstNormal, glm::length(glm::cross(q.normal(), helicoidNormal(hs, ht))));
        }
        for (double l : helicoidCrossings(r)) {
          ++crossings;
          bool found = false;
          for (std::size_t k = 0; k < list.size(); ++k) found = found || std::fabs(list[k].t - l) < 1e-6;
          missed += !found;
        }
      }
      const double lists = double(rays.size()) / std::chrono::duration<double>(t1 - t0).count();
      const double firsts = double(rays.size()) / std::chrono::duration<double>(t2 - t1).count();
      const std::string who = refine ? "refined" : "mesh hits";
      std::printf("  %-22s %-8s %12.0f %12.0f %12.2e %11.2e %9d %8d\n", who.c_str(), name, lists, firsts, worst, worstNormal,
                  crossings, missed);
      if (hits == 0) std::printf("  (no hits at all)\n");
    }
  }
}

// The same queries on the analytic ABC flow (seed (2, 3, 2)-(4, 3, 2), 16 seeds, t up to 4), whose
// time lines stretch and whose streamlines leave the domain: 1000 rays through the surface's box
// in random directions. No closed form: a hit's error is its distance from the seed's point at
// its s integrated for its t at a tolerance of 1e-13. "first pass" is the first hitList pass
// after create, which builds the shell and the patches it needs (a fresh surface each run).
void abcRayQueries() {
  const auto abc = VectVolData::builtin("abc");
  const SeedCurve seed = SeedCurve::line(Vec3(2, 3, 2), Vec3(4, 3, 2));
  std::printf("\nray queries on the stream surface of the analytic ABC flow (16 seeds, t to 4), one thread\n");
  std::printf("  %-10s %12s %12s %12s %12s %9s\n", "", "first pass", "lists/s", "firsts/s", "worst err", "hits");
  std::vector<Ray> rays;
  for (bool refine : {true, false}) {
    StreamSmurfOptions o;
    o.surface.maxTime = 4.0;
    o.surface.seeds = 16;
    o.refineHits = refine;
    const auto sm = StreamSmurf::create(abc, seed, o);
    if (rays.empty()) {
      std::mt19937 rng(12);
      std::uniform_real_distribution<double> U(0.0, 1.0);
      const Bounds box = sm->mesh().bounds();
      for (int i = 0; i < 1000; ++i) {
        const Vec3 target = box.lo + Vec3(U(rng), U(rng), U(rng)) * box.extent();
        const Vec3 dir = glm::normalize(Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5));
        rays.push_back(Ray{target - box.diagonal() * dir, dir, 0.0, 2.0 * box.diagonal()});
      }
    }
    auto seconds = [](auto&& f) {
      const auto t0 = std::chrono::steady_clock::now();
      f();
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    std::size_t hits = 0;
    const double cold = seconds([&] { for (const Ray& r : rays) hits += sm->hitList(r).size(); });
    double lists = 1e300, firsts = 1e300;
    for (int pass = 0; pass < 3; ++pass) {
      lists = std::min(lists, seconds([&] { for (const Ray& r : rays) hits += sm->hitList(r).size(); }));
      firsts = std::min(firsts, seconds([&] { for (const Ray& r : rays) hits += bool(sm->firstHit(r)); }));
    }
    IntegrationOptions fine;
    fine.tolerance = 1e-13;
    double worst = 0.0;
    std::size_t count = 0;
    for (const Ray& r : rays) {
      const HitList list = sm->hitList(r);
      for (std::size_t k = 0; k < list.size(); ++k, ++count) {
        const SmurfPoint q = sm->point(list, k);
        const auto [hs, ht] = sm->parameters(q);
        const FlowEnd e = advect(*abc, seed.at(hs), ht, fine);
        if (e.stop == StopReason::Time) worst = std::max(worst, glm::length(e.position - q.position()));
      }
    }
    const double n = double(rays.size());
    std::printf("  %-10s %12.0f %12.0f %12.0f %12.2e %9zu\n", refine ? "refined" : "mesh hits", n / cold, n / lists,
                n / firsts, worst, count);
  }
}

// A refined hit's normal against the exact surface's: v x dx/ds with dx/ds from the flow map's
// derivative at a tolerance of 1e-13 (on a sampled field 1e-8 relative, Streamline's tests), on
// the ABC flow analytic and sampled (64^3 trilinear, so its Jacobian jumps between cells). The
// seed is a line, so the seed curve's tangent is b - a. Normals per second: SmurfPoint::normal
// of every hit of the lists, after the lists (not timed).
void sampledNormals() {
  const auto abc = VectVolData::builtin("abc");
  Grid g;
  g.size = {64, 64, 64};
  g.origin = abc->bounds().lo;
  g.spacing = abc->bounds().extent() / Vec3(63.0);
  std::vector<float> samples;
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i) {
        const Vec3 w = *abc->value(g.toWorld(Vec3(i, j, k)));
        samples.insert(samples.end(), {float(w.x), float(w.y), float(w.z)});
      }
  const auto grid = std::make_shared<SampledVectVolData>(g, std::move(samples), "abc sampled");
  const Vec3 a(2, 3, 2), b(4, 3, 2);
  std::printf("\nrefined hits' normals on the ABC flow (16 seeds, t to 4) against v x dx/ds from the flow map's derivative "
              "at 1e-13, one thread\n");
  std::printf("  %-22s %6s %12s %12s %12s\n", "", "hits", "median sin", "max sin", "normals/s");
  for (const auto& [name, field] : {std::pair<const char*, std::shared_ptr<const VectVolData>>{"analytic", abc},
                                    {"sampled 64^3", grid}}) {
    StreamSmurfOptions o;
    o.surface.maxTime = 4.0;
    o.surface.seeds = 16;
    const auto sm = StreamSmurf::create(field, SeedCurve::line(a, b), o);
    const Bounds box = sm->bounds();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<SmurfPoint> points;
    for (int i = 0; i < 300; ++i) {
      const Vec3 target = box.lo + Vec3(U(rng), U(rng), U(rng)) * box.extent();
      const Vec3 dir = glm::normalize(Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5));
      const HitList list = sm->hitList(Ray{target - 10.0 * dir, dir, 0.0, 20.0});
      for (std::size_t k = 0; k < list.size(); ++k) points.push_back(sm->point(list, k));
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (const SmurfPoint& q : points) (void)q.normal();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    IntegrationOptions fine;
    fine.tolerance = 1e-13;
    std::vector<double> sines;
    for (const SmurfPoint& q : points) {
      const auto [s, t] = sm->parameters(q);
      const FlowEndDerivative e = advectWithDerivative(*field, a + s * (b - a), b - a, t, fine);
      const auto v = field->value(q.position());
      if (e.end.stop != StopReason::Time || !v) continue;
      sines.push_back(glm::length(glm::cross(q.normal(), glm::normalize(glm::cross(*v, e.derivative)))));
    }
    std::sort(sines.begin(), sines.end());
    std::printf("  %-22s %6zu %12.2e %12.2e %12.0f\n", name, sines.size(), sines.empty() ? 0.0 : sines[sines.size() / 2],
                sines.empty() ? 0.0 : sines.back(), double(points.size()) / seconds);
  }
}

}  // namespace

int main(int argc, char** argv) {
  tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
  createCost();  // first: it measures the process's first create
  const double c = 0.5;
  run({"helicoid v = (-y, x, 0.5)", [c](const Vec3& p) { return Vec3(-p.y, p.x, c); },
       Bounds{Vec3(-2, -2, -0.5), Vec3(2, 2, 4)}, {81, 81, 91}, Vec3(0.5, 0, 0), Vec3(1.5, 0, 0), 16, 2 * kPi,
       [c](const Vec3& p) {
         // F = z - c theta (the sheet nearest to p), |grad F| = sqrt(1 + c^2 / r^2).
         const double r2 = p.x * p.x + p.y * p.y;
         double theta = std::atan2(p.y, p.x);
         double F = p.z - c * theta;
         F -= 2 * kPi * c * std::round(F / (2 * kPi * c));
         return std::fabs(F) / std::sqrt(1.0 + c * c / r2);
       },
       [c](double s, double t) { return Vec3((0.5 + s) * std::cos(t), (0.5 + s) * std::sin(t), c * t); },
       [](double, double) { return true; }});
  run({"saddle v = (x, -y, 0.3)", [](const Vec3& p) { return Vec3(p.x, -p.y, 0.3); },
       Bounds{Vec3(-3, -3, -0.5), Vec3(3, 3, 1.5)}, {61, 61, 21}, Vec3(-1, 1, 0), Vec3(1, 1, 0), 16, 1.5,
       [](const Vec3& p) {
         // The surface swept from y = 1: F = y - exp(-z / 0.3).
         const double e = std::exp(-p.z / 0.3);
         return std::fabs(p.y - e) / std::sqrt(1.0 + e * e / 0.09);
       },
       [](double s, double t) { return Vec3((2 * s - 1) * std::exp(t), std::exp(-t), 0.3 * t); },
       [](double s, double t) { return std::fabs((2 * s - 1) * std::exp(t)) < 2.8; }});
  reintegrate("ABC flow", VectVolData::builtin("abc"), SeedCurve::line(Vec3(2.0, 3.0, 2.0), Vec3(4.0, 3.0, 2.0)), 4.0);
  const std::filesystem::path data = argc > 1 ? argv[1] : "../shared/data";
  const auto xyz = data / "vectors" / "bluntfinxyz.bin", q = data / "vectors" / "bluntfinq.bin";
  if (std::filesystem::exists(xyz)) {
    const auto fin = readPlot3d(xyz, q);
    const SeedCurve finSeed = SeedCurve::line(Vec3(-4, 0.1, 0.3), Vec3(-4, 3.0, 0.3));
    reintegrate("blunt fin (curvilinear)", fin, finSeed, 8.0);
    curvilinearRays(fin, finSeed, 8.0);
  } else {
    std::printf("\n(%s not found: the blunt fin is left out)\n", xyz.c_str());
  }
  curvilinearStreamlines(data);
  derivativeCost();
  sampledStreamlines();
  rayQueries();
  abcRayQueries();
  sampledNormals();
  return 0;
}
