// Reading time of every volume format against the NRRD reader on the same samples: a real CT
// (the lobster, 301x324x56, from ../shared/data, converted to float32 as the readers store
// it) or, without the data folder, a synthetic 256x256x128 field. Each format is written by
// smurf's own writer into a temporary folder, then read best of 5; the ratio is NRRD's time
// over the format's (above 1: faster than NRRD). OpenVDB (when built with it) is read sparse,
// as its tree.
//
//   build/bin/format_bench [data folder]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <unistd.h>

#include "smurf/smurf.h"

namespace fs = std::filesystem;
using namespace smurf;

namespace {

double bestOf(int runs, const std::function<void()>& read) {
  double best = 1e300;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    read();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) try {
  const fs::path data = argc > 1 ? argv[1] : "../shared/data";
  std::shared_ptr<SampledScalVolData> volume;
  const fs::path lobster = data / "volumes" / "lobster_301x324x56_uint8.raw";
  if (fs::exists(lobster)) {
    volume = readRaw(lobster, parseRawFormat("301x324x56:uint8:little:1,1,1.4"));
  } else {
    Grid g;
    g.size = {256, 256, 128};
    std::vector<float> s(g.sampleCount());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = float(std::sin(0.001 * double(i)) * 100.0);
    volume = std::make_shared<SampledScalVolData>(g, std::move(s), "synthetic");
  }
  const fs::path dir = fs::temp_directory_path() / ("smurf-format-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Format {
    std::string name, file;
    std::function<void(const fs::path&)> write;
  };
  const std::vector<Format> formats = {
      {"NRRD raw", "v.nrrd", [&](const fs::path& p) { writeNrrd(*volume, p); }},
      {"NIfTI-1 .nii", "v.nii", [&](const fs::path& p) { writeNifti(*volume, p); }},
      {"NIfTI-1 .nii.gz", "v.nii.gz", [&](const fs::path& p) { writeNifti(*volume, p); }},
      {"MetaImage raw", "v.mha", [&](const fs::path& p) { writeMetaImage(*volume, p, false); }},
      {"MetaImage zlib", "vz.mha", [&](const fs::path& p) { writeMetaImage(*volume, p, true); }},
      {"VTK XML appended raw", "v.vti", [&](const fs::path& p) { writeVti(*volume, p, VtkXmlFormat::Appended, false); }},
      {"VTK XML appended zlib", "vz.vti", [&](const fs::path& p) { writeVti(*volume, p, VtkXmlFormat::Appended, true); }},
      {"VTK XML base64", "vb.vti", [&](const fs::path& p) { writeVti(*volume, p, VtkXmlFormat::Binary, false); }},
      {"VTK XML ASCII", "va.vti", [&](const fs::path& p) { writeVti(*volume, p, VtkXmlFormat::Ascii, false); }},
  };
  const Grid& g = volume->grid();
  std::printf("%s: %d x %d x %d float32 samples (%.1f MB), reads best of 5\n\n", volume->name().c_str(), g.size[0],
              g.size[1], g.size[2], double(volume->samples().size()) * 4e-6);
  std::printf("| format | file MB | read ms | NRRD time / this | same samples |\n|---|---|---|---|---|\n");
  double nrrd = 0.0;
  for (const Format& f : formats) {
    const fs::path path = dir / f.file;
    f.write(path);
    std::shared_ptr<SampledScalVolData> back;
    const double t = bestOf(5, [&] { back = readVolume(path); });
    if (f.file == "v.nrrd") nrrd = t;
    std::printf("| %s | %.1f | %.1f | %.2f | %s |\n", f.name.c_str(), double(fs::file_size(path)) * 1e-6, t * 1e3, nrrd / t,
                back->samples() == volume->samples() ? "yes" : "NO");
  }
  if (vdbSupported()) {  // OpenVDB: written sparse (samples equal to the corner one left out), read as its tree
    const fs::path path = dir / "v.vdb";
    writeVdb(*volume, path);
    std::shared_ptr<SparseScalVolData> back;
    const double t = bestOf(5, [&] { back = readVdb(path); });
    bool same = true;
    for (int k = 0; k < g.size[2] && same; ++k) {
      for (int j = 0; j < g.size[1] && same; ++j) {
        for (int i = 0; i < g.size[0]; ++i) same = same && back->voxel(i, j, k) == volume->sample(i, j, k);
      }
    }
    std::printf("| OpenVDB (sparse, %.1f MB in memory) | %.1f | %.1f | %.2f | %s |\n", double(back->memoryBytes()) * 1e-6,
                double(fs::file_size(path)) * 1e-6, t * 1e3, nrrd / t, same ? "yes" : "NO");
  }
  fs::remove_all(dir);
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "format_bench: %s\n", e.what());
  return 1;
}
