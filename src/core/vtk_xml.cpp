// VTK XML files (see vtk_xml.h), after VTK's "VTK File Formats" document: the arrays are
// ASCII, base64 ("binary") or in the appended section (raw or base64), each binary array led by
// a header of UInt32 or UInt64 integers (its byte count, or for zlib-compressed data the block
// count, block size, last block's size and each block's compressed size), in the file's byte
// order.

#include "vtk_xml.h"

#include <expat.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "atomic_write.h"
#include "reader_util.h"
#include "smurf/core/error.h"

namespace smurf::detail {
namespace fs = std::filesystem;

namespace {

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
  std::vector<unsigned char> out(size / 4 * 3 + 3);  // at most; cut to what was decoded
  std::size_t o = 0;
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
      out[o++] = static_cast<unsigned char>(v >> 16);
      if (pad < 2) out[o++] = static_cast<unsigned char>(v >> 8);
      if (pad < 1) out[o++] = static_cast<unsigned char>(v);
      n = 0, pad = 0;
    }
  }
  out.resize(o);
  if (n) fail(path, what, "base64 data ends inside a group of four characters");
  return out;
}

// VTK's names of the numeric types, in VoxelType's order.
constexpr std::pair<const char*, VoxelType> kVtkTypes[] = {
    {"UInt8", VoxelType::UInt8},   {"Int8", VoxelType::Int8},     {"Int16", VoxelType::Int16},
    {"UInt16", VoxelType::UInt16}, {"Int32", VoxelType::Int32},   {"UInt32", VoxelType::UInt32},
    {"Int64", VoxelType::Int64},   {"UInt64", VoxelType::UInt64}, {"Float32", VoxelType::Float32},
    {"Float64", VoxelType::Float64}};

VoxelType vtkType(const fs::path& path, const std::string& what, const std::string& name) {
  for (const auto& [vtk, type] : kVtkTypes) {
    if (name == vtk) return type;
  }
  fail(path, what, "type '" + name + "' is not a numeric type (Int8 ... UInt64, Float32, Float64)");
}

const char* vtkTypeName(VoxelType type) {
  for (const auto& [vtk, t] : kVtkTypes) {
    if (t == type) return vtk;
  }
  return "UInt8";  // not reached: every VoxelType is in the table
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
// available: inflated into `out` when compressed, else a pointer into p itself (no copy).
const unsigned char* unpack(const VtkXmlFile& f, const std::string& what, const unsigned char* p, std::size_t size,
                            std::size_t bytes, std::vector<unsigned char>& out) {
  const std::size_t h = f.headerBytes;
  if (!f.zlib) {
    if (size < h) fail(f.path, what, "the data ends inside its header");
    const std::uint64_t count = headerInteger(f, p);
    if (count != bytes) fail(f.path, what, "holds " + std::to_string(count) + " bytes; the extent needs " + std::to_string(bytes));
    if (size - h < bytes) fail(f.path, what, "the data ends after " + std::to_string(size - h) + " of its " + std::to_string(bytes) + " bytes");
    return p + h;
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
  out.clear();  // grows as the blocks inflate (no reserve on the header's word)
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t packed = headerInteger(f, p + 3 * h + b * h);
    if (packed > size - at) fail(f.path, what, "block " + std::to_string(b) + " runs past the end of the data");
    Inflater inflater(f.path, p + at, std::size_t(packed));
    const auto part = inflater.read(std::size_t(b + 1 == blocks ? lastSize : blockSize));
    inflater.expectEnd();
    out.insert(out.end(), part.begin(), part.end());
    at += std::size_t(packed);
  }
  return out.data();
}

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

}  // namespace

VtkXmlFile openVtkXml(const fs::path& path) {
  VtkXmlFile f;
  f.path = path;
  f.bytes = readText(path, std::size_t(fileSize(path)));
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

// `count` values of a <DataArray> as T.
VoxelType arrayType(const VtkXmlFile& f, const XmlNode& array, const std::string& what) {
  const std::string* typeName = array.attribute("type");
  if (!typeName) fail(f.path, what, "no type");
  return vtkType(f.path, what, *typeName);
}

template <class T>
std::vector<T> arrayValues(const VtkXmlFile& f, const XmlNode& array, std::size_t count, const std::string& what) {
  const VoxelType type = arrayType(f, array, what);
  const std::string format = array.attribute("format") ? *array.attribute("format") : "";
  if (format == "ascii") {
    std::vector<T> out;
    // Every ASCII number takes at least two characters: a claim beyond the text is refused
    // before allocating for it.
    if (count > array.text.size() / 2 + 1) fail(f.path, what, "the text holds fewer than the extent's " + std::to_string(count) + " numbers");
    out.reserve(count);
    const std::string& text = array.text;
    std::string t;
    for (std::size_t i = 0; i < text.size();) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      const std::size_t start = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      if (i == start) break;
      t.assign(text, start, i - start);
      if (out.size() == count) fail(f.path, what, "more numbers than the extent's " + std::to_string(count));
      // NaN and infinities are values in arrays (an undefined curvature); a volume refuses
      // them as samples later, naming the sample.
      const std::string l = lower(t[0] == '-' || t[0] == '+' ? t.substr(1) : t);
      if constexpr (std::is_integral_v<T>) {  // an integer array read as it is: whole numbers in its range
        out.push_back(T(integer(f.path, what, parseNumber(f.path, what, t), std::numeric_limits<T>::min(), std::numeric_limits<T>::max())));
      } else if (l == "nan" || l == "inf" || l == "infinity") {
        out.push_back(l == "nan" ? std::numeric_limits<T>::quiet_NaN() : (t[0] == '-' ? -1 : 1) * std::numeric_limits<T>::infinity());
      } else {
        out.push_back(T(parseNumber(f.path, what, t)));
      }
    }
    if (out.size() != count) fail(f.path, what, std::to_string(out.size()) + " numbers; the extent needs " + std::to_string(count));
    return out;
  }
  const std::size_t bytes = count * voxelBytes(type);
  std::vector<unsigned char> decoded, inflated;
  const unsigned char* data = nullptr;
  if (format == "binary") {
    decoded = base64(f.path, what, array.text.data(), array.text.size());
    data = unpack(f, what, decoded.data(), decoded.size(), bytes, inflated);
  } else if (format == "appended") {
    if (!f.appended) fail(f.path, what, "format appended, but the file has no <AppendedData>");
    const std::string* offsetText = array.attribute("offset");
    if (!offsetText) fail(f.path, what, "appended, but no offset");
    const auto offset = std::size_t(integer(f.path, what + " offset", parseNumber(f.path, what + " offset", *offsetText), 0,
                                            (long long)f.appendedSize));
    if (f.appendedBase64) {
      decoded = base64(f.path, what, f.appended + offset, f.appendedSize - offset);
      data = unpack(f, what, decoded.data(), decoded.size(), bytes, inflated);
    } else {
      data = unpack(f, what, reinterpret_cast<const unsigned char*>(f.appended) + offset, f.appendedSize - offset, bytes, inflated);
    }
  } else {
    fail(f.path, what, "format '" + format + "' is not ascii, binary or appended");
  }
  return convertTo<T>(data, count, type, f.endian);
}

template std::vector<float> arrayValues<float>(const VtkXmlFile&, const XmlNode&, std::size_t, const std::string&);
template std::vector<double> arrayValues<double>(const VtkXmlFile&, const XmlNode&, std::size_t, const std::string&);
template std::vector<std::uint8_t> arrayValues<std::uint8_t>(const VtkXmlFile&, const XmlNode&, std::size_t, const std::string&);
template std::vector<std::int8_t> arrayValues<std::int8_t>(const VtkXmlFile&, const XmlNode&, std::size_t, const std::string&);
template std::vector<std::uint16_t> arrayValues<std::uint16_t>(const VtkXmlFile&, const XmlNode&, std::size_t, const std::string&);
template std::vector<std::int16_t> arrayValues<std::int16_t>(const VtkXmlFile&, const XmlNode&, std::size_t, const std::string&);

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
const XmlNode& dataset(const VtkXmlFile& f, const std::string& type) {
  const std::string* t = f.root->attribute("type");
  if (!t || *t != type) fail(f.path, "VTKFile type", "'" + (t ? *t : std::string()) + "'; expected " + type);
  const XmlNode* d = f.root->child(type);
  if (!d) fail(f.path, type, "missing");
  return *d;
}


void writeVtkXml(const fs::path& path, const std::string& type, const std::string& datasetAttributes,
                 const std::string& pieceAttributes, const std::vector<OutSection>& sections, VtkXmlFormat format,
                 bool compress) {
  std::ostringstream xml;
  xml.precision(17);
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"" << type
      << "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"";
  if (compress && format != VtkXmlFormat::Ascii) xml << " compressor=\"vtkZLibDataCompressor\"";
  xml << ">\n  <" << type << datasetAttributes << ">\n    <Piece" << pieceAttributes << ">\n";
  std::vector<std::vector<unsigned char>> appended;
  std::size_t offset = 0;
  for (const OutSection& section : sections) {
    xml << "      <" << section.name << section.attributes << ">\n";
    for (const OutArray& a : section.arrays) {
      xml << "        <DataArray type=\"" << vtkTypeName(a.type) << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
          << "\" format=\"" << (format == VtkXmlFormat::Ascii ? "ascii" : format == VtkXmlFormat::Binary ? "binary" : "appended")
          << "\"";
      if (format == VtkXmlFormat::Ascii) {
        xml << ">\n";
        // Numbers that read back exactly: 9 digits for float32, 17 for float64, integers whole.
        const auto values = convertTo<double>(a.data, a.bytes / voxelBytes(a.type), a.type, Endian::Little);
        xml << std::setprecision(a.type == VoxelType::Float32 ? 9 : 17);
        for (std::size_t i = 0; i < values.size(); ++i) xml << values[i] << ((i + 1) % 9 == 0 || i + 1 == values.size() ? '\n' : ' ');
        xml << std::setprecision(17) << "        </DataArray>\n";
      } else if (format == VtkXmlFormat::Binary) {
        // As VTK writes it: a compressed array's header and blocks are encoded apart (VTK's
        // reader decodes the header on its own), an uncompressed one in one run.
        const auto packed = packArray(a.data, a.bytes, compress);
        std::uint64_t blocks = 0;
        if (compress) std::memcpy(&blocks, packed.data(), 8);
        const std::size_t head = compress ? std::size_t(8 * (3 + blocks)) : packed.size();
        xml << ">\n" << base64Text(packed.data(), head) << base64Text(packed.data() + head, packed.size() - head)
            << "\n        </DataArray>\n";
      } else {
        xml << " offset=\"" << offset << "\"/>\n";
        appended.push_back(packArray(a.data, a.bytes, compress));
        offset += appended.back().size();
      }
    }
    xml << "      </" << section.name << ">\n";
  }
  xml << "    </Piece>\n  </" << type << ">\n";
  const std::string head = xml.str();
  writeAtomically(path, "'" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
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

}  // namespace smurf::detail
