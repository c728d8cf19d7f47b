#pragma once
// VTK XML files (internal): the element tree (expat), the data arrays in every encoding VTK
// writes (ASCII, base64, appended raw or base64; zlib blocks; UInt32 or UInt64 headers; both
// byte orders), and a writer of datasets whole or not at all. The dataset kinds build on it:
// ImageData and StructuredGrid in the volume component, PolyData in poly_data.cpp.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "smurf/core/poly_data.h"
#include "smurf/core/scalar_types.h"

namespace smurf::detail {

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

// A parsed file: its tree, its binary conventions and the appended section.
struct VtkXmlFile {
  std::filesystem::path path;
  std::string bytes;  // the whole file
  std::unique_ptr<XmlNode> root;
  Endian endian = Endian::Little;
  std::size_t headerBytes = 4;  // UInt32 or UInt64
  bool zlib = false;
  const char* appended = nullptr;  // after the '_'
  std::size_t appendedSize = 0;
  bool appendedBase64 = false;
};

// Reads and parses a file; FileError naming it for XML errors, an unknown byte order, header
// type or compressor. Raw appended data is kept apart from the XML.
VtkXmlFile openVtkXml(const std::filesystem::path& path);
// The dataset element of a file of `type` ("ImageData", "PolyData", ...).
const XmlNode& dataset(const VtkXmlFile& f, const std::string& type);
// The numeric type of a <DataArray>; FileError naming `what` when it has none or another.
VoxelType arrayType(const VtkXmlFile& f, const XmlNode& array, const std::string& what);
// `count` values of a <DataArray>, converted to T (float or double; an 8- or 16-bit integer
// type for arrays of that type, ASCII numbers checked to be whole and in range); FileError naming `what`
// when the array holds another count, its data is truncated or corrupt, or its type is not
// numeric. Nothing is allocated for a count the data does not bear out.
template <class T>
std::vector<T> arrayValues(const VtkXmlFile& f, const XmlNode& array, std::size_t count, const std::string& what);
// The point-data array to read from a piece: `field` by name, else the active attribute
// (`active` is "Scalars", "Vectors" or "Normals"), else the first of `components`
// components; FileError listing the arrays there are otherwise.
const XmlNode& pickArray(const std::filesystem::path& path, const XmlNode& piece, const std::string& field,
                         const char* active, int components);

// An array to write: `bytes` of `type`, little endian.
struct OutArray {
  std::string name;
  int components = 1;
  VoxelType type = VoxelType::Float32;
  const unsigned char* data = nullptr;
  std::size_t bytes = 0;
};
// A child element of the piece ("PointData", "Points", "Polys", "Lines") with its arrays;
// `attributes` as written into its tag (e.g. ` Scalars="values"`).
struct OutSection {
  std::string name;
  std::string attributes;
  std::vector<OutArray> arrays;
};
// Writes a file of one dataset of `type` with one piece, whole or not at all.
void writeVtkXml(const std::filesystem::path& path, const std::string& type, const std::string& datasetAttributes,
                 const std::string& pieceAttributes, const std::vector<OutSection>& sections, VtkXmlFormat format,
                 bool compress);

}  // namespace smurf::detail
