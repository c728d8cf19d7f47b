// The per-vertex curvature CSV writer (see writeCurvatureCsv in mesh_curvature.h).

#include <charconv>
#include <fstream>
#include <string>

#include "../core/atomic_write.h"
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
    std::string line;
    char buf[32];
    auto number = [&](double x) {
      const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
      line.append(buf, r.ptr);
      line += ',';
    };
    for (std::size_t v = 0; v < c.curvature.size(); ++v) {
      line.clear();
      const Curvature& k = c.curvature[v];
      if (k.defined) {
        for (double x : {k.k1, k.k2, k.dir1.x, k.dir1.y, k.dir1.z, k.dir2.x, k.dir2.y, k.dir2.z}) number(x);
      } else {
        line += "nan,nan,nan,nan,nan,nan,nan,nan,";
      }
      line += v < c.boundary.size() && c.boundary[v] ? "1\n" : "0\n";
      out << line;
    }
    out.close();
    return bool(out);
  });
}

}  // namespace smurf
