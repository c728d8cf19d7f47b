// libFuzzer target for the volume, vector-field and PolyData readers (NRRD, NIfTI, MetaImage,
// VTK legacy, VTK XML .vti/.vts/.vtp): any input must give data or a smurf::Error, never a
// crash, a hang, a huge allocation or undefined behaviour. The first byte picks the format, the
// rest is the file (written to a temporary folder, since the readers take paths).
//
//   bash scripts/fuzz.sh [seconds] volume

#include <unistd.h>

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
  static const char* const formats[] = {".nrrd", ".nii", ".nii.gz", ".mha", ".vtk", ".vti", ".vts", ".vtp"};
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("smurf-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const int format = data[0] % 8;
  const auto path = dir / (std::string("input") + formats[format]);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data) + 1, std::streamsize(size - 1));
  try {
    if (format < 6) {
      const auto volume = smurf::readVolume(path);
      for (float v : volume->samples()) {
        if (!(v == v)) __builtin_trap();  // a reader let a NaN through
      }
    } else if (format == 6) {
      smurf::readVectorField(path);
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
