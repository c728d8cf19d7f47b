// Points, triangles and polylines with named arrays, to and from VTK XML PolyData and PLY
// (see poly_data.h).

#include "smurf/core/poly_data.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "atomic_write.h"
#include "reader_util.h"
#include "smurf/core/error.h"
#include "vtk_xml.h"

namespace smurf {
namespace fs = std::filesystem;
using namespace detail;

void PolyData::addArray(std::string name, int components, std::vector<double> values) {
  if (name.empty() || name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos) {
    throw InvalidArgument("PolyData::addArray: '" + name + "' is not a plain name ([A-Za-z0-9_]+)");
  }
  if (array(name)) throw InvalidArgument("PolyData::addArray: '" + name + "' is there already");
  if (components < 1 || values.size() != points.size() * std::size_t(components)) {
    throw InvalidArgument("PolyData::addArray: '" + name + "' has " + std::to_string(values.size()) + " values for " +
                          std::to_string(points.size()) + " points of " + std::to_string(components) + " components");
  }
  pointData.push_back({std::move(name), components, std::move(values)});
}

const PointArray* PolyData::array(const std::string& name) const {
  for (const auto& a : pointData) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

void PolyData::validate(const std::string& what) const {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!isFinite(points[i])) throw InvalidArgument(what + ": point " + std::to_string(i) + " is not finite");
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (const auto v : triangles[t]) {
      if (v >= points.size()) throw InvalidArgument(what + ": triangle " + std::to_string(t) + " names point " + std::to_string(v));
    }
  }
  for (std::size_t l = 0; l < lines.size(); ++l) {
    if (lines[l].size() < 2) throw InvalidArgument(what + ": line " + std::to_string(l) + " has fewer than 2 points");
    for (const auto v : lines[l]) {
      if (v >= points.size()) throw InvalidArgument(what + ": line " + std::to_string(l) + " names point " + std::to_string(v));
    }
  }
  for (const auto& a : pointData) {
    if (a.components < 1 || a.values.size() != points.size() * std::size_t(a.components)) {
      throw InvalidArgument(what + ": array '" + a.name + "' has " + std::to_string(a.values.size()) + " values for " +
                            std::to_string(points.size()) + " points");
    }
  }
}

namespace {

OutArray bytesOf(const std::string& name, int components, VoxelType type, const void* data, std::size_t bytes) {
  return OutArray{name, components, type, static_cast<const unsigned char*>(data), bytes};
}

// Cells as VTK's connectivity and offsets arrays (Int64).
void cells(const std::vector<std::vector<std::uint32_t>>& lists, std::vector<std::int64_t>& connectivity,
           std::vector<std::int64_t>& offsets) {
  for (const auto& c : lists) {
    connectivity.insert(connectivity.end(), c.begin(), c.end());
    offsets.push_back(std::int64_t(connectivity.size()));
  }
}

}  // namespace

void writeVtp(const PolyData& data, const fs::path& path, VtkXmlFormat format, bool compress) {
  data.validate("writeVtp '" + path.string() + "'");
  static_assert(std::endian::native == std::endian::little, "the VTK XML writer assumes a little-endian host");
  std::vector<OutSection> sections;
  OutSection pointData{"PointData", "", {}};
  for (const auto& a : data.pointData) {
    if (a.name == "Normals" && a.components == 3) pointData.attributes = " Normals=\"Normals\"";
    pointData.arrays.push_back(bytesOf(a.name, a.components, VoxelType::Float64, a.values.data(), a.values.size() * sizeof(double)));
  }
  sections.push_back(pointData);
  sections.push_back({"Points", "", {bytesOf("Points", 3, VoxelType::Float64, data.points.data(), data.points.size() * sizeof(Vec3))}});
  std::vector<std::int64_t> polyConnectivity, polyOffsets, lineConnectivity, lineOffsets;
  for (const auto& t : data.triangles) {
    polyConnectivity.insert(polyConnectivity.end(), t.begin(), t.end());
    polyOffsets.push_back(std::int64_t(polyConnectivity.size()));
  }
  cells(data.lines, lineConnectivity, lineOffsets);
  auto cellSection = [&](const char* name, const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets) {
    sections.push_back({name, "", {bytesOf("connectivity", 1, VoxelType::Int64, connectivity.data(), connectivity.size() * 8),
                                   bytesOf("offsets", 1, VoxelType::Int64, offsets.data(), offsets.size() * 8)}});
  };
  cellSection("Lines", lineConnectivity, lineOffsets);
  cellSection("Polys", polyConnectivity, polyOffsets);
  const std::string piece = " NumberOfPoints=\"" + std::to_string(data.points.size()) + "\" NumberOfVerts=\"0\" NumberOfLines=\"" +
                            std::to_string(data.lines.size()) + "\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
                            std::to_string(data.triangles.size()) + "\"";
  writeVtkXml(path, "PolyData", "", piece, sections, format, compress);
}

PolyData readVtp(const fs::path& path) {
  const VtkXmlFile f = openVtkXml(path);
  const XmlNode& poly = dataset(f, "PolyData");
  const auto pieces = poly.all("Piece");
  if (pieces.empty()) fail(path, "Piece", "none");
  PolyData out;
  for (const XmlNode* piece : pieces) {
    auto count = [&](const char* key) -> std::size_t {
      const std::string* t = piece->attribute(key);
      return t ? std::size_t(integer(path, std::string("Piece ") + key, parseNumber(path, std::string("Piece ") + key, *t), 0, 1ll << 31)) : 0;
    };
    const std::size_t points = count("NumberOfPoints"), base = out.points.size();
    if (base + points > std::size_t(UINT32_MAX)) fail(path, "Piece NumberOfPoints", "the pieces hold more than 2^32 points");
    if (count("NumberOfVerts") || count("NumberOfStrips")) fail(path, "Piece", "vertices and triangle strips are not supported");
    if (points) {
      const XmlNode* p = piece->child("Points");
      const XmlNode* array = p ? p->child("DataArray") : nullptr;
      if (!array) fail(path, "Points", "missing");
      const auto xyz = arrayValues<double>(f, *array, 3 * points, "Points");
      for (std::size_t i = 0; i < points; ++i) {
        out.points.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        if (!isFinite(out.points.back())) fail(path, "Points", "point " + std::to_string(i) + " is not finite");
      }
    }
    // A cell section's lists of point indices (offsets first: they say how long connectivity is).
    auto lists = [&](const char* section, std::size_t n) {
      std::vector<std::vector<std::uint32_t>> result;
      if (n == 0) return result;
      const XmlNode* s = piece->child(section);
      if (!s) fail(path, section, "missing");
      const XmlNode *connectivity = nullptr, *offsets = nullptr;
      for (const XmlNode* a : s->all("DataArray")) {
        const std::string* name = a->attribute("Name");
        if (name && *name == "connectivity") connectivity = a;
        if (name && *name == "offsets") offsets = a;
      }
      if (!connectivity || !offsets) fail(path, section, "needs DataArrays named connectivity and offsets");
      const auto ends = arrayValues<double>(f, *offsets, n, std::string(section) + " offsets");
      double previous = 0;
      for (std::size_t c = 0; c < n; ++c) {
        if (!(ends[c] >= previous) || ends[c] != std::floor(ends[c]) || ends[c] > double(1ll << 40)) {
          fail(path, std::string(section) + " offsets", "offset " + std::to_string(c) + " (" + printNumber(ends[c]) + ") is not an increasing integer");
        }
        previous = ends[c];
      }
      const auto ids = arrayValues<double>(f, *connectivity, std::size_t(previous), std::string(section) + " connectivity");
      std::size_t at = 0;
      for (std::size_t c = 0; c < n; ++c) {
        std::vector<std::uint32_t> cell;
        for (; at < std::size_t(ends[c]); ++at) {
          if (!(ids[at] >= 0 && ids[at] < double(points)) || ids[at] != std::floor(ids[at])) {
            fail(path, std::string(section) + " connectivity", "index " + printNumber(ids[at]) + " of cell " + std::to_string(c) +
                                                                   " is not a point of the piece's " + std::to_string(points));
          }
          cell.push_back(std::uint32_t(base + std::size_t(ids[at])));
        }
        result.push_back(std::move(cell));
      }
      return result;
    };
    for (auto& polygon : lists("Polys", count("NumberOfPolys"))) {
      if (polygon.size() < 3) fail(path, "Polys", "a polygon of " + std::to_string(polygon.size()) + " points");
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) out.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
    for (auto& line : lists("Lines", count("NumberOfLines"))) {
      if (line.size() < 2) fail(path, "Lines", "a line of " + std::to_string(line.size()) + " points");
      out.lines.push_back(std::move(line));
    }
    if (const XmlNode* pd = piece->child("PointData")) {
      for (const XmlNode* a : pd->all("DataArray")) {
        const std::string name = a->attribute("Name") ? *a->attribute("Name") : "array" + std::to_string(out.pointData.size());
        const std::string* c = a->attribute("NumberOfComponents");
        const int components = c ? int(integer(path, "DataArray " + name + " NumberOfComponents", parseNumber(path, "NumberOfComponents", *c), 1, 64)) : 1;
        auto values = arrayValues<double>(f, *a, points * std::size_t(components), "DataArray " + name);
        if (piece == pieces.front()) {
          out.pointData.push_back({name, components, std::move(values)});
          continue;
        }
        PointArray* into = nullptr;
        for (auto& existing : out.pointData) into = existing.name == name && existing.components == components ? &existing : into;
        if (!into) fail(path, "DataArray " + name, "is not in the first piece (every piece must have the same arrays)");
        into->values.insert(into->values.end(), values.begin(), values.end());
      }
    }
  }
  for (const auto& a : out.pointData) {
    if (a.values.size() != out.points.size() * std::size_t(a.components)) {
      fail(path, "DataArray " + a.name, "is missing from a piece (every piece must have the same arrays)");
    }
  }
  return out;
}

void writePly(const PolyData& data, const fs::path& path, bool binary) {
  data.validate("writePly '" + path.string() + "'");
  std::size_t edges = 0;
  for (const auto& l : data.lines) edges += l.size() - 1;
  std::ostringstream header;
  header << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\ncomment written by smurf\nelement vertex "
         << data.points.size() << "\nproperty double x\nproperty double y\nproperty double z\n";
  for (const auto& a : data.pointData) {
    for (int c = 0; c < a.components; ++c) {
      header << "property double " << a.name;
      if (a.components == 3) header << '_' << "xyz"[c];
      else if (a.components > 1) header << '_' << c;
      header << '\n';
    }
  }
  header << "element face " << data.triangles.size() << "\nproperty list uchar int vertex_indices\n";
  if (edges) header << "element edge " << edges << "\nproperty int vertex1\nproperty int vertex2\n";
  header << "end_header\n";
  static_assert(std::endian::native == std::endian::little, "writePly assumes a little-endian host");
  writeAtomically(path, "'" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    out << header.str();
    out.precision(17);
    std::vector<double> row;
    for (std::size_t i = 0; i < data.points.size(); ++i) {
      row = {data.points[i].x, data.points[i].y, data.points[i].z};
      for (const auto& a : data.pointData) {
        for (int c = 0; c < a.components; ++c) row.push_back(a.values[i * std::size_t(a.components) + std::size_t(c)]);
      }
      if (binary) {
        out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * sizeof(double)));
      } else {
        for (std::size_t k = 0; k < row.size(); ++k) out << row[k] << (k + 1 == row.size() ? '\n' : ' ');
      }
    }
    for (const auto& t : data.triangles) {
      const std::int32_t v[3] = {std::int32_t(t[0]), std::int32_t(t[1]), std::int32_t(t[2])};
      if (binary) {
        out.put(3);
        out.write(reinterpret_cast<const char*>(v), sizeof v);
      } else {
        out << "3 " << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
      }
    }
    for (const auto& l : data.lines) {
      for (std::size_t k = 0; k + 1 < l.size(); ++k) {
        const std::int32_t v[2] = {std::int32_t(l[k]), std::int32_t(l[k + 1])};
        if (binary) out.write(reinterpret_cast<const char*>(v), sizeof v);
        else out << v[0] << ' ' << v[1] << '\n';
      }
    }
    out.close();
    return bool(out);
  });
}

void writePolyData(const PolyData& data, const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".vtp") return writeVtp(data, path);
  if (ext == ".ply") return writePly(data, path);
  throw InvalidArgument("'" + path.string() + "': unknown output format '" + ext + "' (use .vtp or .ply)");
}

}  // namespace smurf
