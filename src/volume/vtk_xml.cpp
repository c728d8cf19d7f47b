// VTK XML image data (.vti) and structured grids (.vts) (see readers.h), after VTK's "VTK File
// Formats" document: the XML is parsed by expat; the arrays are ASCII, base64 ("binary") or in
// the appended section (raw or base64), each binary array led by a header of UInt32 or UInt64
// integers (its byte count, or for zlib-compressed data the block count, block size, last
// block's size and each block's compressed size), in the file's byte order.

#include <expat.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>

#include "../core/atomic_write.h"
#include "reader_util.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"

namespace smurf {
namespace fs = std::filesystem;
using namespace detail;

namespace {

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;
  std::vector<std::unique_ptr<XmlNode>> children;
  XmlNode* parent = nullptr;

  const std::string* attribute(const std::string& key) const {
    const auto it = attributes.find(key);
    return it == attributes.end() ? nullptr : &it->second;
  }
  std::vector<const XmlNode*> all(const std::string& childName) const {
    std::vector<const XmlNode*> out;
    for (const auto& c : children) {
      if (c->name == childName) out.push_back(c.get());
    }
    return out;
  }
  const XmlNode* child(const std::string& childName) const {
    const auto a = all(childName);
    return a.empty() ? nullptr : a.front();
  }
};

// The element tree of `size` bytes of XML (expat; a FileError naming the line otherwise).
std::unique_ptr<XmlNode> parseXml(const fs::path& path, const char* data, std::size_t size) {
  struct State {
    XmlNode root;
    XmlNode* current = &root;
  } state;
  XML_Parser parser = XML_ParserCreate(nullptr);
  if (!parser) fail(path, "XML", "cannot create the parser");
  XML_SetUserData(parser, &state);
  XML_SetElementHandler(
      parser,
      [](void* user, const XML_Char* name, const XML_Char** attributes) {
        auto& s = *static_cast<State*>(user);
        auto node = std::make_unique<XmlNode>();
        node->name = name;
        node->parent = s.current;
        for (int i = 0; attributes[i]; i += 2) node->attributes[attributes[i]] = attributes[i + 1];
        s.current->children.push_back(std::move(node));
        s.current = s.current->children.back().get();
      },
      [](void* user, const XML_Char*) {
        auto& s = *static_cast<State*>(user);
        s.current = s.current->parent;
      });
  XML_SetCharacterDataHandler(parser, [](void* user, const XML_Char* text, int length) {
    auto& s = *static_cast<State*>(user);
    if (s.current->name == "DataArray") s.current->text.append(text, std::size_t(length));
  });
  std::size_t done = 0;
  bool ok = true;
  do {  // expat takes int lengths
    const std::size_t piece = std::min<std::size_t>(size - done, 1u << 30);
    ok = XML_Parse(parser, data + done, int(piece), done + piece == size) != XML_STATUS_ERROR;
    done += piece;
  } while (ok && done < size);
  if (!ok) {
    const std::string message = std::string("line ") + std::to_string(XML_GetCurrentLineNumber(parser)) + ": " +
                                XML_ErrorString(XML_GetErrorCode(parser));
    XML_ParserFree(parser);
    fail(path, "XML", message);
  }
  XML_ParserFree(parser);
  if (state.root.children.size() != 1) fail(path, "XML", "no root element");
  auto root = std::move(state.root.children.front());
  root->parent = nullptr;
  return root;
}

// Base64 text to bytes, skipping white space; padding may end one encoded run and another
// follow (VTK encodes an array's header and its data apart).
std::vector<unsigned char> base64(const fs::path& path, const std::string& what, const char* text, std::size_t size) {
  static const auto table = [] {
    std::array<signed char, 256> t{};
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(alphabet[i])] = static_cast<signed char>(i);
    return t;
  }();
  std::vector<unsigned char> out;
  out.reserve(size / 4 * 3);
  unsigned quad[4];
  int n = 0, pad = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      if (n < 2) fail(path, what, "base64 padding at character " + std::to_string(i));
      quad[n++] = 0;
      ++pad;
    } else {
      if (table[c] < 0 || pad) fail(path, what, "'" + std::string(1, char(c)) + "' at character " + std::to_string(i) + " is not base64");
      quad[n++] = unsigned(table[c]);
    }
    if (n == 4) {
      const unsigned v = quad[0] << 18 | quad[1] << 12 | quad[2] << 6 | quad[3];
      out.push_back(static_cast<unsigned char>(v >> 16));
      if (pad < 2) out.push_back(static_cast<unsigned char>(v >> 8));
      if (pad < 1) out.push_back(static_cast<unsigned char>(v));
      n = 0, pad = 0;
    }
  }
  if (n) fail(path, what, "base64 data ends inside a group of four characters");
  return out;
}

VoxelType vtkType(const fs::path& path, const std::string& what, const std::string& name) {
  static const std::map<std::string, VoxelType> types = {
      {"Int8", VoxelType::Int8},     {"UInt8", VoxelType::UInt8},     {"Int16", VoxelType::Int16},
      {"UInt16", VoxelType::UInt16}, {"Int32", VoxelType::Int32},     {"UInt32", VoxelType::UInt32},
      {"Int64", VoxelType::Int64},   {"UInt64", VoxelType::UInt64},   {"Float32", VoxelType::Float32},
      {"Float64", VoxelType::Float64}};
  const auto it = types.find(name);
  if (it == types.end()) fail(path, what, "type '" + name + "' is not a numeric type (Int8 ... UInt64, Float32, Float64)");
  return it->second;
}

// A parsed file: its tree, its binary conventions and the appended section.
struct VtkXmlFile {
  fs::path path;
  std::string bytes;  // the whole file
  std::unique_ptr<XmlNode> root;
  Endian endian = Endian::Little;
  std::size_t headerBytes = 4;  // UInt32 or UInt64
  bool zlib = false;
  const char* appended = nullptr;  // after the '_'
  std::size_t appendedSize = 0;
  bool appendedBase64 = false;
};

VtkXmlFile openVtkXml(const fs::path& path) {
  VtkXmlFile f;
  f.path = path;
  {
    const auto size = fileSize(path);
    const auto data = readBytes(path, 0, std::size_t(size));
    f.bytes.assign(data.begin(), data.end());
  }
  // Raw appended data is not XML: the parser sees the file up to <AppendedData ...>, closed.
  std::string xml;
  const auto appendedTag = f.bytes.find("<AppendedData");
  if (appendedTag != std::string::npos) {
    const auto tagEnd = f.bytes.find('>', appendedTag);
    const auto mark = tagEnd == std::string::npos ? tagEnd : f.bytes.find('_', tagEnd);
    if (mark == std::string::npos) fail(path, "AppendedData", "no '_' before the data");
    const auto close = f.bytes.rfind("</AppendedData>");
    if (close == std::string::npos || close < mark) fail(path, "AppendedData", "no </AppendedData> after the data");
    f.appended = f.bytes.data() + mark + 1;
    f.appendedSize = close - mark - 1;
    xml = f.bytes.substr(0, tagEnd + 1) + "</AppendedData></VTKFile>";
  }
  f.root = appendedTag == std::string::npos ? parseXml(path, f.bytes.data(), f.bytes.size())
                                            : parseXml(path, xml.data(), xml.size());
  if (f.root->name != "VTKFile") fail(path, "XML", "the root element is <" + f.root->name + ">, not <VTKFile>");
  if (const auto* order = f.root->attribute("byte_order")) {
    if (*order == "BigEndian") f.endian = Endian::Big;
    else if (*order != "LittleEndian") fail(path, "byte_order", "'" + *order + "' is neither LittleEndian nor BigEndian");
  }
  if (const auto* header = f.root->attribute("header_type")) {
    if (*header == "UInt64") f.headerBytes = 8;
    else if (*header != "UInt32") fail(path, "header_type", "'" + *header + "' is neither UInt32 nor UInt64");
  }
  if (const auto* compressor = f.root->attribute("compressor")) {
    if (*compressor == "vtkZLibDataCompressor") f.zlib = true;
    else if (!compressor->empty()) fail(path, "compressor", "'" + *compressor + "' is not supported (vtkZLibDataCompressor is)");
  }
  if (const auto* a = f.root->child("AppendedData")) {
    const std::string* encoding = a->attribute("encoding");
    if (!encoding || (*encoding != "raw" && *encoding != "base64")) {
      fail(path, "AppendedData", "encoding must be raw or base64");
    }
    f.appendedBase64 = *encoding == "base64";
  }
  return f;
}

std::uint64_t headerInteger(const VtkXmlFile& f, const unsigned char* p) {
  std::uint64_t v = 0;
  for (std::size_t b = 0; b < f.headerBytes; ++b) {
    const std::size_t shift = 8 * (f.endian == Endian::Little ? b : f.headerBytes - 1 - b);
    v |= std::uint64_t(p[b]) << shift;
  }
  return v;
}

// The `bytes` bytes of an array's data from its binary form at p (header first), size bytes
// available.
std::vector<unsigned char> unpack(const VtkXmlFile& f, const std::string& what, const unsigned char* p, std::size_t size,
                                  std::size_t bytes) {
  const std::size_t h = f.headerBytes;
  if (!f.zlib) {
    if (size < h) fail(f.path, what, "the data ends inside its header");
    const std::uint64_t count = headerInteger(f, p);
    if (count != bytes) fail(f.path, what, "holds " + std::to_string(count) + " bytes; the extent needs " + std::to_string(bytes));
    if (size - h < bytes) fail(f.path, what, "the data ends after " + std::to_string(size - h) + " of its " + std::to_string(bytes) + " bytes");
    return std::vector<unsigned char>(p + h, p + h + bytes);
  }
  if (size < 3 * h) fail(f.path, what, "the data ends inside its compression header");
  const std::uint64_t blocks = headerInteger(f, p), blockSize = headerInteger(f, p + h), last = headerInteger(f, p + 2 * h);
  const std::uint64_t lastSize = last ? last : blockSize;
  if (blocks == 0 ? bytes != 0 : (blockSize == 0 || lastSize > blockSize || blocks > bytes / blockSize + 1 ||
                                  (blocks - 1) * blockSize + lastSize != bytes)) {
    fail(f.path, what, "the compression header (" + std::to_string(blocks) + " blocks of " + std::to_string(blockSize) +
                           ", the last " + std::to_string(lastSize) + ") does not give the extent's " + std::to_string(bytes) + " bytes");
  }
  if ((size - 3 * h) / h < blocks) fail(f.path, what, "the data ends inside its compression header");
  std::size_t at = std::size_t(3 * h + blocks * h);
  std::vector<unsigned char> out;  // grows as the blocks inflate (no reserve on the header's word)
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t packed = headerInteger(f, p + 3 * h + b * h);
    if (packed > size - at) fail(f.path, what, "block " + std::to_string(b) + " runs past the end of the data");
    Inflater inflater(f.path, p + at, std::size_t(packed));
    const auto part = inflater.read(std::size_t(b + 1 == blocks ? lastSize : blockSize));
    inflater.expectEnd();
    out.insert(out.end(), part.begin(), part.end());
    at += std::size_t(packed);
  }
  return out;
}

// `count` values of a <DataArray> as T.
template <class T>
std::vector<T> arrayValues(const VtkXmlFile& f, const XmlNode& array, std::size_t count, const std::string& what) {
  const std::string* typeName = array.attribute("type");
  if (!typeName) fail(f.path, what, "no type");
  const VoxelType type = vtkType(f.path, what, *typeName);
  const std::string format = array.attribute("format") ? *array.attribute("format") : "";
  if (format == "ascii") {
    std::vector<T> out;
    // Every ASCII number takes at least two characters: a claim beyond the text is refused
    // before allocating for it.
    if (count > array.text.size() / 2 + 1) fail(f.path, what, "the text holds fewer than the extent's " + std::to_string(count) + " numbers");
    out.reserve(count);
    std::istringstream s(array.text);
    for (std::string t; s >> t;) {
      if (out.size() == count) fail(f.path, what, "more numbers than the extent's " + std::to_string(count));
      out.push_back(T(parseNumber(f.path, what, t)));
    }
    if (out.size() != count) fail(f.path, what, std::to_string(out.size()) + " numbers; the extent needs " + std::to_string(count));
    return out;
  }
  const std::size_t bytes = count * voxelBytes(type);
  std::vector<unsigned char> data;
  if (format == "binary") {
    const auto decoded = base64(f.path, what, array.text.data(), array.text.size());
    data = unpack(f, what, decoded.data(), decoded.size(), bytes);
  } else if (format == "appended") {
    if (!f.appended) fail(f.path, what, "format appended, but the file has no <AppendedData>");
    const std::string* offsetText = array.attribute("offset");
    if (!offsetText) fail(f.path, what, "appended, but no offset");
    const auto offset = std::size_t(integer(f.path, what + " offset", parseNumber(f.path, what + " offset", *offsetText), 0,
                                            (long long)f.appendedSize));
    if (f.appendedBase64) {
      const auto decoded = base64(f.path, what, f.appended + offset, f.appendedSize - offset);
      data = unpack(f, what, decoded.data(), decoded.size(), bytes);
    } else {
      data = unpack(f, what, reinterpret_cast<const unsigned char*>(f.appended) + offset, f.appendedSize - offset, bytes);
    }
  } else {
    fail(f.path, what, "format '" + format + "' is not ascii, binary or appended");
  }
  return convertTo<T>(data.data(), count, type, f.endian);
}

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

// The point-data array to read from a piece: `field` by name, else the active attribute
// (`active` is "Scalars" or "Vectors"), else the first of `components` components.
const XmlNode& pickArray(const fs::path& path, const XmlNode& piece, const std::string& field, const char* active,
                         int components) {
  const XmlNode* pointData = piece.child("PointData");
  const auto arrays = pointData ? pointData->all("DataArray") : std::vector<const XmlNode*>{};
  auto name = [](const XmlNode* a) { return a->attribute("Name") ? *a->attribute("Name") : std::string(); };
  auto componentsOf = [&](const XmlNode* a) {
    const std::string* c = a->attribute("NumberOfComponents");
    return c ? int(integer(path, "DataArray " + name(a) + " NumberOfComponents", parseNumber(path, "NumberOfComponents", *c), 1, 64)) : 1;
  };
  const XmlNode* chosen = nullptr;
  std::string wanted = field;
  if (wanted.empty() && pointData && pointData->attribute(active)) wanted = *pointData->attribute(active);
  for (const XmlNode* a : arrays) {
    if (!wanted.empty() ? name(a) == wanted : componentsOf(a) == components) {
      chosen = a;
      break;
    }
  }
  if (!chosen) {
    std::string list;
    for (const XmlNode* a : arrays) list += (list.empty() ? "" : ", ") + name(a) + " (" + std::to_string(componentsOf(a)) + ")";
    const XmlNode* cells = piece.child("CellData");
    const bool cellArrays = cells && !cells->all("DataArray").empty();
    fail(path, "PointData", (field.empty() ? "no array of " + std::to_string(components) + " components"
                                           : "no array named '" + field + "'") +
                                (list.empty() ? std::string(" (no point data") + (cellArrays ? "; smurf reads point data, not cell data)" : ")")
                                              : " (arrays: " + list + ")"));
  }
  if (componentsOf(chosen) != components) {
    fail(path, "DataArray " + name(chosen), "has " + std::to_string(componentsOf(chosen)) + " components; need " + std::to_string(components));
  }
  return *chosen;
}

// The pieces' arrays assembled over the whole extent: `components` values per point.
template <class T>
std::vector<T> assemble(const VtkXmlFile& f, const XmlNode& dataset, const std::array<int, 6>& whole, int components,
                        const std::function<const XmlNode&(const XmlNode& piece)>& arrayOf, const std::string& what) {
  const std::size_t nx = std::size_t(whole[1] - whole[0] + 1), ny = std::size_t(whole[3] - whole[2] + 1),
                    nz = std::size_t(whole[5] - whole[4] + 1);
  const auto pieces = dataset.all("Piece");
  if (pieces.empty()) fail(f.path, "Piece", "none");
  std::size_t inPieces = 0;  // the pieces must cover the extent before it is allocated
  for (const XmlNode* piece : pieces) {
    const auto e = extentOf(f.path, *piece, "Extent");
    inPieces += std::size_t(e[1] - e[0] + 1) * std::size_t(e[3] - e[2] + 1) * std::size_t(e[5] - e[4] + 1);
  }
  if (inPieces < nx * ny * nz) {
    fail(f.path, "Piece", "the pieces hold " + std::to_string(inPieces) + " points; the WholeExtent has " + std::to_string(nx * ny * nz));
  }
  std::vector<T> out;
  std::vector<bool> covered;
  for (const XmlNode* piece : pieces) {
    const auto e = extentOf(f.path, *piece, "Extent");
    for (int a = 0; a < 3; ++a) {
      if (e[2 * a] < whole[2 * a] || e[2 * a + 1] > whole[2 * a + 1]) fail(f.path, "Piece Extent", "reaches beyond the WholeExtent");
    }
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

const XmlNode& dataset(const VtkXmlFile& f, const std::string& type) {
  const std::string* t = f.root->attribute("type");
  if (!t || *t != type) fail(f.path, "VTKFile type", "'" + (t ? *t : std::string()) + "'; expected " + type);
  const XmlNode* d = f.root->child(type);
  if (!d) fail(f.path, type, "missing");
  return *d;
}

}  // namespace

std::shared_ptr<SampledScalVolData> readVtiScalars(const fs::path& path, const std::string& field) {
  const VtkXmlFile f = openVtkXml(path);
  const XmlNode& image = dataset(f, "ImageData");
  std::array<int, 6> whole{};
  const Grid grid = imageGrid(path, image, whole);
  auto samples = assemble<float>(
      f, image, whole, 1, [&](const XmlNode& piece) -> const XmlNode& { return pickArray(path, piece, field, "Scalars", 1); },
      "DataArray");
  return makeVolume(path, grid, std::move(samples));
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

// --- writers ---

namespace {

std::string base64Text(const unsigned char* p, std::size_t n) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v = unsigned(p[i]) << 16 | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? unsigned(p[i + 2]) : 0u);
    out += alphabet[v >> 18 & 63];
    out += alphabet[v >> 12 & 63];
    out += i + 1 < n ? alphabet[v >> 6 & 63] : '=';
    out += i + 2 < n ? alphabet[v & 63] : '=';
  }
  return out;
}

// An array's binary form: a UInt64 header (little endian) and the data, zlib-compressed in
// blocks of 1 MiB when `compress`.
std::vector<unsigned char> packArray(const unsigned char* data, std::size_t bytes, bool compress) {
  static_assert(std::endian::native == std::endian::little, "the VTK XML writer assumes a little-endian host");
  std::vector<unsigned char> out;
  auto put = [&](std::uint64_t v) {
    const auto at = out.size();
    out.resize(at + 8);
    std::memcpy(out.data() + at, &v, 8);
  };
  if (!compress) {
    out.resize(8 + bytes);
    const std::uint64_t count = bytes;
    std::memcpy(out.data(), &count, 8);
    std::memcpy(out.data() + 8, data, bytes);
    return out;
  }
  constexpr std::size_t kBlock = std::size_t(1) << 20;
  const std::size_t blocks = bytes == 0 ? 0 : (bytes + kBlock - 1) / kBlock;
  put(blocks);
  put(kBlock);
  put(blocks ? bytes - (blocks - 1) * kBlock : 0);
  const std::size_t sizes = out.size();
  out.resize(sizes + 8 * blocks);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t n = std::min(kBlock, bytes - b * kBlock);
    uLongf packed = compressBound(uLong(n));
    const std::size_t at = out.size();
    out.resize(at + packed);
    if (compress2(out.data() + at, &packed, data + b * kBlock, uLong(n), 6) != Z_OK) {
      throw FileError("VTK XML writer: zlib compression failed");
    }
    out.resize(at + packed);
    const std::uint64_t size = packed;
    std::memcpy(out.data() + sizes + 8 * b, &size, 8);
  }
  return out;
}

struct OutArray {
  std::string name;
  int components;
  const char* type;  // "Float32" or "Float64"
  const unsigned char* data;
  std::size_t bytes;
  std::string attribute;  // "Scalars", "Vectors" or "" (Points)
};

// One dataset (ImageData or StructuredGrid) with its point arrays and, for a structured grid,
// its points, written whole or not at all.
void writeVtkXml(const fs::path& path, const std::string& type, const std::string& datasetAttributes,
                 const std::array<int, 3>& size, const std::vector<OutArray>& pointData, const OutArray* points,
                 VtkXmlFormat format, bool compress) {
  std::ostringstream xml;
  xml.precision(17);
  const std::string extent = "0 " + std::to_string(size[0] - 1) + " 0 " + std::to_string(size[1] - 1) + " 0 " +
                             std::to_string(size[2] - 1);
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"" << type
      << "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"";
  if (compress && format != VtkXmlFormat::Ascii) xml << " compressor=\"vtkZLibDataCompressor\"";
  xml << ">\n  <" << type << " WholeExtent=\"" << extent << "\"" << datasetAttributes << ">\n    <Piece Extent=\"" << extent
      << "\">\n";
  std::vector<std::vector<unsigned char>> appended;
  std::size_t offset = 0;
  auto writeArray = [&](const OutArray& a) {
    xml << "        <DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
        << "\" format=\"" << (format == VtkXmlFormat::Ascii ? "ascii" : format == VtkXmlFormat::Binary ? "binary" : "appended")
        << "\"";
    if (format == VtkXmlFormat::Ascii) {
      xml << ">\n";
      const bool wide = std::strcmp(a.type, "Float64") == 0;
      const std::size_t n = a.bytes / (wide ? 8 : 4);
      for (std::size_t i = 0; i < n; ++i) {
        if (wide) {
          double v;
          std::memcpy(&v, a.data + 8 * i, 8);
          xml << v;
        } else {
          float v;
          std::memcpy(&v, a.data + 4 * i, 4);
          xml << std::setprecision(9) << v << std::setprecision(17);
        }
        xml << ((i + 1) % 9 == 0 || i + 1 == n ? '\n' : ' ');
      }
      xml << "        </DataArray>\n";
    } else if (format == VtkXmlFormat::Binary) {
      const auto packed = packArray(a.data, a.bytes, compress);
      xml << ">\n" << base64Text(packed.data(), packed.size()) << "\n        </DataArray>\n";
    } else {
      xml << " offset=\"" << offset << "\"/>\n";
      appended.push_back(packArray(a.data, a.bytes, compress));
      offset += appended.back().size();
    }
  };
  xml << "      <PointData";
  for (const auto& a : pointData) {
    if (!a.attribute.empty()) xml << ' ' << a.attribute << "=\"" << a.name << "\"";
  }
  xml << ">\n";
  for (const auto& a : pointData) writeArray(a);
  xml << "      </PointData>\n";
  if (points) {
    xml << "      <Points>\n";
    writeArray(*points);
    xml << "      </Points>\n";
  }
  xml << "    </Piece>\n  </" << type << ">\n";
  const std::string head = xml.str();
  detail::writeAtomically(path, "'" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    out << head;
    if (!appended.empty()) {
      out << "  <AppendedData encoding=\"raw\">\n   _";
      for (const auto& a : appended) out.write(reinterpret_cast<const char*>(a.data()), std::streamsize(a.size()));
      out << "\n  </AppendedData>\n";
    }
    out << "</VTKFile>\n";
    out.close();
    return bool(out);
  });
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

void writeVti(const SampledScalVolData& volume, const fs::path& path, VtkXmlFormat format, bool compress) {
  const auto& s = volume.samples();
  const OutArray array{"values", 1, "Float32", reinterpret_cast<const unsigned char*>(s.data()), s.size() * sizeof(float), "Scalars"};
  writeVtkXml(path, "ImageData", imageAttributes(volume.grid()), volume.grid().size, {array}, nullptr, format, compress);
}

void writeVtkXmlVectors(const SampledVectVolData& field, const fs::path& path, VtkXmlFormat format, bool compress) {
  const std::string ext = lower(path.extension().string()), want = field.isCurvilinear() ? ".vts" : ".vti";
  if ((ext == ".vti" || ext == ".vts") && ext != want) {
    throw InvalidArgument("writeVtkXmlVectors: '" + path.string() + "': a " +
                          (field.isCurvilinear() ? "curvilinear grid is a StructuredGrid (.vts)" : "regular grid is ImageData (.vti)"));
  }
  const auto& s = field.samples();
  const OutArray vectors{"velocity", 3, "Float32", reinterpret_cast<const unsigned char*>(s.data()), s.size() * sizeof(float), "Vectors"};
  if (!field.isCurvilinear()) {
    writeVtkXml(path, "ImageData", imageAttributes(field.grid()), field.grid().size, {vectors}, nullptr, format, compress);
    return;
  }
  const auto& nodes = field.nodes();
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is three packed doubles");
  const OutArray points{"Points", 3, "Float64", reinterpret_cast<const unsigned char*>(nodes.data()), nodes.size() * sizeof(Vec3), ""};
  writeVtkXml(path, "StructuredGrid", "", field.grid().size, {vectors}, &points, format, compress);
}

}  // namespace smurf
