// VTK XML image data (.vti) and structured grids (.vts) (see readers.h), on the VTK XML
// reader and writer of the core component (src/core/vtk_xml.h).

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>

#include "../core/vtk_xml.h"
#include "grid_util.h"
#include "typed_samples.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"

namespace smurf {
namespace fs = std::filesystem;
using namespace detail;

namespace {

std::array<int, 6> extentOf(const fs::path& path, const XmlNode& node, const char* key) {
  const std::string* text = node.attribute(key);
  if (!text) fail(path, std::string(node.name) + " " + key, "missing");
  const auto e = numbers(path, node.name + " " + key, *text, 6);
  std::array<int, 6> out{};
  for (int i = 0; i < 6; ++i) out[i] = int(integer(path, node.name + " " + key, e[i], -(1ll << 30), 1ll << 30));
  for (int a = 0; a < 3; ++a) {
    if (out[2 * a + 1] < out[2 * a]) fail(path, node.name + " " + key, "axis " + std::to_string(a) + " is empty");
  }
  return out;
}

// The pieces' arrays assembled over the whole extent: `components` values per point.
template <class T>
std::vector<T> assemble(const VtkXmlFile& f, const XmlNode& dataset, const std::array<int, 6>& whole, int components,
                        const std::function<const XmlNode&(const XmlNode& piece)>& arrayOf, const std::string& what) {
  const std::size_t nx = std::size_t(whole[1] - whole[0] + 1), ny = std::size_t(whole[3] - whole[2] + 1),
                    nz = std::size_t(whole[5] - whole[4] + 1);
  const auto pieces = dataset.all("Piece");
  if (pieces.empty()) fail(f.path, "Piece", "none");
  std::size_t inPieces = 0;  // the pieces must lie in the extent and cover it before it is allocated
  for (const XmlNode* piece : pieces) {
    const auto e = extentOf(f.path, *piece, "Extent");
    for (int a = 0; a < 3; ++a) {
      if (e[2 * a] < whole[2 * a] || e[2 * a + 1] > whole[2 * a + 1]) fail(f.path, "Piece Extent", "reaches beyond the WholeExtent");
    }
    inPieces += std::size_t(e[1] - e[0] + 1) * std::size_t(e[3] - e[2] + 1) * std::size_t(e[5] - e[4] + 1);
  }
  if (inPieces < nx * ny * nz) {
    fail(f.path, "Piece", "the pieces hold " + std::to_string(inPieces) + " points; the WholeExtent has " + std::to_string(nx * ny * nz));
  }
  std::vector<T> out;
  std::vector<bool> covered;
  for (const XmlNode* piece : pieces) {
    const auto e = extentOf(f.path, *piece, "Extent");
    const std::size_t px = std::size_t(e[1] - e[0] + 1), py = std::size_t(e[3] - e[2] + 1), pz = std::size_t(e[5] - e[4] + 1);
    const std::vector<T> values = arrayValues<T>(f, arrayOf(*piece), px * py * pz * std::size_t(components), what);
    if (pieces.size() == 1 && px == nx && py == ny && pz == nz) return values;  // the usual case: no copy
    if (out.empty()) {
      out.assign(nx * ny * nz * std::size_t(components), T(0));
      covered.assign(nx * ny * nz, false);
    }
    for (std::size_t k = 0; k < pz; ++k) {
      for (std::size_t j = 0; j < py; ++j) {
        const std::size_t row = ((k + std::size_t(e[4] - whole[4])) * ny + j + std::size_t(e[2] - whole[2])) * nx + std::size_t(e[0] - whole[0]);
        std::copy_n(values.begin() + std::ptrdiff_t((k * py + j) * px * std::size_t(components)), px * std::size_t(components),
                    out.begin() + std::ptrdiff_t(row * std::size_t(components)));
        std::fill_n(covered.begin() + std::ptrdiff_t(row), px, true);
      }
    }
  }
  const auto gap = std::find(covered.begin(), covered.end(), false);
  if (gap != covered.end()) fail(f.path, "Piece", "point " + std::to_string(gap - covered.begin()) + " is in no piece");
  return out;
}

// The grid of an <ImageData> element: sizes from the WholeExtent, index 0 at its start.
Grid imageGrid(const fs::path& path, const XmlNode& image, std::array<int, 6>& whole) {
  whole = extentOf(path, image, "WholeExtent");
  Grid grid;
  for (int a = 0; a < 3; ++a) {
    const long long n = (long long)whole[2 * a + 1] - whole[2 * a] + 1;
    if (n < 2) fail(path, "ImageData WholeExtent", "axis " + std::to_string(a) + " has one point (a 2D image); smurf reads 3D volumes");
    grid.size[a] = int(n);
  }
  auto vec3 = [&](const char* key, Vec3 fallback) {
    const std::string* t = image.attribute(key);
    if (!t) return fallback;
    const auto v = numbers(path, std::string("ImageData ") + key, *t, 3);
    return Vec3(v[0], v[1], v[2]);
  };
  const Vec3 origin = vec3("Origin", Vec3(0.0)), spacing = vec3("Spacing", Vec3(1.0));
  glm::dmat3 direction(1.0);
  if (const std::string* d = image.attribute("Direction")) {  // row by row
    const auto m = numbers(path, "ImageData Direction", *d, 9);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) direction[c][r] = m[3 * r + c];
    }
  }
  const Vec3 steps[3] = {direction[0] * spacing.x, direction[1] * spacing.y, direction[2] * spacing.z};
  setAxisSteps(grid, steps, path, "ImageData Spacing/Direction");
  grid.origin = origin + steps[0] * double(whole[0]) + steps[1] * double(whole[2]) + steps[2] * double(whole[4]);
  try {
    grid.validate("ImageData");
  } catch (const InvalidArgument& e) {
    fail(path, "", e.what());
  }
  return grid;
}

std::string imageAttributes(const Grid& grid) {
  std::ostringstream s;
  s.precision(17);
  const Grid g = withUnitDirections(grid);
  s << " Origin=\"" << g.origin.x << ' ' << g.origin.y << ' ' << g.origin.z << "\" Spacing=\"" << g.spacing.x << ' '
    << g.spacing.y << ' ' << g.spacing.z << "\" Direction=\"";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s << (r || c ? " " : "") << g.direction[c][r];
  }
  s << '"';
  return s.str();
}

}  // namespace

std::shared_ptr<SampledScalVolData> readVtiScalars(const fs::path& path, const std::string& field) {
  const VtkXmlFile f = openVtkXml(path);
  const XmlNode& image = dataset(f, "ImageData");
  std::array<int, 6> whole{};
  const Grid grid = imageGrid(path, image, whole);
  auto arrayOf = [&](const XmlNode& piece) -> const XmlNode& { return pickArray(path, piece, field, "Scalars", 1); };
  // The samples kept in the arrays' type when every piece has the same one and a volume
  // stores it as it is (float otherwise).
  std::optional<VoxelType> type;
  bool same = true;
  for (const XmlNode* piece : image.all("Piece")) {
    const VoxelType t = arrayType(f, arrayOf(*piece), "DataArray");
    same = same && (!type || *type == t);
    type = t;
  }
  const VoxelType stored = same && type && storedAsIs(*type) ? *type : VoxelType::Float32;
  return withStoredType(stored, [&](auto t) {
    return makeVolume(path, grid, assemble<typename decltype(t)::type>(f, image, whole, 1, arrayOf, "DataArray"));
  });
}

std::shared_ptr<SampledVectVolData> readVtkXmlVectors(const fs::path& path, const std::string& field) {
  const VtkXmlFile f = openVtkXml(path);
  const std::string* type = f.root->attribute("type");
  auto vectorsOf = [&](const XmlNode& piece) -> const XmlNode& { return pickArray(path, piece, field, "Vectors", 3); };
  auto checked = [&](std::vector<float> v) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) fail(path, "DataArray", "vector " + std::to_string(i / 3) + " is not finite");
    }
    return v;
  };
  if (type && *type == "StructuredGrid") {
    const XmlNode& sg = dataset(f, "StructuredGrid");
    const auto whole = extentOf(path, sg, "WholeExtent");
    std::array<int, 3> dims{};
    for (int a = 0; a < 3; ++a) {
      const long long n = (long long)whole[2 * a + 1] - whole[2 * a] + 1;
      if (n < 2 || n > (1 << 20)) fail(path, "StructuredGrid WholeExtent", "axis " + std::to_string(a) + " must have 2 to 2^20 points");
      dims[a] = int(n);
    }
    if (double(dims[0]) * dims[1] * dims[2] > double(1ull << 31)) fail(path, "StructuredGrid WholeExtent", "more than 2^31 points");
    const auto coordinates = assemble<double>(
        f, sg, whole, 3,
        [&](const XmlNode& piece) -> const XmlNode& {
          const XmlNode* points = piece.child("Points");
          const XmlNode* array = points ? points->child("DataArray") : nullptr;
          if (!array) fail(path, "Points", "missing");
          return *array;
        },
        "Points");
    std::vector<Vec3> nodes(coordinates.size() / 3);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      nodes[i] = Vec3(coordinates[3 * i], coordinates[3 * i + 1], coordinates[3 * i + 2]);
      if (!isFinite(nodes[i])) fail(path, "Points", "point " + std::to_string(i) + " is not finite");
    }
    auto vectors = checked(assemble<float>(f, sg, whole, 3, vectorsOf, "DataArray"));
    return std::make_shared<SampledVectVolData>(dims, std::move(nodes), std::move(vectors), path.filename().string());
  }
  const XmlNode& image = dataset(f, "ImageData");
  std::array<int, 6> whole{};
  const Grid grid = imageGrid(path, image, whole);
  auto vectors = checked(assemble<float>(f, image, whole, 3, vectorsOf, "DataArray"));
  return std::make_shared<SampledVectVolData>(grid, std::move(vectors), path.filename().string());
}

std::shared_ptr<SampledVectVolData> readVectorField(const fs::path& path, const std::string& field) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".vtk") return readVtkVectors(path, field);
  if (ext == ".vti" || ext == ".vts") return readVtkXmlVectors(path, field);
  fail(path, "", "unknown vector-field format '" + ext + "' (use .vtk, .vti or .vts; PLOT3D needs readPlot3d)");
}

namespace {

std::string extentText(const std::array<int, 3>& size) {
  return "0 " + std::to_string(size[0] - 1) + " 0 " + std::to_string(size[1] - 1) + " 0 " + std::to_string(size[2] - 1);
}

OutArray floats(const std::string& name, int components, const std::vector<float>& v) {
  return OutArray{name, components, VoxelType::Float32, reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(float)};
}

}  // namespace

void writeVti(const SampledScalVolData& volume, const fs::path& path, VtkXmlFormat format, bool compress) {
  const std::string extent = extentText(volume.grid().size);
  writeVtkXml(path, "ImageData", " WholeExtent=\"" + extent + "\"" + imageAttributes(volume.grid()), " Extent=\"" + extent + "\"",
              {{"PointData", " Scalars=\"values\"",
                {OutArray{"values", 1, volume.samples().type(), static_cast<const unsigned char*>(volume.samples().data()),
                          volume.samples().bytes()}}}},
              format, compress);
}

void writeVtkXmlVectors(const SampledVectVolData& field, const fs::path& path, VtkXmlFormat format, bool compress) {
  const std::string ext = lower(path.extension().string()), want = field.isCurvilinear() ? ".vts" : ".vti";
  if ((ext == ".vti" || ext == ".vts") && ext != want) {
    throw InvalidArgument("writeVtkXmlVectors: '" + path.string() + "': a " +
                          (field.isCurvilinear() ? "curvilinear grid is a StructuredGrid (.vts)" : "regular grid is ImageData (.vti)"));
  }
  const std::string extent = extentText(field.grid().size);
  std::vector<OutSection> sections = {{"PointData", " Vectors=\"velocity\"", {floats("velocity", 3, field.samples())}}};
  if (!field.isCurvilinear()) {
    writeVtkXml(path, "ImageData", " WholeExtent=\"" + extent + "\"" + imageAttributes(field.grid()), " Extent=\"" + extent + "\"",
                sections, format, compress);
    return;
  }
  const auto& nodes = field.nodes();
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is three packed doubles");
  sections.push_back({"Points", "", {{"Points", 3, VoxelType::Float64, reinterpret_cast<const unsigned char*>(nodes.data()), nodes.size() * sizeof(Vec3)}}});
  writeVtkXml(path, "StructuredGrid", " WholeExtent=\"" + extent + "\"", " Extent=\"" + extent + "\"", sections, format, compress);
}

}  // namespace smurf
