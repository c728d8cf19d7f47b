// Data at gigabyte scale (issue #20): a generated CT-like uint8 volume of 1024^3 samples (1 GiB)
// and a generated torus mesh of about 10M triangles, each beside the dataset it is held to in the
// same run (the lobster CT, lucy subdivided). For each: construction time, peak memory (the
// process's peak resident size, VmHWM, reset before each step) beside the raw data size, rays/s
// of a 1024^2 camera's first hits (position and normal) on one and two threads, and for the
// mesh the jet curvature's time per vertex on one thread.
//
//   scale_bench volume DATA [SIZE]        (SIZE^3 samples, default 1024; DATA: ../shared/data)
//   scale_bench mesh DATA [TRIANGLES]     (default 10000000)
//
// Each part runs in a process of its own, so that its peak memory is its own.

#include <embree3/rtcore.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "curvature_errors.h"
#include "embree_buffers.h"
#include "smurf/smurf.h"

namespace {

using smurf::Vec3;

double seconds(const std::function<void()>& f) { return smurf::bench::bestSeconds(f, 1); }

// A field of /proc/self/status in MiB (VmRSS: resident now, VmHWM: peak since the last reset).
double statusMiB(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(field);
  while (std::getline(in, line)) {
    if (line.compare(0, n, field) == 0 && line.size() > n && line[n] == ':') return std::atof(line.c_str() + n + 1) / 1024.0;
  }
  return -1.0;
}
// Resets VmHWM to the resident size now (Linux 4.0 and later).
void resetPeak() { std::ofstream("/proc/self/clear_refs") << "5"; }

// One step's cost: seconds, and the peak resident memory it reached (MiB).
struct Step {
  double seconds, peakMiB;
};
Step measured(const std::function<void()>& f) {
  resetPeak();
  const double s = seconds(f);
  return {s, statusMiB("VmHWM")};
}

// First hits with position and normal for every pixel, best of `passes`: rays/s.
double cameraRate(const smurf::Smurf& s, const smurf::Camera& cam, int threads, int passes, long* hits = nullptr) {
  smurf::ParallelOptions po;
  po.threads = threads;
  std::vector<char> hit(std::size_t(cam.width()) * cam.height());
  double best = 1e300;
  for (int pass = 0; pass < passes; ++pass) {
    best = std::min(best, seconds([&] {
      smurf::parallelForPixels(cam.width(), cam.height(), [&](int x, int y) {
        const auto p = s.firstHit(cam.ray(x + 0.5, y + 0.5));
        if (p) (void)p->normal();
        hit[std::size_t(y) * cam.width() + x] = p.has_value();
      }, po);
    }));
  }
  if (hits) {
    *hits = 0;
    for (char h : hit) *hits += h;
  }
  return double(hit.size()) / best;
}

// --- the volume ---------------------------------------------------------------------------

// A CT-like phantom in [0, 1]^3: a skull-like ellipsoidal shell of bone (200) around soft
// tissue (60) in air (0), smooth at the voxel scale, with a little deterministic noise (+-6).
std::uint8_t phantom(int i, int j, int k, int n) {
  const double x = (i + 0.5) / n - 0.5, y = (j + 0.5) / n - 0.5, z = (k + 0.5) / n - 0.5;
  const double r = std::sqrt(x * x / 0.16 + y * y / 0.12 + z * z / 0.1);  // 1 on the outer surface
  const double w = 2.0 / n;                                               // transition width
  auto step = [w](double d) {  // 0 outside, 1 inside (exp only where it is not yet 0 or 1)
    return d > 20.0 * w ? 1.0 : d < -20.0 * w ? 0.0 : 1.0 / (1.0 + std::exp(-d / w));
  };
  const double tissue = step(1.0 - r), bone = tissue * step(r - 0.9);
  std::uint32_t h = std::uint32_t(i) * 73856093u ^ std::uint32_t(j) * 19349663u ^ std::uint32_t(k) * 83492791u;
  h = (h ^ (h >> 13)) * 0x5bd1e995u;
  const double noise = double(h >> 24) / 255.0 * 12.0 - 6.0;
  return std::uint8_t(std::clamp(60.0 * tissue + 140.0 * bone + noise * tissue, 0.0, 255.0));
}

void writePhantom(const std::filesystem::path& path, int n) {
  std::ofstream out(path, std::ios::binary);
  std::vector<std::uint8_t> slice(std::size_t(n) * n);
  for (int k = 0; k < n; ++k) {
    smurf::parallelFor(std::size_t(n), [&](std::size_t j) {
      for (int i = 0; i < n; ++i) slice[j * n + i] = phantom(i, int(j), k, n);
    });
    out.write(reinterpret_cast<const char*>(slice.data()), std::streamsize(slice.size()));
  }
  if (!out) throw smurf::FileError("'" + path.string() + "': could not write the phantom");
}

// Reads, builds and casts a volume: one table row.
void volumeRow(const char* name, const std::filesystem::path& file, const std::string& layout, double iso,
               const Vec3& view, const Vec3& up) {
  const double rawMiB = double(std::filesystem::file_size(file)) / (1 << 20);
  std::shared_ptr<smurf::SampledScalVolData> v;
  const Step read = measured([&] { v = smurf::readRaw(file, smurf::parseRawFormat(layout)); });
  const double samplesMiB = double(v->samples().bytes()) / (1 << 20);
  std::shared_ptr<smurf::IsoSmurf> s;
  const Step build = measured([&] { s = smurf::IsoSmurf::create(v, iso); });
  const auto cam = smurf::Camera::framing(v->grid().bounds(), view, up, 30, 1024, 1024);
  long hits = 0;
  resetPeak();
  const double first = seconds([&] { cameraRate(*s, cam, 2, 1, &hits); });  // builds what the rays need
  const double firstPeak = statusMiB("VmHWM");
  const double one = cameraRate(*s, cam, 1, 2), two = cameraRate(*s, cam, 2, 3);
  std::printf("%-22s %9.0f %11.0f %8.2f %8.0f %8.2f %8.0f %9.2f %9.0f %11.0f %11.0f %8.3f %6.1f%%\n", name, rawMiB,
              samplesMiB, read.seconds, read.peakMiB, build.seconds, build.peakMiB, first, firstPeak, one, two,
              1e9 / one / 1e3, 100.0 * double(hits) / (1024.0 * 1024.0));
}

int runVolume(const std::filesystem::path& data, int n) {
  std::printf("IsoSmurf at scale: readRaw (uint8 samples, stored as they are), IsoSmurf::create (trilinear), the\n"
              "first 1024^2 camera pass (2 threads, builds the block ranges the rays need), then first hits\n"
              "with normals, best of 2 (1 thread) and 3 (2 threads). MiB; peak = the process's peak\n"
              "resident size during the step (it holds what earlier steps left).\n\n");
  std::printf("%-22s %9s %11s %8s %8s %8s %8s %9s %9s %11s %11s %8s %7s\n", "volume", "raw MiB", "stored MiB",
              "read s", "peak", "build s", "peak", "first s", "peak", "rays/s 1t", "rays/s 2t", "us/ray", "hits");
  const auto lobster = data / "volumes/lobster_301x324x56_uint8.raw";
  if (std::filesystem::exists(lobster)) {
    volumeRow("lobster 301x324x56", lobster, "301x324x56:uint8:little:1,1,1.4", 50.0, Vec3(0, 0, 1), Vec3(0, -1, 0));
  } else {
    std::printf("(lobster skipped: %s not found)\n", lobster.c_str());
  }
  const auto file = std::filesystem::temp_directory_path() / ("smurf_scale_" + std::to_string(n) + ".raw");
  const double write = seconds([&] { writePhantom(file, n); });
  const std::string layout = std::to_string(n) + "x" + std::to_string(n) + "x" + std::to_string(n) + ":uint8";
  const std::string name = "phantom " + std::to_string(n) + "^3";
  volumeRow(name.c_str(), file, layout, 120.0, Vec3(-1, -0.6, -0.8), Vec3(0, 0, 1));
  std::filesystem::remove(file);
  std::printf("\n(the phantom file took %.1f s to generate and write)\n", write);
  return 0;
}

// --- the mesh -------------------------------------------------------------------------------

// Raw Embree on the same triangles: float vertices and indices in Embree's own buffers and its
// BVH with the flags PolySmurf uses; the resident memory it adds.
double rawEmbreeMiB(const smurf::TriangleMesh& m, double* buildSeconds) {
  resetPeak();
  const double before = statusMiB("VmRSS");
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  *buildSeconds = seconds([&] {
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    smurf::bench::setTriangleBuffers(g, m);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  });
  const double added = statusMiB("VmHWM") - before;
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return added;
}

void meshRow(const char* name, smurf::TriangleMesh m) {
  const double arraysMiB = double(m.positions.size() * sizeof(Vec3) + m.triangles.size() * sizeof(m.triangles[0])) / (1 << 20);
  const double base = statusMiB("VmRSS") - arraysMiB;  // the process without the mesh
  double embreeBuild = 0;
  const double embreeMiB = rawEmbreeMiB(m, &embreeBuild);
  std::shared_ptr<smurf::PolySmurf> s;
  smurf::PolyOptions o;
  o.orientOutward = false;
  const Step build = measured([&] { s = smurf::PolySmurf::fromMesh(std::move(m), name, o); });
  const auto cam = smurf::Camera::framing(s->bounds(), Vec3(-1, -0.6, -0.8), Vec3(0, 0, 1), 30, 1024, 1024);
  resetPeak();
  long hits = 0;
  const double one = cameraRate(*s, cam, 1, 2, &hits), two = cameraRate(*s, cam, 2, 3);
  const double raysPeak = statusMiB("VmHWM");
  smurf::setMaxThreads(1);
  const double jet = seconds([&] {
    (void)smurf::estimateCurvature(s->mesh(), s->topology(), s->vertexNormals(), smurf::CurvatureMethod::Jet);
  });
  smurf::setMaxThreads(0);
  const double vertices = double(s->mesh().positions.size());
  std::printf("%-22s %10zu %9.0f %9.0f %8.2f %8.2f %8.0f %8.2f %9.0f %11.0f %11.0f %8.2f %10.2f\n", name,
              s->mesh().triangles.size(), arraysMiB, embreeMiB, embreeBuild, build.seconds, build.peakMiB - base,
              (build.peakMiB - base) / (arraysMiB + embreeMiB), raysPeak - base, one, two, 100.0 * double(hits) / (1024.0 * 1024.0),
              jet * 1e6 / vertices);
}

int runMesh(const std::filesystem::path& data, long triangles) {
  std::printf("PolySmurf at scale: raw Embree on the same triangles (float buffers, robust BVH: the memory it\n"
              "adds and its build time), PolySmurf::fromMesh (topology, normals, double-precision arrays,\n"
              "its Embree scene), first hits with normals of a 1024^2 camera, best of 2 (1 thread) and 3\n"
              "(2 threads), jet curvature on one thread. MiB beyond the process without the mesh; 'x raw'\n"
              "is PolySmurf's peak over mesh arrays + raw Embree.\n\n");
  std::printf("%-22s %10s %9s %9s %8s %8s %8s %8s %9s %11s %11s %8s %10s\n", "mesh", "triangles", "arrays", "Embree",
              "Embree s", "build s", "peak", "x raw", "rays pk", "rays/s 1t", "rays/s 2t", "hits %", "jet us/v");
  const auto lucyFile = data / "meshes/lucy.ply";
  if (std::filesystem::exists(lucyFile)) {
    smurf::TriangleMesh lucy = smurf::PolySmurf::load(lucyFile)->mesh();
    while (lucy.triangles.size() < 1000000) lucy = smurf::subdivide(lucy);
    meshRow("lucy subdivided", std::move(lucy));
  } else {
    std::printf("(lucy skipped: %s not found)\n", lucyFile.c_str());
  }
  // A torus of nu x nv vertices has 2 nu nv triangles; nu = 2 nv.
  const int nv = int(std::lround(std::sqrt(double(triangles) / 4.0))), nu = 2 * nv;
  meshRow(("torus " + std::to_string(nu) + "x" + std::to_string(nv)).c_str(), smurf::reference::torus(nu, nv, 1.0, 0.4).mesh);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || (std::strcmp(argv[1], "volume") != 0 && std::strcmp(argv[1], "mesh") != 0)) {
    std::fprintf(stderr, "usage: scale_bench volume DATA [SIZE] | scale_bench mesh DATA [TRIANGLES]\n");
    return 2;
  }
  try {
    if (!std::strcmp(argv[1], "volume")) return runVolume(argv[2], argc > 3 ? std::atoi(argv[3]) : 1024);
    return runMesh(argv[2], argc > 3 ? std::atol(argv[3]) : 10000000L);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scale_bench: %s\n", e.what());
    return 1;
  }
}
