#include "smurf/mesh/mesh_io.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "smurf/core/error.h"

namespace smurf {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw FileError("'" + file + "': " + what);
}

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Whitespace-separated tokens of a text, with line numbers for messages.
class Tokens {
 public:
  Tokens(const std::string& text, std::size_t pos, std::string file)
      : t_(text), p_(pos), file_(std::move(file)) {}
  bool next(std::string& tok) {
    while (p_ < t_.size()) {
      if (t_[p_] == '#') {  // comment to end of line
        while (p_ < t_.size() && t_[p_] != '\n') ++p_;
      } else if (std::isspace(static_cast<unsigned char>(t_[p_]))) {
        if (t_[p_] == '\n') ++line_;
        ++p_;
      } else {
        break;
      }
    }
    if (p_ >= t_.size()) return false;
    const std::size_t b = p_;
    while (p_ < t_.size() && !std::isspace(static_cast<unsigned char>(t_[p_]))) ++p_;
    tok.assign(t_, b, p_ - b);
    return true;
  }
  std::string need(const std::string& what) {
    std::string tok;
    if (!next(tok)) fail(file_, what + ": the file ends early (truncated?)");
    return tok;
  }
  double number(const std::string& what) {
    const std::string tok = need(what);
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end) fail(file_, what + ": '" + tok + "' is not a number");
    return v;
  }
  long long integer(const std::string& what) {
    const std::string tok = need(what);
    char* end = nullptr;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (end == tok.c_str() || *end) fail(file_, what + ": '" + tok + "' is not an integer");
    return v;
  }
  int line() const { return line_; }

 private:
  const std::string& t_;
  std::size_t p_;
  std::string file_;
  int line_ = 1;
};

using Polygons = std::vector<std::vector<std::uint32_t>>;

std::uint32_t index(long long i, std::size_t nv, const std::string& file, std::size_t face) {
  if (i < 0 || std::size_t(i) >= nv) {
    fail(file, "face " + std::to_string(face) + ": vertex index " + std::to_string(i) +
                   " is out of range (the file has " + std::to_string(nv) + " vertices)");
  }
  return std::uint32_t(i);
}

void readOff(const std::string& text, const std::string& file, std::vector<Vec3>& pos, Polygons& faces) {
  Tokens t(text, 0, file);
  const std::string magic = t.need("header");
  if (magic != "OFF" && magic != "COFF" && magic != "NOFF") fail(file, "header: expected OFF, got '" + magic + "'");
  const long long nv = t.integer("vertex count"), nf = t.integer("face count");
  t.integer("edge count");
  if (nv < 0 || nf < 0 || nv > (1LL << 31) || nf > (1LL << 31)) fail(file, "header: bad vertex or face count");
  if (std::size_t(nv + nf) > text.size()) fail(file, "header: more vertices and faces than the file can hold");
  pos.resize(std::size_t(nv));
  for (long long i = 0; i < nv; ++i) {
    const std::string w = "vertex " + std::to_string(i);
    // One coordinate per statement: the order of a call's arguments is unspecified.
    const double x = t.number(w), y = t.number(w), z = t.number(w);
    pos[i] = Vec3(x, y, z);
    if (magic == "COFF") for (int c = 0; c < 4; ++c) t.number(w + " colour");
    if (magic == "NOFF") for (int c = 0; c < 3; ++c) t.number(w + " normal");
  }
  faces.resize(std::size_t(nf));
  // OFF faces may carry colours after their indices: read each face's line by count.
  for (long long f = 0; f < nf; ++f) {
    const std::string w = "face " + std::to_string(f);
    const long long n = t.integer(w + " size");
    if (n < 3 || n > 1000000) fail(file, w + ": " + std::to_string(n) + " vertices (need at least 3)");
    for (long long k = 0; k < n; ++k) faces[f].push_back(index(t.integer(w), pos.size(), file, std::size_t(f)));
  }
}

void readObj(const std::string& text, const std::string& file, std::vector<Vec3>& pos, Polygons& faces) {
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  std::vector<std::pair<long long, int>> raw;  // indices as written, and the line
  std::vector<std::vector<std::pair<long long, int>>> rawFaces;
  while (std::getline(in, line)) {
    ++lineNo;
    std::istringstream l(line);
    std::string key;
    if (!(l >> key) || key[0] == '#') continue;
    if (key == "v") {
      Vec3 p;
      if (!(l >> p.x >> p.y >> p.z)) fail(file, "line " + std::to_string(lineNo) + ": 'v' needs three numbers");
      pos.push_back(p);
    } else if (key == "f") {
      std::vector<std::pair<long long, int>> f;
      std::string tok;
      while (l >> tok) {
        char* end = nullptr;
        const long long i = std::strtoll(tok.c_str(), &end, 10);  // "i", "i/t", "i//n", "i/t/n"
        if (end == tok.c_str() || (*end && *end != '/')) {
          fail(file, "line " + std::to_string(lineNo) + ": '" + tok + "' is not a vertex index");
        }
        f.emplace_back(i, lineNo);
      }
      if (f.size() < 3) fail(file, "line " + std::to_string(lineNo) + ": a face needs at least 3 vertices");
      rawFaces.push_back(std::move(f));
    }
  }
  // Indices are 1-based; negative ones count back from the vertices read so far (here: all).
  for (std::size_t fi = 0; fi < rawFaces.size(); ++fi) {
    std::vector<std::uint32_t> f;
    for (const auto& [i, ln] : rawFaces[fi]) {
      const long long k = i > 0 ? i - 1 : (i < 0 ? (long long)pos.size() + i : -1);
      if (k < 0 || std::size_t(k) >= pos.size()) {
        fail(file, "line " + std::to_string(ln) + " (face " + std::to_string(fi) + "): vertex index " +
                       std::to_string(i) + " is out of range (" + std::to_string(pos.size()) + " vertices)");
      }
      f.push_back(std::uint32_t(k));
    }
    faces.push_back(std::move(f));
  }
}

// PLY: types and their sizes.
int plyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double plyValue(const unsigned char* p, const std::string& t, bool swap) {
  unsigned char b[8];
  const int n = plyTypeSize(t);
  for (int i = 0; i < n; ++i) b[i] = swap ? p[n - 1 - i] : p[i];
  if (t == "char" || t == "int8") return double(static_cast<signed char>(b[0]));
  if (t == "uchar" || t == "uint8") return double(b[0]);
  if (t == "short" || t == "int16") { std::int16_t v; std::memcpy(&v, b, 2); return v; }
  if (t == "ushort" || t == "uint16") { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
  if (t == "int" || t == "int32") { std::int32_t v; std::memcpy(&v, b, 4); return v; }
  if (t == "uint" || t == "uint32") { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
  if (t == "float" || t == "float32") { float v; std::memcpy(&v, b, 4); return v; }
  double v;
  std::memcpy(&v, b, 8);
  return v;
}

struct PlyProperty {
  std::string name, type, countType;  // countType set for lists
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> props;
};

void readPly(const std::string& text, const std::string& file, std::vector<Vec3>& pos, Polygons& faces) {
  const std::size_t end = text.find("end_header");
  if (text.rfind("ply", 0) != 0 || end == std::string::npos) fail(file, "header: not a PLY file (no 'ply' ... 'end_header')");
  std::istringstream h(text.substr(0, end));
  std::string line, format;
  std::vector<PlyElement> elements;
  while (std::getline(h, line)) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "format") {
      l >> format;
    } else if (key == "element") {
      PlyElement e;
      long long n = -1;
      l >> e.name >> n;
      if (n < 0 || n > (1LL << 31)) fail(file, "header: element '" + e.name + "' has a bad count");
      e.count = std::size_t(n);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) fail(file, "header: a property before any element");
      PlyProperty p;
      l >> p.type;
      if (p.type == "list") l >> p.countType >> p.type;
      l >> p.name;
      if (!plyTypeSize(p.type) || (!p.countType.empty() && !plyTypeSize(p.countType))) {
        fail(file, "header: property '" + p.name + "' has an unknown type");
      }
      elements.back().props.push_back(p);
    }
  }
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
    fail(file, "header: unknown format '" + format + "'");
  }
  std::size_t p = text.find('\n', end);
  if (p == std::string::npos) fail(file, "header: nothing after end_header");
  ++p;
  const bool ascii = format == "ascii";
  const bool swap = (format == "binary_big_endian") != (std::endian::native == std::endian::big);
  Tokens tok(text, p, file);
  auto readScalar = [&](const std::string& type, const std::string& what) -> double {
    if (ascii) return tok.number(what);
    const int n = plyTypeSize(type);
    if (p + n > text.size()) fail(file, what + ": the file ends early (truncated?)");
    const double v = plyValue(reinterpret_cast<const unsigned char*>(text.data()) + p, type, swap);
    p += n;
    return v;
  };
  bool haveVertices = false;
  for (const PlyElement& e : elements) {
    const bool isVertex = e.name == "vertex", isFace = e.name == "face";
    int ix = -1, iy = -1, iz = -1, iface = -1;
    for (int k = 0; k < int(e.props.size()); ++k) {
      if (e.props[k].name == "x") ix = k;
      if (e.props[k].name == "y") iy = k;
      if (e.props[k].name == "z") iz = k;
      if (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index") iface = k;
    }
    if (isVertex && (ix < 0 || iy < 0 || iz < 0)) fail(file, "header: the vertex element has no x, y, z");
    if (isFace && iface < 0) fail(file, "header: the face element has no vertex_indices list");
    // Each element needs at least one byte per scalar: refuse counts the file cannot hold.
    if (e.count > text.size()) fail(file, "header: element '" + e.name + "' claims more entries than the file holds");
    if (isVertex) pos.resize(e.count);
    if (isFace) faces.resize(e.count);
    for (std::size_t i = 0; i < e.count; ++i) {
      const std::string what = e.name + " " + std::to_string(i);
      for (int k = 0; k < int(e.props.size()); ++k) {
        const PlyProperty& pr = e.props[k];
        if (!pr.countType.empty()) {
          const double n = readScalar(pr.countType, what + " list size");
          if (!(n >= 0 && n <= 1e6)) fail(file, what + ": bad list size");
          for (int c = 0; c < int(n); ++c) {
            const double v = readScalar(pr.type, what);
            if (isFace && k == iface) {
              if (!haveVertices) fail(file, "faces come before vertices");
              if (v != std::floor(v)) fail(file, what + ": index " + std::to_string(v) + " is not an integer");
              faces[i].push_back(index((long long)v, pos.size(), file, i));
            }
          }
          if (isFace && k == iface && faces[i].size() < 3) {
            fail(file, what + ": " + std::to_string(faces[i].size()) + " vertices (need at least 3)");
          }
        } else {
          const double v = readScalar(pr.type, what);
          if (isVertex) {
            if (k == ix) pos[i].x = v;
            if (k == iy) pos[i].y = v;
            if (k == iz) pos[i].z = v;
          }
        }
      }
    }
    if (isVertex) haveVertices = true;
  }
}

void readStl(const std::string& text, const std::string& file, std::vector<Vec3>& corners) {
  const bool binary = text.size() >= 84 && [&] {
    std::uint32_t n;
    std::memcpy(&n, text.data() + 80, 4);
    return text.size() == 84 + std::size_t(n) * 50;
  }();
  if (binary) {
    std::uint32_t n;
    std::memcpy(&n, text.data() + 80, 4);
    for (std::uint32_t f = 0; f < n; ++f) {
      const char* p = text.data() + 84 + std::size_t(f) * 50 + 12;  // skip the normal
      for (int c = 0; c < 3; ++c) {
        float v[3];
        std::memcpy(v, p + 12 * c, 12);
        corners.emplace_back(v[0], v[1], v[2]);
      }
    }
    return;
  }
  if (text.rfind("solid", 0) != 0) fail(file, "neither a binary STL (size does not match its triangle count) nor ASCII ('solid')");
  Tokens t(text, 0, file);
  std::string w;
  while (t.next(w)) {
    if (w == "vertex") {
      const std::string what = "vertex " + std::to_string(corners.size());
      const double x = t.number(what), y = t.number(what), z = t.number(what);  // in this order
      corners.emplace_back(x, y, z);
    }
  }
  if (corners.size() % 3) fail(file, "the number of vertices is not a multiple of 3 (truncated?)");
}

}  // namespace

std::string MeshReport::summary() const {
  std::ostringstream s;
  s << vertices << " vertices, " << faces << " faces";
  auto item = [&](std::size_t n, const char* what) {
    if (n) s << "; " << n << ' ' << what;
  };
  item(polygonsTriangulated, "polygons triangulated");
  item(degenerateFaces, "degenerate faces removed");
  item(duplicateFaces, "duplicate faces removed");
  item(nonManifoldEdges, "non-manifold edges");
  item(nonManifoldVertices, "non-manifold vertices");
  item(isolatedVertices, "isolated vertices");
  item(boundaryLoops, "boundary loops");
  item(weldedVertices, "STL corners welded");
  if (orientationFlipped) s << "; faces reversed to point outward";
  return s.str();
}

TriangleMesh validateMesh(std::vector<Vec3> positions, const Polygons& polygons,
                          const std::string& name, MeshReport& report) {
  report.vertices = positions.size();
  report.faces = polygons.size();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!isFinite(positions[i])) {
      std::ostringstream s;
      s << "vertex " << i << " has a non-finite coordinate (" << positions[i].x << ", "
        << positions[i].y << ", " << positions[i].z << ")";
      fail(name, s.str());
    }
  }
  TriangleMesh mesh;
  mesh.positions = std::move(positions);
  std::map<std::array<std::uint32_t, 3>, std::size_t> seen;  // sorted vertex triples
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& poly = polygons[f];
    if (poly.size() < 3) fail(name, "face " + std::to_string(f) + " has fewer than 3 vertices");
    for (std::uint32_t v : poly) {
      if (v >= mesh.positions.size()) {
        fail(name, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) + " is out of range");
      }
    }
    if (poly.size() > 3) ++report.polygonsTriangulated;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {  // fan
      const std::array<std::uint32_t, 3> t{poly[0], poly[k], poly[k + 1]};
      const Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || glm::length(glm::cross(b - a, c - a)) == 0.0) {
        ++report.degenerateFaces;
        continue;
      }
      auto key = t;
      std::sort(key.begin(), key.end());
      if (!seen.emplace(key, f).second) {
        ++report.duplicateFaces;
        continue;
      }
      mesh.triangles.push_back(t);
    }
  }
  // Edges: how many triangles use each (undirected); boundary edges are used once.
  std::unordered_map<std::uint64_t, int> edges;
  std::vector<int> used(mesh.positions.size(), 0);
  auto key = [](std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
  };
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      ++edges[key(t[k], t[(k + 1) % 3])];
      ++used[t[k]];
    }
  }
  report.isolatedVertices = std::size_t(std::count(used.begin(), used.end(), 0));
  // Boundary loops: connected components of the boundary-edge graph.
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> boundary;
  for (const auto& [k, n] : edges) {
    if (n > 2) ++report.nonManifoldEdges;
    if (n == 1) {
      const auto a = std::uint32_t(k >> 32), b = std::uint32_t(k & 0xffffffffu);
      boundary[a].push_back(b);
      boundary[b].push_back(a);
    }
  }
  std::unordered_map<std::uint32_t, bool> visited;
  for (const auto& [v, nbrs] : boundary) {
    if (visited[v]) continue;
    ++report.boundaryLoops;
    std::vector<std::uint32_t> stack{v};
    visited[v] = true;
    while (!stack.empty()) {
      const std::uint32_t x = stack.back();
      stack.pop_back();
      for (std::uint32_t y : boundary[x]) {
        if (!visited[y]) {
          visited[y] = true;
          stack.push_back(y);
        }
      }
    }
  }
  // Non-manifold vertices: a vertex whose triangles form more than one fan. Triangles around
  // v are joined when they share an edge (v, w); union-find over them, per vertex.
  std::vector<std::vector<std::uint32_t>> around(mesh.positions.size());
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    for (std::uint32_t v : mesh.triangles[f]) around[v].push_back(f);
  }
  std::vector<std::size_t> parent;
  std::unordered_map<std::uint32_t, std::size_t> firstWithEdge;  // other vertex w -> face slot
  for (std::size_t v = 0; v < around.size(); ++v) {
    const auto& fs = around[v];
    if (fs.size() < 2) continue;
    parent.resize(fs.size());
    for (std::size_t i = 0; i < fs.size(); ++i) parent[i] = i;
    auto find = [&](std::size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    firstWithEdge.clear();
    for (std::size_t i = 0; i < fs.size(); ++i) {
      for (std::uint32_t w : mesh.triangles[fs[i]]) {
        if (w == v) continue;
        const auto [it, added] = firstWithEdge.emplace(w, i);
        if (!added) parent[find(i)] = find(it->second);
      }
    }
    std::size_t roots = 0;
    for (std::size_t i = 0; i < fs.size(); ++i) roots += find(i) == i;
    if (roots > 1) ++report.nonManifoldVertices;
  }
  if (mesh.triangles.empty()) fail(name, "no usable triangles (" + report.summary() + ")");
  return mesh;
}

TriangleMesh readMesh(const fs::path& path, MeshReport& report) {
  const std::string file = path.string();
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const std::string text = readAll(path);
  std::vector<Vec3> pos;
  Polygons faces;
  if (ext == ".off") {
    readOff(text, file, pos, faces);
  } else if (ext == ".obj") {
    readObj(text, file, pos, faces);
  } else if (ext == ".ply") {
    readPly(text, file, pos, faces);
  } else if (ext == ".stl") {
    std::vector<Vec3> corners;
    readStl(text, file, corners);
    // STL repeats the corners of every triangle: weld exact duplicates into shared vertices.
    std::map<std::array<double, 3>, std::uint32_t> ids;
    for (std::size_t i = 0; i < corners.size(); i += 3) {
      std::vector<std::uint32_t> f;
      for (int c = 0; c < 3; ++c) {
        const Vec3& p = corners[i + c];
        const auto [it, added] = ids.emplace(std::array<double, 3>{p.x, p.y, p.z}, std::uint32_t(pos.size()));
        if (added) pos.push_back(p);
        f.push_back(it->second);
      }
      faces.push_back(f);
    }
    report.weldedVertices = corners.size() - pos.size();
  } else {
    fail(file, "unknown mesh format '" + ext + "' (use .obj, .ply, .off or .stl)");
  }
  const std::size_t welded = report.weldedVertices;
  TriangleMesh mesh = validateMesh(std::move(pos), faces, file, report);
  report.weldedVertices = welded;
  return mesh;
}

}  // namespace smurf
