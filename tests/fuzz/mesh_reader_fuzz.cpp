// libFuzzer target for the mesh readers (OBJ, PLY, OFF, STL) and the validation behind them:
// any input must give a mesh or a smurf::Error, never a crash, a hang, a huge allocation or
// undefined behaviour. The first byte picks the format, the rest is the file.
//
//   bash scripts/fuzz.sh [seconds]    (builds with clang's -fsanitize=fuzzer,address,undefined)

#include <cstddef>
#include <cstdint>
#include <string>

#include "../../src/mesh/mesh_parse.h"
#include "smurf/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const formats[] = {".obj", ".ply", ".off", ".stl"};
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  smurf::MeshReport report;
  try {
    const smurf::TriangleMesh mesh = smurf::detail::parseMesh(text, formats[data[0] % 4], "fuzz", report);
    for (const auto& t : mesh.triangles) {
      for (std::uint32_t v : t) {
        if (v >= mesh.positions.size()) __builtin_trap();  // a reader let a bad index through
      }
    }
  } catch (const smurf::Error&) {
    // the expected answer to bad input
  }
  return 0;
}
