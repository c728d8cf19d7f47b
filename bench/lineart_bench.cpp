// Line art: tone reproduction and speed.
//
//   lineart_bench [data-dir]   (default ../shared/data)
//
// Tone: diffuse light only (silhouette weight 0), target ink = 1 - max(0, n . l) per pixel
// (smurf::toneError, a primary ray per pixel); the strokes are rasterised 1 pixel wide and the
// ink coverage of every 16 x 16 tile lying wholly on the surface is compared with the tile's
// mean target. Printed per surface and method (the paper's length rule, tone matching, even tone
// hatching against its tone curve): the mean
// absolute tone error over tiles and the measured-vs-target curve in ten bins.
// Speed: curvature, tracing 25k candidate strokes, shading one view from them, tracing a
// view directly (both visibility modes), rasterising to PNG and writing SVG, for elephant,
// bunny and lucy, on one thread and on all threads.

#include <smurf/smurf.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>

namespace {

using smurf::Vec3;

double seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void toneTable(const char* name, const smurf::Smurf& surface, const smurf::Camera& camera,
               const std::function<std::vector<smurf::Stroke>(const smurf::LineArtOptions&)>& draw) {
  const Vec3 light = glm::normalize(camera.eye() - surface.bounds().center()) + Vec3(-0.6, 0.8, 0.0);
  std::printf("\n%s: %dx%d, 1-pixel strokes, diffuse light only, 16x16 tiles on the surface\n", name,
              camera.width(), camera.height());
  std::printf("%-22s %7s %9s %8s   measured ink per target bin (0.05 0.15 ... 0.95)\n", "method", "tiles", "MAE",
              "bias");
  using smurf::HatchPlacement;
  for (HatchPlacement placement : {HatchPlacement::LengthRule, HatchPlacement::ToneMatching, HatchPlacement::EvenTone}) {
    smurf::LineArtOptions o;
    o.seeds.count = 20000;
    o.tone.silhouetteWeight = 0.0;
    o.tone.light = light;
    o.tone.placement = placement;
    o.pen.widthPixels = 1.0;
    std::vector<smurf::Stroke> strokes;
    const double s = seconds([&] { strokes = draw(o); });
    // Even tone hatching is held against its tone curve (paper white, the ink ceiling), the
    // others against the darkness itself (smurf::toneError).
    const smurf::ToneError t = smurf::toneError(surface, camera, strokes, o);
    const char* name = placement == HatchPlacement::LengthRule     ? "paper's length rule"
                       : placement == HatchPlacement::ToneMatching ? "tone matching"
                                                                   : "even tone (its curve)";
    std::printf("%-22s %7d %9.3f %+8.3f  ", name, t.tiles, t.meanAbsolute, t.bias);
    for (int b = 0; b < 10; ++b) {
      if (t.binTiles[b] > 0) std::printf(" %.2f", t.binInk[b]);
      else std::printf("   - ");
    }
    std::printf("   (%.2f s)\n", s);
  }
}

void speedRow(const std::filesystem::path& file) {
  for (int threads : {1, int(std::thread::hardware_concurrency())}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    auto mesh = smurf::PolySmurf::load(file);
    const auto camera = smurf::Camera::framing(mesh->bounds(), Vec3(0, 0, -1), Vec3(0, 1, 0), 30.0, 800, 800);
    smurf::LineArtOptions o;
    o.seeds.count = 25000;
    o.threads = threads;
    const double tc = seconds([&] { (void)mesh->curvature(); });
    smurf::StrokeCandidates candidates;
    const double tk = seconds([&] { candidates = smurf::traceCandidates(*mesh, o); });
    std::vector<smurf::Stroke> art;
    const double tv = seconds([&] { art = smurf::lineArt(*mesh, candidates, camera, o); });
    const double tt = seconds([&] { (void)smurf::lineArt(*mesh, camera, o); });
    smurf::LineArtOptions z = o;
    z.visibility = smurf::StrokeVisibility::DepthBuffer;
    const double tz = seconds([&] { (void)smurf::lineArt(*mesh, camera, z); });
    const auto png = std::filesystem::temp_directory_path() / "lineart_bench.png";
    const auto svg = std::filesystem::temp_directory_path() / "lineart_bench.svg";
    const double tp = seconds([&] { smurf::writeImage(smurf::rasterize(art, 800, 800, 1.0), png); });
    const double ts = seconds([&] { smurf::writeSvg(art, 800, 800, svg); });
    std::filesystem::remove(png);
    std::filesystem::remove(svg);
    std::printf("%-13s %3d %8.3f %10.3f %8.3f %8.3f %8.3f %8.3f %8.3f %7zu %8zu\n", file.filename().c_str(), threads, tc, tk,
                tv, tt, tz, tp, ts, mesh->mesh().triangles.size(), art.size());
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path data = argc > 1 ? argv[1] : "../shared/data";
  const smurf::Camera sphereCam(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 800, 800);
  const auto sphere = smurf::AnaSmurf::sphere(Vec3(0.0), 1.4);
  toneTable("analytic sphere (generic path)", *sphere, sphereCam,
            [&](const smurf::LineArtOptions& o) { return smurf::lineArt(*sphere, sphereCam, o); });
  const auto ico = smurf::PolySmurf::fromMesh(smurf::reference::icosphere(5, 1.4).mesh, "icosphere 5");
  toneTable("icosphere level 5 (mesh path)", *ico, sphereCam,
            [&](const smurf::LineArtOptions& o) { return smurf::lineArt(*ico, sphereCam, o); });
  const auto bunnyFile = data / "meshes/bunny.ply";
  if (std::filesystem::exists(bunnyFile)) {
    const auto bunny = smurf::PolySmurf::load(bunnyFile);
    const auto cam = smurf::Camera::framing(bunny->bounds(), Vec3(0, 0, -1), Vec3(0, 1, 0), 30.0, 800, 800);
    toneTable("bunny (mesh path)", *bunny, cam, [&](const smurf::LineArtOptions& o) { return smurf::lineArt(*bunny, cam, o); });
  }
  std::printf("\nspeed, 800x800 view, 25k seeds, seconds: curvature (jet); tracing the candidate strokes once;\n"
              "one view from them (shading, culling, visibility, outlines); one view traced directly with\n"
              "ray-cast and with depth-buffer visibility; rasterising + writing PNG; writing SVG\n");
  std::printf("%-13s %3s %8s %10s %8s %8s %8s %8s %8s %7s %8s\n", "mesh", "thr", "curv", "candidates", "view",
              "direct", "zbuffer", "png", "svg", "tri", "strokes");
  for (const char* f : {"meshes/elephant.off", "meshes/bunny.ply", "meshes/lucy.ply"}) {
    if (std::filesystem::exists(data / f)) speedRow(data / f);
    else std::printf("(%s not found)\n", (data / f).c_str());
  }
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "lineart_bench: %s\n", e.what());
  return 1;
}
