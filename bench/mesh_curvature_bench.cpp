// Mesh curvature estimators against the exact curvature of reference meshes, one thread:
// per estimator, mesh and resolution the RMS and maximum error of k1 and k2 (as fractions of
// the mesh's max |k|), the worst principal-direction angle where |k1 - k2| is not small,
// the observed convergence order between successive resolutions, and vertices per second.
// With CGAL installed (Debian libcgal-dev, found by CMake) its Monge_via_jet_fitting runs
// on the same meshes in the same run: degree 2 on the 2-ring, degree 4 on the 3-ring; with
// VTK installed its vtkCurvatures too (mean and Gaussian only: no direction error).
//
//   mesh_curvature_bench [--quick] [--lucy data-dir]
//     --quick   the smaller resolutions only
//     --lucy    also time every estimator on lucy subdivided to about 1M triangles

#include <smurf/smurf.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "curvature_errors.h"

#ifdef SMURF_HAVE_CGAL
#include "cgal_jet_peer.h"
#endif
#ifdef SMURF_HAVE_VTK
#include "vtk_curvature_peer.h"
#endif

namespace {

using namespace smurf;
using bench::bestSeconds;
using bench::compare;
using bench::Errors;

struct Estimator {
  std::string name;
  std::function<std::vector<Curvature>(const PolySmurf&)> run;
};

std::vector<Estimator> estimators() {
  std::vector<Estimator> out;
  for (CurvatureMethod m : {CurvatureMethod::Jet, CurvatureMethod::RosslKobbelt, CurvatureMethod::Rusinkiewicz}) {
    out.push_back({std::string(curvatureMethodName(m)), [m](const PolySmurf& s) {
                     return estimateCurvature(s.mesh(), s.topology(), s.vertexNormals(), m).curvature;
                   }});
  }
#ifdef SMURF_HAVE_CGAL
  out.push_back({"cgal-deg2", [](const PolySmurf& s) { return cgalJet(s, 2, 2); }});
  out.push_back({"cgal-deg4", [](const PolySmurf& s) { return cgalJet(s, 4, 3); }});
#endif
#ifdef SMURF_HAVE_VTK
  out.push_back({"vtk", [](const PolySmurf& s) { return runVtkCurvatures(s); }});
#endif
  return out;
}

// One family at increasing resolution; `spacing` is the mean edge length for the order.
struct Family {
  std::string name;
  std::vector<std::function<ReferenceMesh()>> levels;
};

double meanEdge(const TriangleMesh& m) {
  double s = 0.0;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) s += glm::length(m.positions[t[(k + 1) % 3]] - m.positions[t[k]]);
  }
  return s / (3.0 * double(m.triangles.size()));
}

void runFamily(const Family& fam, const std::vector<Estimator>& ests) {
  std::printf("\n%s\n", fam.name.c_str());
  std::printf("  %-30s %-12s %10s %10s %9s %7s %12s\n", "mesh", "estimator", "k RMS", "k max", "dir deg",
              "order", "vertices/s");
  std::map<std::string, std::pair<double, double>> previous;  // estimator -> (h, rms)
  for (const auto& make : fam.levels) {
    const ReferenceMesh ref = make();
    PolyOptions o;
    o.orientOutward = false;  // reference meshes are wound outward already
    const auto surface = PolySmurf::fromMesh(ref.mesh, ref.name, o);
    const double h = meanEdge(ref.mesh);
    for (const Estimator& est : ests) {
      std::vector<Curvature> k;
      const int passes = ref.mesh.positions.size() > 200000 ? 1 : 3;
      const double t = bestSeconds([&] { k = est.run(*surface); }, passes);
      const Errors e = compare(ref, k, t);
      char order[16] = "";
      if (auto it = previous.find(est.name); it != previous.end()) {
        std::snprintf(order, sizeof order, "%.2f", std::log(it->second.second / e.rms) / std::log(it->second.first / h));
      }
      previous[est.name] = {h, e.rms};
      std::printf("  %-30s %-12s %10.2e %10.2e %9.3f %7s %12.0f\n", ref.name.c_str(), est.name.c_str(), e.rms,
                  e.max, e.dirDeg, order, e.perSecond);
    }
  }
}

// Lucy subdivided (each triangle into four, midpoints on the flat faces) to about 1M faces.
void lucyTiming(const std::filesystem::path& data) {
  auto lucy = PolySmurf::load(data / "meshes" / "lucy.ply");
  TriangleMesh m = lucy->mesh();
  while (m.triangles.size() < 1000000) m = subdivide(m);
  PolyOptions o;
  o.orientOutward = false;
  const auto s = PolySmurf::fromMesh(m, "lucy subdivided", o);
  std::printf("\nlucy subdivided: %zu vertices, %zu triangles (one thread, curvature only)\n",
              m.positions.size(), m.triangles.size());
  std::printf("  %-12s %10s %10s %14s\n", "estimator", "first call", "best of 3", "s per 1M tri");
  for (CurvatureMethod method : {CurvatureMethod::Jet, CurvatureMethod::RosslKobbelt, CurvatureMethod::Rusinkiewicz}) {
    // The first call also pays for faulting in the result's fresh memory (136 bytes a vertex).
    auto once = [&] { (void)estimateCurvature(s->mesh(), s->topology(), s->vertexNormals(), method); };
    const double first = bestSeconds(once, 1), best = std::min(first, bestSeconds(once, 2));
    std::printf("  %-12s %10.3f %10.3f %14.3f\n", std::string(curvatureMethodName(method)).c_str(), first, best,
                best * 1e6 / double(m.triangles.size()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::filesystem::path lucy;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--lucy") && i + 1 < argc) {
      lucy = argv[++i];
    } else {
      std::fprintf(stderr, "usage: mesh_curvature_bench [--quick] [--lucy data-dir]\n");
      return 2;
    }
  }
  tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
  const auto ests = estimators();
#ifndef SMURF_HAVE_CGAL
  std::printf("(CGAL not found at configure time: the peers are not measured; see docs/benchmarks.md)\n");
#endif
  const double J = 0.3;
  std::vector<Family> families;
  for (double jitter : {0.0, J}) {
    Family ico{jitter > 0 ? "icosphere, irregular" : "icosphere", {}};
    for (int l = 3; l <= (quick ? 5 : 6); ++l) ico.levels.push_back([=] { return reference::icosphere(l, 1.0, jitter); });
    Family tor{jitter > 0 ? "torus R=2 r=1, irregular" : "torus R=2 r=1", {}};
    for (int n = 32; n <= (quick ? 128 : 256); n *= 2) tor.levels.push_back([=] { return reference::torus(n, n / 2, 2.0, 1.0, jitter); });
    Family ell{jitter > 0 ? "ellipsoid (1,2,3), irregular" : "ellipsoid (1,2,3)", {}};
    for (int l = 3; l <= (quick ? 5 : 6); ++l) ell.levels.push_back([=] { return reference::ellipsoid(l, Vec3(1, 2, 3), jitter); });
    Family sad{jitter > 0 ? "saddle z=(x^2-y^2)/2 with boundary, irregular" : "saddle z=(x^2-y^2)/2 with boundary", {}};
    for (int n = 17; n <= (quick ? 65 : 129); n = 2 * n - 1) sad.levels.push_back([=] { return reference::saddle(n, 1.0, jitter); });
    for (auto* f : {&ico, &tor, &ell, &sad}) families.push_back(*f);
  }
  for (const Family& f : families) runFamily(f, ests);
  if (!lucy.empty()) lucyTiming(lucy);
  return 0;
}
