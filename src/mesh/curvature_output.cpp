// Per-vertex curvature out: the CSV writer and the named arrays of PolyData (see
// writeCurvatureCsv and curvaturePolyData in mesh_curvature.h).

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "../core/atomic_write.h"
#include "../core/parallel_chunks.h"
#include "smurf/core/error.h"
#include "smurf/mesh/mesh_curvature.h"

namespace smurf {

void writeCurvatureCsv(const MeshCurvature& c, const std::filesystem::path& path) {
  detail::writeAtomically(path, "writing curvature '" + path.string() + "'",
                          [&](const std::filesystem::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    out << "k1,k2,d1x,d1y,d1z,d2x,d2y,d2z,boundary\n";
    // The rows formatted on every core in runs of kRun vertices, kWindow runs at a time, and
    // written in order: about 2 MB of text, whose buffers every window reuses (larger windows,
    // or buffers grown afresh, cost more in fresh pages than the formatting saved). Each
    // number the shortest text that reads back as the same double (to_chars without a
    // precision: 20% faster than 17 digits, 3% less text).
    constexpr std::size_t kRun = 1024, kWindow = 8, kRowBytes = 9 * 25;
    const std::size_t n = c.curvature.size();
    std::vector<std::string> text(kWindow);
    for (std::size_t from = 0; from < n; from += kRun * kWindow) {
      const std::size_t count = std::min(n - from, kRun * kWindow);
      detail::parallelNumberedChunks(count, kRun, 0, [&](std::size_t index, std::size_t begin, std::size_t end) {
        std::string& rows = text[index];
        rows.clear();
        rows.reserve(kRun * kRowBytes);
        char buf[32];
        auto number = [&](double x) {
          const auto r = std::to_chars(buf, buf + sizeof buf, x);
          rows.append(buf, r.ptr);
          rows += ',';
        };
        for (std::size_t v = from + begin; v < from + end; ++v) {
          const Curvature& k = c.curvature[v];
          if (k.defined) {
            for (double x : {k.k1, k.k2, k.dir1.x, k.dir1.y, k.dir1.z, k.dir2.x, k.dir2.y, k.dir2.z}) number(x);
          } else {
            rows += "nan,nan,nan,nan,nan,nan,nan,nan,";
          }
          rows += v < c.boundary.size() && c.boundary[v] ? "1\n" : "0\n";
        }
      });
      for (std::size_t i = 0; i < detail::numberedChunkCount(count, kRun); ++i) {
        out.write(text[i].data(), std::streamsize(text[i].size()));
      }
    }
    out.close();
    return bool(out);
  });
}

PolyData curvaturePolyData(const TriangleMesh& mesh, const MeshCurvature& c) {
  const std::size_t n = mesh.positions.size();
  if (c.curvature.size() != n || c.normal.size() != n) {
    throw InvalidArgument("curvaturePolyData: the curvature has " + std::to_string(c.curvature.size()) +
                          " vertices, the mesh " + std::to_string(n));
  }
  PolyData out;
  out.points = mesh.positions;
  out.triangles = mesh.triangles;
  std::vector<double> normals, k1, k2, mean, gaussian, d1, d2, defined, boundary;
  for (std::size_t v = 0; v < n; ++v) {
    const Curvature& k = c.curvature[v];
    const bool ok = k.defined && (v >= c.defined.size() || c.defined[v]);
    const double nan = std::nan("");
    for (int a = 0; a < 3; ++a) {
      normals.push_back(ok ? c.normal[v][a] : nan);
      d1.push_back(ok ? k.dir1[a] : nan);
      d2.push_back(ok ? k.dir2[a] : nan);
    }
    k1.push_back(ok ? k.k1 : nan);
    k2.push_back(ok ? k.k2 : nan);
    mean.push_back(ok ? k.mean() : nan);
    gaussian.push_back(ok ? k.gaussian() : nan);
    defined.push_back(ok ? 1.0 : 0.0);
    boundary.push_back(v < c.boundary.size() && c.boundary[v] ? 1.0 : 0.0);
  }
  out.addArray("Normals", 3, std::move(normals));
  out.addArray("k1", 1, std::move(k1));
  out.addArray("k2", 1, std::move(k2));
  out.addArray("mean", 1, std::move(mean));
  out.addArray("gaussian", 1, std::move(gaussian));
  out.addArray("d1", 3, std::move(d1));
  out.addArray("d2", 3, std::move(d2));
  out.addArray("defined", 1, std::move(defined));
  out.addArray("boundary", 1, std::move(boundary));
  return out;
}

}  // namespace smurf
