// Stream surfaces of four flows, drawn with the SMURF paper's contour shading over a colour
// for the integration time (dark blue at the seed curve, yellow at the end): the ABC flow,
// the Lorenz system, a screw flow (helicoid) and, with the data folder, the blunt fin
// (PLOT3D, curvilinear) and the carotid artery (VTK).
//
//   stream_surfaces [output-folder [data-folder]]

#include <smurf/smurf.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace {

using smurf::Vec3;

struct Case {
  std::string name;
  std::shared_ptr<smurf::VectVolData> field;
  smurf::SeedCurve seed;
  double maxTime;
  Vec3 view, up;
};

void draw(const Case& c, const std::filesystem::path& out) {
  const auto t0 = std::chrono::steady_clock::now();
  smurf::StreamSmurfOptions o;
  o.surface.maxTime = c.maxTime;
  o.surface.seeds = 24;
  o.refineHits = false;  // the picture needs the mesh's accuracy only (see StreamSmurfOptions)
  const auto s = smurf::StreamSmurf::create(c.field, c.seed, o);
  const double built = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto camera = smurf::Camera::framing(s->bounds(), c.view, c.up, 30.0, 640, 480);
  smurf::RenderOptions ro;
  ro.mode = smurf::RenderMode::Contour;
  ro.contourThreshold = 0.4;
  ro.colorOf = [&](const smurf::SmurfPoint& p) {
    return 0.35 + 0.65 * smurf::sequentialColor(s->parameters(p).second / c.maxTime);
  };
  ro.parallel.progress = false;
  smurf::writeImage(smurf::render(*s, camera, ro), out / ("stream_" + c.name + ".png"));
  const auto& r = s->surface();
  std::printf("%-8s %7zu triangles, %4zu inserted, %4zu removed, %3zu tears, %4zu stopped; built in %.2f s\n",
              c.name.c_str(), r.mesh.triangles.size(), r.inserted, r.removed, r.tears, r.stopped, built);
}

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path out = argc > 1 ? argv[1] : ".";
  const double pi = 3.14159265358979323846;
  std::vector<Case> cases;
  // The ready-made flows (VectVolData::builtin documents their parameters and domains).
  cases.push_back({"abc", smurf::VectVolData::builtin("abc"), smurf::SeedCurve::line(Vec3(2.0, 3.0, 2.0), Vec3(4.0, 3.0, 2.0)),
                   4.0, Vec3(-1, -1.2, -0.8), Vec3(0, 0, 1)});
  cases.push_back({"lorenz", smurf::VectVolData::builtin("lorenz"), smurf::SeedCurve::line(Vec3(-2, -2, 20), Vec3(2, 2, 20)),
                   0.9, Vec3(-0.3, 1, -0.4), Vec3(0, 0, 1)});
  cases.push_back({"helicoid", smurf::VectVolData::builtin("screw"), smurf::SeedCurve::line(Vec3(0.3, 0, 0), Vec3(1.5, 0, 0)),
                   2 * pi, Vec3(-1, -0.6, -0.7), Vec3(0, 0, 1)});
  if (argc > 2) {
    const auto carotid = smurf::readVtkVectors(std::filesystem::path(argv[2]) / "vectors" / "carotid.vtk");
    const std::filesystem::path v = std::filesystem::path(argv[2]) / "vectors";
    cases.push_back({"bluntfin", smurf::readPlot3d(v / "bluntfinxyz.bin", v / "bluntfinq.bin"),
                     smurf::SeedCurve::line(Vec3(-4, 0.1, 0.3), Vec3(-4, 3.0, 0.3)), 8.0, Vec3(0.3, 0.5, -1), Vec3(1, 0, 0)});
    cases.push_back({"carotid", carotid, smurf::SeedCurve::line(Vec3(116.6, 106.5, 3), Vec3(113.4, 101.5, 3)), 8.0,
                     Vec3(-0.55, -0.84, -0.3), Vec3(0, 0, 1)});
  }
  for (const Case& c : cases) draw(c, out);
} catch (const smurf::Error& e) {
  std::cerr << "stream_surfaces: " << e.what() << '\n';
  return 1;
}
