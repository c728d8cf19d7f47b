// libFuzzer target for scene files (loadScene): any input must give a scene or a smurf::Error,
// never a crash, a hang, a huge allocation or undefined behaviour. The input is the JSON text,
// written to scene.json in a temporary folder that also holds the small files a scene may name
// (ball.nrrd, tetra.off, flow.vtk), so that surfaces of every type get built.
//
// Valid scenes whose work is large by design are passed over, not timed out: a stream surface
// asked for more than 64 seeds, a time beyond 20 or a time step under 1e-3, and a camera larger
// than 4096 pixels a side (loadScene builds the camera, not the picture, but a consumer would).
//
//   bash scripts/fuzz.sh [seconds] scene

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "smurf/core/error.h"
#include "smurf/scene/scene_file.h"

namespace {

namespace fs = std::filesystem;

fs::path folder() {
  const fs::path d = fs::temp_directory_path() / ("smurf-scene-fuzz-" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / "ball.nrrd", std::ios::binary)
      << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 3 3\nencoding: ascii\n\n"
         "0 0 0 0 0 0 0 0 0 0 0 0 0 200 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  std::ofstream(d / "tetra.off") << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
  std::ofstream(d / "flow.vtk") << "# vtk DataFile Version 3.0\nf\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n"
                                   "ORIGIN 0 0 0\nSPACING 1 1 1\nPOINT_DATA 8\nVECTORS v float\n"
                                   "1 0 0 1 0 0 1 0 0 1 0 0 1 0.1 0 1 0.1 0 1 0.1 0 1 0.1 0\n";
  return d;
}

// A number in the parsed JSON at `key`, if any.
double numberAt(const nlohmann::json& j, const char* key, double otherwise) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : otherwise;
}

// True for a scene whose work is large by design (see the file comment).
bool largeByDesign(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object()) return false;
  if (const auto s = j.find("surfaces"); s != j.end() && s->is_array()) {
    for (const auto& surface : *s) {
      if (!surface.is_object()) continue;
      if (numberAt(surface, "seeds", 0) > 64 || numberAt(surface, "time", 0) > 20 ||
          numberAt(surface, "timeStep", 1) < 1e-3) {
        return true;
      }
    }
  }
  if (const auto c = j.find("camera"); c != j.end() && c->is_object()) {
    if (const auto size = c->find("size"); size != c->end() && size->is_array()) {
      for (const auto& n : *size) {
        if (n.is_number() && n.get<double>() > 4096) return true;
      }
    }
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = folder();
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (largeByDesign(text)) return 0;
  const fs::path path = dir / "scene.json";
  std::ofstream(path, std::ios::binary) << text;
  try {
    const smurf::Scene scene = smurf::loadScene(path);
    if (!scene.surfaces || !scene.camera) __builtin_trap();  // loadScene promises both
  } catch (const smurf::Error&) {
    // the expected answer to bad input
  }
  return 0;
}
