// The snippets of docs/api.md, compiled and run by ctest (example_api_tour). Each snippet
// sits between "// [name]" and "// [/name]"; tests/apps/doc_snippets_test.cmake checks that
// docs/api.md shows exactly this text. Every section checks its own answer and the program
// fails when one is wrong.
//
//   api_tour [output-folder]   (default: the current folder; writes tour_lineart.svg)

#include <smurf/smurf.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>
#include <vector>

using namespace smurf;

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "api_tour: %s failed\n", what);
    ++failures;
  }
}

void hitsAndPoints() {
  // [hits-and-points]
  // An implicit surface from a template callable: interval arithmetic finds every root,
  // automatic differentiation gives exact normals and curvature.
  auto blob = AnaSmurf::implicit(
      [](const auto& p) { return smurf::pow(p.x, 4) + smurf::sqr(p.y) + smurf::sqr(p.z) - 1.0; },
      Bounds{Vec3(-1.1), Vec3(1.1)}, {}, "blob");
  const Ray ray{Vec3(-3, 0.2, 0.1), Vec3(1, 0, 0)};
  const HitList hits = blob->hitList(ray);  // every hit in (tMin, tMax), sorted by t
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const SmurfPoint p = blob->point(hits, i);  // position, normal, curvature: on demand
    p.prefetch(Quantity::Normal | Quantity::Curvature);
    const Curvature k = p.curvature();
    std::printf("t = %.6f  n = (%+.3f, %+.3f, %+.3f)  k1 = %.4f  k2 = %.4f%s\n", hits[i].t,
                p.normal().x, p.normal().y, p.normal().z, k.k1, k.k2, k.umbilic ? " (umbilic)" : "");
  }
  // [/hits-and-points]
  check(hits.size() == 2 && hits[0].t < hits[1].t, "hits-and-points");
}

void lifetime() {
  // [lifetime]
  // Points and hit lists keep their surface alive: the sphere below is owned by nothing else
  // once the statement ends, and the point is still valid.
  const auto p = AnaSmurf::sphere(Vec3(0.0), 2.0)->firstHit(Ray{Vec3(0, 0, -5), Vec3(0, 0, 1)});
  if (p) std::printf("sphere: k1 = %.3f (1 / radius)\n", p->curvature().k1);
  // [/lifetime]
  check(p && std::fabs(p->curvature().k1 - 0.5) < 1e-12, "lifetime");
}

void parametric() {
  // [parametric]
  // A parametric surface x(u, v), and points from its own parameterisation.
  auto torus = AnaSmurf::parametricTorus(2.0, 0.5);
  const std::vector<SmurfPoint> grid = torus->parameterGrid(16, /*seed=*/7);
  for (const SmurfPoint& q : grid) {
    const auto uv = torus->parametersOf(q);  // (u, v) of the point
    std::printf("u = %.3f v = %.3f  mean curvature %.4f\n", (*uv)[0], (*uv)[1], q.curvature().mean());
  }
  // [/parametric]
  check(grid.size() == 16, "parametric");
}

void isoSurfaces() {
  // [iso-surfaces]
  // A sampled volume (x fastest) and its iso-surface, reconstructed with a cubic kernel.
  Grid g;
  g.size = {32, 32, 32};
  g.spacing = Vec3(0.1);
  g.origin = Vec3(-1.55);
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) samples[g.index(i, j, k)] = float(glm::length(g.toWorld(Vec3(i, j, k))));
  // The samples are a distance from the centre: smaller inside, so the field is a level set.
  const auto distance = std::make_shared<SampledScalVolData>(g, std::move(samples), "distance");
  IsoOptions options;
  options.kernel = Kernel::CatmullRom;
  options.orientation = IsoOrientation::LevelSet;  // inside below the iso-value
  const auto ball = IsoSmurf::create(distance, 1.0, options);
  // The same surface from an analytic field (density convention: inside above the value).
  const auto exact = IsoSmurf::create(
      AnalyticScalVolData::create([](const auto& x) { return 1.0 - smurf::sqrt(smurf::sqr(x.x) + smurf::sqr(x.y) + smurf::sqr(x.z)); },
                                  Bounds{Vec3(-1.5), Vec3(1.5)}, "density"),
      0.0);
  const Ray ray{Vec3(-3, 0.1, 0.2), Vec3(1, 0, 0)};
  for (const auto& s : {ball, exact}) {
    const auto hit = s->firstHit(ray);
    std::printf("%s: hit at x = %.5f, normal.x = %+.4f, mean curvature %.4f\n", s->describe().c_str(),
                hit->position().x, hit->normal().x, hit->curvature().mean());
  }
  // [/iso-surfaces]
  const auto a = ball->firstHit(ray), b = exact->firstHit(ray);
  check(a && b && glm::dot(a->normal(), glm::normalize(a->position())) > 0.9999 &&
            glm::dot(b->normal(), glm::normalize(b->position())) > 1.0 - 1e-12 &&
            std::fabs(a->curvature().mean() - 1.0) < 0.01 && std::fabs(b->curvature().mean() - 1.0) < 1e-9,
        "iso-surfaces");
}

void meshes() {
  // [meshes]
  // A triangle mesh (here a reference mesh with exact curvature; PolySmurf::load reads
  // OBJ, PLY, OFF and STL files): ray hits through Embree, Phong normals, vertex curvature.
  const auto mesh = PolySmurf::fromMesh(reference::icosphere(4, 1.5).mesh, "icosphere");
  const Curvature& k0 = mesh->vertexCurvatures()[0];
  std::printf("vertex 0: k1 = %.4f (exact %.4f)%s\n", k0.k1, 1.0 / 1.5, k0.defined ? "" : " undefined");
  // A point you found another way (here a vertex) becomes a full point with pointAt.
  if (const auto v = mesh->pointAt(mesh->mesh().positions[10])) {
    std::printf("vertex 10: normal (%+.3f, %+.3f, %+.3f)\n", v->normal().x, v->normal().y, v->normal().z);
  }
  // [/meshes]
  check(std::fabs(k0.k1 - 1.0 / 1.5) < 1e-3 && mesh->pointAt(mesh->mesh().positions[10]).has_value(), "meshes");
}

void streamSurfaces() {
  // [stream-surfaces]
  // The stream surface a seed line sweeps in a flow (here the built-in screw flow: a
  // helicoid), hits refined onto the true surface, (s, t) = (seed parameter, time).
  StreamSmurfOptions options;
  options.surface.maxTime = 3.0;
  const auto helicoid = StreamSmurf::create(VectVolData::builtin("screw"),
                                            SeedCurve::line(Vec3(0.1, 0, 0), Vec3(1.5, 0, 0)), options);
  const auto hit = helicoid->firstHit(Ray{Vec3(0.2, 0.8, 4.0), Vec3(0, 0, -1)});
  if (hit) {
    const auto [s, t] = helicoid->parameters(*hit);
    std::printf("helicoid: hit at z = %.4f, seed parameter %.4f, time %.4f\n", hit->position().z, s, t);
  }
  // [/stream-surfaces]
  check(hit.has_value(), "stream-surfaces");
}

void stepping() {
  // [stepping]
  // Surface-curve traversal: from a point, along a direction, a given length on the surface.
  auto torus = AnaSmurf::torus(2.0, 0.5);
  const auto p = torus->firstHit(Ray{Vec3(2, 0, 5), Vec3(0, 0, -1)});  // the top of the tube
  if (p) {
    const auto q = torus->step(*p, Vec3(0, 1, 0), 0.5);  // 0.5 along the cut by the plane x = 2
    if (q) std::printf("stepped to (%.4f, %.4f, %.4f)\n", q->position().x, q->position().y, q->position().z);
  }
  // [/stepping]
  const auto q = p ? torus->step(*p, Vec3(0, 1, 0), 0.5) : std::nullopt;
  // On the torus ((rho - 2)^2 + z^2 = 0.25) and in the plane x = 2, a little less than 0.5 away.
  const double rho = q ? std::hypot(q->position().x, q->position().y) : 0.0;
  check(q && std::fabs(std::hypot(rho - 2.0, q->position().z) - 0.5) < 1e-9 && std::fabs(q->position().x - 2.0) < 1e-9 &&
            glm::length(q->position() - p->position()) < 0.5 && glm::length(q->position() - p->position()) > 0.49,
        "stepping");
}

void sets() {
  // [sets]
  // Several surfaces of any kind as one: hits of all of them, in order, each naming its member.
  const auto scene = SmurfSet::create({{AnaSmurf::sphere(Vec3(0.0), 1.0), "ball"},
                                       {AnaSmurf::torus(2.0, 0.3), "ring"}});
  const Ray ray{Vec3(-4, 0, 0), Vec3(1, 0, 0)};
  const HitList hits = scene->hitList(ray);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    std::printf("t = %.3f on %s\n", hits[i].t, scene->id(hits[i].member).c_str());
  }
  // [/sets]
  check(hits.size() == 6, "sets");
}

void lineArt(const std::filesystem::path& out) {
  // [line-art]
  // Pen-and-ink line art of any surface, written as SVG (lineArt picks the mesh path for
  // meshes and the generic one for everything else).
  const auto torus = AnaSmurf::torus(2.0, 0.6);
  const Camera camera(Vec3(0, -6, 5), Vec3(0.0), Vec3(0, 0, 1), 35.0, 400, 300);
  LineArtOptions options;
  options.seeds.count = 600;
  const std::vector<Stroke> strokes = smurf::lineArt(*torus, camera, options);
  writeSvg(strokes, camera.width(), camera.height(), out / "tour_lineart.svg");
  std::printf("line art: %zu strokes\n", strokes.size());
  // [/line-art]
  check(strokes.size() > 50 && std::filesystem::file_size(out / "tour_lineart.svg") > 1000, "line-art");
}

void threads() {
  // [threads]
  // Surfaces are safe to query from many threads at once. In a loop of your own, give each
  // thread a SurfaceLease: its points keep the surface alive without all threads counting
  // on one shared reference count.
  const auto torus = AnaSmurf::torus(2.0, 0.5);
  std::vector<double> meanCurvature(2, 0.0);
  std::vector<std::thread> workers;
  for (int w = 0; w < 2; ++w) {
    workers.emplace_back([&, w] {
      const SurfaceLease lease(*torus);
      for (int i = 0; i < 100; ++i) {
        const double y = -0.45 + 0.009 * i;
        if (const auto p = lease.firstHit(Ray{Vec3(-5, y, 0.1 * w), Vec3(1, 0, 0)})) {
          meanCurvature[w] += p->curvature().mean() / 100.0;
        }
      }
    });
  }
  for (auto& t : workers) t.join();
  std::printf("mean curvature seen by the threads: %.4f, %.4f\n", meanCurvature[0], meanCurvature[1]);
  // [/threads]
  check(meanCurvature[0] > 0.0 && meanCurvature[1] > 0.0, "threads");
}

void files(const std::filesystem::path& out) {
  // [files]
  // Volumes come by extension (NRRD, NIfTI, MetaImage, VTK legacy and XML), with their
  // index-to-world map; meshes, stream surfaces and strokes go out as VTK XML PolyData or PLY
  // with named arrays, for ParaView and MeshLab.
  Grid g;
  g.size = {16, 16, 16};
  g.spacing = Vec3(0.2);
  g.origin = Vec3(-1.5);
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) samples[g.index(i, j, k)] = float(glm::length(g.toWorld(Vec3(i, j, k))));
  writeNifti(SampledScalVolData(g, samples, "distance"), out / "tour_distance.nii.gz");
  const auto volume = readVolume(out / "tour_distance.nii.gz");
  std::printf("NIfTI: %d x %d x %d samples from %.2f to %.2f\n", volume->grid().size[0], volume->grid().size[1],
              volume->grid().size[2], volume->minValue(), volume->maxValue());
  const auto sphere = PolySmurf::fromMesh(reference::icosphere(3, 1.0).mesh, "sphere");
  PolyData data = curvaturePolyData(sphere->mesh(), sphere->curvature());  // Normals, k1, k2, ...
  writeVtp(data, out / "tour_sphere.vtp");
  std::printf("VTK XML: %zu points with %zu arrays\n", data.points.size(), data.pointData.size());
  // [/files]
  check(volume->samples() == samples && readVtp(out / "tour_sphere.vtp").array("k1")->values == data.array("k1")->values,
        "files");
}

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path out = argc > 1 ? argv[1] : ".";
  hitsAndPoints();
  lifetime();
  parametric();
  isoSurfaces();
  meshes();
  streamSurfaces();
  stepping();
  sets();
  lineArt(out);
  threads();
  files(out);
  if (failures) return 1;
  std::printf("api_tour: all sections answered as expected\n");
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "api_tour: %s\n", e.what());
  return 1;
}
