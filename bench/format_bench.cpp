// Reading time of every volume format against the NRRD reader on the same samples: a real CT
// (the lobster, 301x324x56, from ../shared/data, converted to float32 as the readers store
// it) or, without the data folder, a synthetic 256x256x128 field. Each format is written by
// smurf's own writer into a temporary folder, then read best of 5; the ratio is NRRD's time
// over the format's (above 1: faster than NRRD). OpenVDB (when built with it) is read sparse,
// as its tree. DICOM (when built with GDCM) is a series of uint16 slices written here, read
// through GDCM in the child process that decodes a series; a row beside it times the child
// process alone, sending the same bytes through its pipe.
//
//   build/bin/format_bench [data folder]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>

#include "smurf/smurf.h"
#include "volume/child_process.h"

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

// A DICOM series of `volume` (axis-aligned, samples rounded to uint16), one explicit VR
// little endian file per slice: the elements a CT image needs and the reader reads.
void writeDicomSeries(const SampledScalVolData& volume, const fs::path& dir) {
  fs::create_directories(dir);
  const Grid& g = volume.grid();
  auto element = [](std::string& out, unsigned group, unsigned elem, const char* vr, std::string value) {
    if (value.size() % 2) value.push_back(vr[0] == 'U' && vr[1] == 'I' ? '\0' : ' ');
    auto u16 = [&](unsigned v) { out.push_back(char(v & 0xff)), out.push_back(char(v >> 8)); };
    u16(group), u16(elem);
    out.append(vr, 2);
    if (std::string(vr) == "OW" || std::string(vr) == "OB") {
      u16(0), u16(unsigned(value.size() & 0xffff)), u16(unsigned(value.size() >> 16));
    } else {
      u16(unsigned(value.size()));
    }
    out += value;
  };
  auto us = [](unsigned v) { return std::string{char(v & 0xff), char(v >> 8)}; };
  const std::string series = "1.2.826.0.1.3680043.10.1234.7", sop = "1.2.840.10008.5.1.4.1.1.2";
  for (int k = 0; k < g.size[2]; ++k) {
    const std::string instance = series + "." + std::to_string(k + 1);
    std::string meta;
    element(meta, 0x0002, 0x0001, "OB", std::string("\0\1", 2));
    element(meta, 0x0002, 0x0002, "UI", sop);
    element(meta, 0x0002, 0x0003, "UI", instance);
    element(meta, 0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1");
    std::string file(128, '\0');
    file += "DICM";
    const std::uint32_t length = std::uint32_t(meta.size());
    element(file, 0x0002, 0x0000, "UL", std::string(reinterpret_cast<const char*>(&length), 4));
    file += meta;
    element(file, 0x0008, 0x0016, "UI", sop);
    element(file, 0x0008, 0x0018, "UI", instance);
    element(file, 0x0008, 0x0060, "CS", "CT");
    element(file, 0x0020, 0x000e, "UI", series);
    element(file, 0x0020, 0x0013, "IS", std::to_string(k + 1));
    element(file, 0x0020, 0x0032, "DS", "0\\0\\" + std::to_string(k * g.spacing[2]));
    element(file, 0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0");
    element(file, 0x0028, 0x0002, "US", us(1));
    element(file, 0x0028, 0x0004, "CS", "MONOCHROME2");
    element(file, 0x0028, 0x0010, "US", us(unsigned(g.size[1])));
    element(file, 0x0028, 0x0011, "US", us(unsigned(g.size[0])));
    element(file, 0x0028, 0x0030, "DS", std::to_string(g.spacing[1]) + "\\" + std::to_string(g.spacing[0]));
    element(file, 0x0028, 0x0100, "US", us(16));
    element(file, 0x0028, 0x0101, "US", us(16));
    element(file, 0x0028, 0x0102, "US", us(15));
    element(file, 0x0028, 0x0103, "US", us(0));
    std::string pixels;
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) pixels += us(unsigned(std::lround(std::clamp(volume.sample(i, j, k), 0.0f, 65535.0f))));
    }
    element(file, 0x7fe0, 0x0010, "OW", pixels);
    char name[16];
    std::snprintf(name, sizeof name, "IM%04d", k);
    std::ofstream(dir / name, std::ios::binary) << file;
  }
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
  std::printf("%s: %d x %d x %d %s samples (%.1f MB), reads best of 5\n\n", volume->name().c_str(), g.size[0],
              g.size[1], g.size[2], voxelTypeName(volume->samples().type()), double(volume->samples().bytes()) * 1e-6);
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
  if (dicomSupported() && fs::exists(lobster)) {  // the synthetic field is not integer
    const fs::path series = dir / "dicom";
    writeDicomSeries(*volume, series);
    std::uintmax_t bytes = 0;
    for (const auto& f : fs::directory_iterator(series)) bytes += f.file_size();
    std::shared_ptr<SampledScalVolData> back;
    const double t = bestOf(5, [&] { back = readVolume(series); });
    std::printf("| DICOM series (%d files, uint16) | %.1f | %.1f | %.2f | %s |\n", g.size[2], double(bytes) * 1e-6, t * 1e3,
                nrrd / t, back->samples() == volume->samples() ? "yes" : "NO");
    // The child process alone: started, and sending the series' decoded pixels (uint16), one
    // message per slice, which the parent reads.
    const std::string slice(std::size_t(g.size[0]) * g.size[1] * 2, '\1');
    std::size_t received = 0;
    const double c = bestOf(5, [&] {
      received = 0;
      detail::runInChild(
          [&](detail::ChildChannel& ch) {
            for (int k = 0; k < g.size[2]; ++k) ch.send(slice);
          },
          [&](std::string_view m) { received += std::size_t(std::count(m.begin(), m.end(), '\1')); },
          [](const std::string& how) { throw Error("the child " + how); }, std::chrono::seconds(60));
    });
    std::printf("| (of which: the decoding process, started and sending %.1f MB of pixels) | | %.1f | | %s |\n",
                double(slice.size() * std::size_t(g.size[2])) * 1e-6, c * 1e3, received == slice.size() * std::size_t(g.size[2]) ? "yes" : "NO");
  }
  fs::remove_all(dir);
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "format_bench: %s\n", e.what());
  return 1;
}
