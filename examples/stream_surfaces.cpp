// Stream surfaces of flows, drawn with the SMURF paper's contour shading over a colour for the
// integration time (dark blue at the seed curve, yellow at the end): the ABC flow, the Lorenz
// system, a screw flow (helicoid) and the measured or simulated flows found in each data
// folder given: the rotating disk reactor of the repository's data/ (VTK XML image data), and
// in ../shared/data the blunt fin (PLOT3D, curvilinear) and the carotid artery (VTK legacy).
//
//   stream_surfaces [output-folder [data-folder ...]]
//   e.g. stream_surfaces out data ../shared/data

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
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path v = std::filesystem::path(argv[i]) / "vectors";
    if (!std::filesystem::is_directory(v)) throw smurf::Error(v.string() + ": no such folder of vector fields");
    int found = 0;
    if (std::filesystem::exists(v / "disk_out_ref.vti")) {
      // Seeded along a radius just above the rotating disk: swirled round and drawn up the axis.
      cases.push_back({"disk", smurf::readVectorField(v / "disk_out_ref.vti"),
                       smurf::SeedCurve::line(Vec3(0.5, 0, 1), Vec3(4.5, 0, 1)), 2.0, Vec3(1, 0.6, -0.5), Vec3(0, 0, 1)});
      ++found;
    }
    if (std::filesystem::exists(v / "bluntfinxyz.bin")) {
      cases.push_back({"bluntfin", smurf::readPlot3d(v / "bluntfinxyz.bin", v / "bluntfinq.bin"),
                       smurf::SeedCurve::line(Vec3(-4, 0.1, 0.3), Vec3(-4, 3.0, 0.3)), 8.0, Vec3(0.3, 0.5, -1), Vec3(1, 0, 0)});
      ++found;
    }
    if (std::filesystem::exists(v / "carotid.vtk")) {
      cases.push_back({"carotid", smurf::readVtkVectors(v / "carotid.vtk"),
                       smurf::SeedCurve::line(Vec3(116.6, 106.5, 3), Vec3(113.4, 101.5, 3)), 8.0, Vec3(-0.55, -0.84, -0.3),
                       Vec3(0, 0, 1)});
      ++found;
    }
    if (found == 0) throw smurf::Error(v.string() + ": none of the flows this example knows");
  }
  for (const Case& c : cases) draw(c, out);
} catch (const smurf::Error& e) {
  std::cerr << "stream_surfaces: " << e.what() << '\n';
  return 1;
}
