// Vector-field readers and writer (see readers.h).

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <span>

#include "../core/atomic_write.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"
#include "vtk_array.h"

namespace smurf {

std::shared_ptr<SampledVectVolData> readVtkVectors(const std::filesystem::path& path, const std::string& field) {
  detail::VtkArray a = detail::readVtkArray(path, "VECTORS", field);
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (!std::isfinite(a.values[i])) {
      throw FileError("'" + path.string() + "': VECTORS " + a.name + ": vector " + std::to_string(i / 3) +
                      " is not finite");
    }
  }
  if (a.nodes.empty()) return std::make_shared<SampledVectVolData>(a.grid, std::move(a.values), path.filename().string());
  std::vector<Vec3> nodes(a.nodes.size() / 3);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    nodes[i] = Vec3(a.nodes[3 * i], a.nodes[3 * i + 1], a.nodes[3 * i + 2]);
    if (!isFinite(nodes[i])) throw FileError("'" + path.string() + "': POINTS: point " + std::to_string(i) + " is not finite");
  }
  return std::make_shared<SampledVectVolData>(a.grid.size, std::move(nodes), std::move(a.values), path.filename().string());
}

namespace {

// A PLOT3D file's bytes, its dimensions and byte order: the three leading int32 must give a
// file of exactly header + perPoint floats per point (tried big-endian first).
struct Plot3dFile {
  std::vector<unsigned char> bytes;
  std::array<int, 3> dims{};
  bool big = true;
};
Plot3dFile openPlot3d(const std::filesystem::path& path, std::size_t headerFloats, std::size_t perPoint) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError("'" + path.string() + "': cannot open: " + ec.message());
  if (size < 12) throw FileError("'" + path.string() + "': header: shorter than the three dimensions");
  std::ifstream in(path, std::ios::binary);
  unsigned char head[12];
  if (!in.read(reinterpret_cast<char*>(head), 12)) throw FileError("'" + path.string() + "': header: cannot read");
  for (bool big : {true, false}) {
    std::array<int, 3> d{};
    bool ok = true;
    std::uint64_t points = 1;
    for (int a = 0; a < 3; ++a) {
      const unsigned char* b = head + 4 * a;
      const std::uint32_t u = big ? (std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3])
                                  : (std::uint32_t(b[3]) << 24 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[1]) << 8 | b[0]);
      ok = ok && u >= 2 && u <= (1u << 20);
      d[a] = int(u);
      points *= u;
    }
    const std::uint64_t need = 12 + 4 * (headerFloats + perPoint * points);
    if (!ok || points > (1ull << 31) || need > size || size - need > 4096) continue;
    Plot3dFile f;
    f.dims = d;
    f.big = big;
    f.bytes.resize(std::size_t(size - 12));
    if (!in.read(reinterpret_cast<char*>(f.bytes.data()), std::streamsize(f.bytes.size()))) {
      throw FileError("'" + path.string() + "': data: cannot read");
    }
    // Some writers pad the file with zeros (bluntfinq.bin has 484 such bytes); anything
    // else after the data means the dimensions are not what the writer meant.
    for (std::size_t i = std::size_t(need - 12); i < f.bytes.size(); ++i) {
      if (f.bytes[i] != 0) {
        throw FileError("'" + path.string() + "': data: " + std::to_string(size - need) +
                        " bytes after the data the dimensions describe, not all zero padding");
      }
    }
    f.bytes.resize(std::size_t(need - 12));
    return f;
  }
  throw FileError("'" + path.string() + "': header: the dimensions do not match the file's " + std::to_string(size) +
                  " bytes in either byte order (expected a whole-grid 3D single-block file without record markers)");
}

float plot3dFloat(const Plot3dFile& f, std::size_t index) {
  const unsigned char* b = f.bytes.data() + 4 * index;
  const std::uint32_t u = f.big ? (std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3])
                                : (std::uint32_t(b[3]) << 24 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[1]) << 8 | b[0]);
  return std::bit_cast<float>(u);
}

}  // namespace

std::shared_ptr<SampledVectVolData> readPlot3d(const std::filesystem::path& xyz, const std::filesystem::path& q) {
  const Plot3dFile g = openPlot3d(xyz, 0, 3), s = openPlot3d(q, 4, 5);
  if (g.dims != s.dims) {
    throw FileError("'" + q.string() + "': header: dimensions " + std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]) +
                    "x" + std::to_string(s.dims[2]) + " differ from the grid's " + std::to_string(g.dims[0]) + "x" +
                    std::to_string(g.dims[1]) + "x" + std::to_string(g.dims[2]));
  }
  const std::size_t n = std::size_t(g.dims[0]) * g.dims[1] * g.dims[2];
  std::vector<Vec3> nodes(n);
  std::vector<float> velocity(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    nodes[i] = Vec3(plot3dFloat(g, i), plot3dFloat(g, n + i), plot3dFloat(g, 2 * n + i));
    if (!isFinite(nodes[i])) throw FileError("'" + xyz.string() + "': point " + std::to_string(i) + " is not finite");
    const double rho = plot3dFloat(s, 4 + i);
    if (!(rho > 0.0) || !std::isfinite(rho)) {
      throw FileError("'" + q.string() + "': density: point " + std::to_string(i) + " has density " + std::to_string(rho) +
                      " (must be positive)");
    }
    for (int a = 0; a < 3; ++a) {
      velocity[3 * i + a] = float(plot3dFloat(s, 4 + (1 + a) * n + i) / rho);
      if (!std::isfinite(velocity[3 * i + a])) throw FileError("'" + q.string() + "': momentum: point " + std::to_string(i) + " is not finite");
    }
  }
  return std::make_shared<SampledVectVolData>(g.dims, std::move(nodes), std::move(velocity), q.filename().string());
}

void writeVtkVectors(const SampledVectVolData& field, const std::filesystem::path& path) {
  if (field.isCurvilinear()) {
    throw InvalidArgument("writeVtkVectors: '" + field.name() + "' is not on a regular grid");
  }
  if (!field.grid().axisAligned()) {  // STRUCTURED_POINTS has no direction matrix
    throw InvalidArgument("writeVtkVectors: '" + field.name() + "' is on an oriented grid, which VTK legacy files cannot hold");
  }
  detail::writeAtomically(path, "writing vectors '" + path.string() + "'",
                          [&](const std::filesystem::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    const Grid& g = field.grid();
    out.precision(17);
    out << "# vtk DataFile Version 3.0\n" << field.name() << "\nBINARY\nDATASET STRUCTURED_POINTS\n"
        << "DIMENSIONS " << g.size[0] << ' ' << g.size[1] << ' ' << g.size[2] << "\nSPACING " << g.spacing.x
        << ' ' << g.spacing.y << ' ' << g.spacing.z << "\nORIGIN " << g.origin.x << ' ' << g.origin.y << ' '
        << g.origin.z << "\nPOINT_DATA " << g.sampleCount() << "\nVECTORS velocity float\n";
    std::vector<char> bytes(field.samples().size() * 4);
    for (std::size_t i = 0; i < field.samples().size(); ++i) {
      std::uint32_t u = std::bit_cast<std::uint32_t>(field.samples()[i]);
      if constexpr (std::endian::native == std::endian::little) u = __builtin_bswap32(u);  // VTK binary is big-endian
      std::memcpy(&bytes[4 * i], &u, 4);
    }
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out << '\n';
    out.close();
    return bool(out);
  });
}

}  // namespace smurf
