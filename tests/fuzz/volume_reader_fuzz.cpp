// libFuzzer target for the volume, vector-field and PolyData readers (NRRD attached and
// detached, NIfTI, MetaImage, VTK legacy scalars and vectors, VTK XML .vti/.vts/.vtp, PLOT3D, raw, DICOM series
// through GDCM and OpenVDB grids when the target is built with them): any input must
// give data or a smurf::Error, never a crash, a hang, a huge allocation or undefined behaviour.
// The first byte picks the format, the rest is the file (written to a temporary folder, since
// the readers take paths). Two-file formats split the rest where the second byte says: PLOT3D
// into the grid and the Q file, a detached NRRD into the .nhdr header and its data file
// (input.raw), a raw volume into its layout (readRaw's "SXxSYxSZ:TYPE..." text) and its data.
// A DICOM series (format 12) is two files in a folder (slices, or multi-frame images): the
// second and third bytes give the first file's length (little-endian), the rest is the second
// file. Format 13 is an OpenVDB grid
// (when the target is built with OpenVDB), read sparse: its block ranges and a few values too.
//
//   bash scripts/fuzz.sh [seconds] volume

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "smurf/core/error.h"
#include "smurf/core/poly_data.h"
#include "smurf/volume/readers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const formats[] = {".nrrd", ".nii", ".nii.gz", ".mha", ".vtk", ".vti", ".vts", ".vtp", ".xyz",
                                        ".nhdr", ".raw", ".vtk", "", ".vdb"};
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("smurf-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const int format = data[0] % 14;
  if (format == 12) {  // a DICOM series of two slices
    if (size < 3) return 0;
    const std::size_t rest = size - 3, first = std::min<std::size_t>(rest, data[1] | std::size_t(data[2]) << 8);
    const auto folder = dir / "dicom";
    std::filesystem::create_directories(folder);
    const char* bytes = reinterpret_cast<const char*>(data) + 3;
    std::ofstream(folder / "a", std::ios::binary).write(bytes, std::streamsize(first));
    std::ofstream(folder / "b", std::ios::binary).write(bytes + first, std::streamsize(rest - first));
    try {
      const auto volume = smurf::readDicomSeries(folder);
      for (float v : volume->samples()) {
        if (!(v == v)) __builtin_trap();
      }
    } catch (const smurf::Error&) {
    }
    return 0;
  }
  const auto path = dir / (std::string("input") + formats[format]);
  const auto second = dir / (format == 8 ? "input.q" : "input.data");
  std::string layout;
  if (format >= 8 && format <= 10) {  // two files: the first, then the second
    if (size < 2) return 0;
    const std::size_t rest = size - 2, split = rest * data[1] / 255;
    const char* first = reinterpret_cast<const char*>(data) + 2;
    if (format == 10) {
      layout.assign(first, split);
    } else {
      std::ofstream(path, std::ios::binary).write(first, std::streamsize(split));
    }
    std::ofstream(format == 10 ? path : second, std::ios::binary).write(first + split, std::streamsize(rest - split));
  } else {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data) + 1, std::streamsize(size - 1));
  }
  try {
    if (format == 13) {
      const auto volume = smurf::readVdb(path);
      for (smurf::Kernel k : {smurf::Kernel::Trilinear, smurf::Kernel::CatmullRom}) {
        for (const auto& b : volume->blockRanges(k)) {
          if (!(b.min <= b.max)) __builtin_trap();  // a range that holds nothing
        }
      }
      const smurf::Bounds box = volume->bounds();
      if (!box.empty() && !(volume->value(box.center()) == volume->value(box.center()))) __builtin_trap();
      return 0;
    }
    if (format < 6 || format == 9 || format == 10) {
      const auto volume = format == 10 ? smurf::readRaw(path, smurf::parseRawFormat(layout)) : smurf::readVolume(path);
      for (float v : volume->samples()) {
        if (!(v == v)) __builtin_trap();  // a reader let a NaN through
      }
    } else if (format == 6 || format == 11) {  // VTK XML curvilinear, VTK legacy vectors
      smurf::readVectorField(path);
    } else if (format == 8) {
      smurf::readPlot3d(path, second);
    } else {
      const smurf::PolyData d = smurf::readVtp(path);
      for (const auto& t : d.triangles) {
        for (std::uint32_t v : t) {
          if (v >= d.points.size()) __builtin_trap();  // a reader let a bad index through
        }
      }
      for (const auto& l : d.lines) {
        for (std::uint32_t v : l) {
          if (v >= d.points.size()) __builtin_trap();
        }
      }
    }
  } catch (const smurf::Error&) {
    // the expected answer to bad input
  }
  return 0;
}
