// MetaImage (.mha / .mhd) images (see readers.h): a text header of "Key = Value" lines whose
// last, ElementDataFile, says where the voxels are.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <zlib.h>

#include "../core/atomic_write.h"
#include "grid_util.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"

namespace smurf {
namespace fs = std::filesystem;
using namespace detail;

namespace {

VoxelType metaType(const fs::path& path, const std::string& name) {
  static const std::map<std::string, VoxelType> types = {
      {"MET_CHAR", VoxelType::Int8},       {"MET_UCHAR", VoxelType::UInt8},          {"MET_SHORT", VoxelType::Int16},
      {"MET_USHORT", VoxelType::UInt16},   {"MET_INT", VoxelType::Int32},            {"MET_UINT", VoxelType::UInt32},
      {"MET_LONG", VoxelType::Int32},      {"MET_ULONG", VoxelType::UInt32},         {"MET_LONG_LONG", VoxelType::Int64},
      {"MET_ULONG_LONG", VoxelType::UInt64}, {"MET_FLOAT", VoxelType::Float32},      {"MET_DOUBLE", VoxelType::Float64}};
  const auto it = types.find(name);
  if (it == types.end()) {
    fail(path, "ElementType", "'" + name + "' is not a scalar type smurf reads (MET_CHAR ... MET_ULONG_LONG, MET_FLOAT, MET_DOUBLE)");
  }
  return it->second;
}

// `count` values of an ASCII data block (BinaryData = False): decimal numbers separated by
// blanks, each of the element type (an integer type takes integers in its range), as float.
std::vector<float> asciiValues(const fs::path& path, const std::string& text, std::size_t count, VoxelType type) {
  // Every number takes at least two bytes (a digit and a blank, but the last).
  if (count > text.size() / 2 + 1) {
    fail(path, "data", "the ASCII data (" + std::to_string(text.size()) + " bytes) is too short for " + std::to_string(count) +
                           " values");
  }
  const bool integral = type != VoxelType::Float32 && type != VoxelType::Float64;
  double lo = 0, hi = 0;
  switch (type) {
    case VoxelType::Int8: lo = -128, hi = 127; break;
    case VoxelType::UInt8: lo = 0, hi = 255; break;
    case VoxelType::Int16: lo = -32768, hi = 32767; break;
    case VoxelType::UInt16: lo = 0, hi = 65535; break;
    case VoxelType::Int32: lo = -2147483648.0, hi = 2147483647.0; break;
    case VoxelType::UInt32: lo = 0, hi = 4294967295.0; break;
    case VoxelType::Int64: lo = -9223372036854775808.0, hi = 9223372036854775807.0; break;
    case VoxelType::UInt64: lo = 0, hi = 18446744073709551615.0; break;
    default: break;
  }
  std::vector<float> values;
  values.reserve(count);
  std::size_t at = 0;
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  for (;;) {
    while (at < text.size() && blank(text[at])) ++at;
    if (at == text.size()) break;
    std::size_t end = at;
    while (end < text.size() && !blank(text[end])) ++end;
    const std::string token = text.substr(at, end - at);
    const std::string which = "ASCII value " + std::to_string(values.size());
    if (values.size() == count) fail(path, "data", "more than the " + std::to_string(count) + " values DimSize says");
    const double v = parseNumber(path, which, token);
    if (integral && (v != std::floor(v) || v < lo || v > hi)) {
      fail(path, which, "'" + token + "' is not an integer of the element type");
    }
    if (!integral && type == VoxelType::Float32 && std::isfinite(v) && std::fabs(v) > 3.4028234663852886e38) {
      fail(path, which, "'" + token + "' is beyond float32's range");
    }
    values.push_back(float(v));
    at = end;
  }
  if (values.size() != count) {
    fail(path, "data", std::to_string(values.size()) + " ASCII values where DimSize says " + std::to_string(count));
  }
  return values;
}

bool boolean(const fs::path& path, const std::string& field, const std::string& value) {
  const std::string v = lower(value);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  fail(path, field, "'" + value + "' is not True or False");
}

// The file names of a pattern "name%03d.raw min max step" (one integer conversion, %% for %).
std::vector<std::string> patternFiles(const fs::path& path, const std::string& spec, std::size_t want) {
  std::istringstream s(spec);
  std::string pattern, tmin, tmax, tstep, extra;
  if (!(s >> pattern >> tmin >> tmax) || (s >> tstep && s >> extra)) {
    fail(path, "ElementDataFile", "'" + spec + "' is not 'pattern min max [step]'");
  }
  const long long lo = integer(path, "ElementDataFile", parseNumber(path, "ElementDataFile", tmin), 0, 1ll << 40);
  const long long hi = integer(path, "ElementDataFile", parseNumber(path, "ElementDataFile", tmax), 0, 1ll << 40);
  const long long step = tstep.empty() ? 1 : integer(path, "ElementDataFile", parseNumber(path, "ElementDataFile", tstep), -(1ll << 40), 1ll << 40);
  if (step == 0 || (hi - lo) / step < 0 || (hi - lo) % step != 0 || std::size_t((hi - lo) / step + 1) != want) {
    fail(path, "ElementDataFile", "'" + spec + "' names " + (step == 0 ? "no" : std::to_string((hi - lo) / step + 1)) +
                                      " files; the image has " + std::to_string(want) + " slices");
  }
  // Split the pattern at its one conversion: %[0][width]d (or i, u).
  std::string head, tail;
  bool zero = false, found = false;
  int width = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    std::string& out = found ? tail : head;
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    if (found) fail(path, "ElementDataFile", "pattern '" + pattern + "' has more than one conversion");
    std::size_t j = i + 1;
    if (j < pattern.size() && pattern[j] == '0') zero = true, ++j;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100) {
      width = width * 10 + (pattern[j++] - '0');
    }
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i' && pattern[j] != 'u')) {
      fail(path, "ElementDataFile", "pattern '" + pattern + "': only %d, %i, %u with a width are supported");
    }
    found = true;
    i = j;
  }
  if (!found) fail(path, "ElementDataFile", "pattern '" + pattern + "' has no %d");
  std::vector<std::string> files;
  for (long long n = lo;; n += step) {
    std::string digits = std::to_string(n);
    if (int(digits.size()) < width) digits.insert(0, std::size_t(width - int(digits.size())), zero ? '0' : ' ');
    files.push_back(head + digits + tail);
    if (n == hi) break;
  }
  return files;
}

}  // namespace

std::shared_ptr<SampledScalVolData> readMetaImage(const fs::path& path) {
  const std::string text = readText(path, 1 << 20);  // the header is small; the data is read apart
  std::map<std::string, std::string> fields;        // keys in lower case
  std::size_t pos = 0, dataStart = std::string::npos;
  std::string dataFile;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = std::min(end + 1, text.size());
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) fail(path, "header", "line '" + line + "' is not 'Key = Value'");
    const std::string key = lower(trim(line.substr(0, eq))), value = trim(line.substr(eq + 1));
    if (fields.count(key)) fail(path, trim(line.substr(0, eq)), "appears twice");
    fields[key] = value;
    if (key == "elementdatafile") {
      dataFile = value;
      dataStart = pos;
      break;
    }
  }
  if (dataStart == std::string::npos) fail(path, "ElementDataFile", "missing (it ends the header)");
  auto get = [&](const char* key) -> const std::string* {
    const auto it = fields.find(lower(key));
    return it == fields.end() ? nullptr : &it->second;
  };
  auto need = [&](const char* key) -> const std::string& {
    const auto* v = get(key);
    if (!v) fail(path, key, "missing");
    return *v;
  };
  // The first of several spellings of a field.
  auto either = [&](std::initializer_list<const char*> keys) -> std::pair<const char*, const std::string*> {
    for (const char* k : keys) {
      if (const auto* v = get(k)) return {k, v};
    }
    return {*keys.begin(), nullptr};
  };
  if (const auto* t = get("ObjectType"); t && lower(*t) != "image") fail(path, "ObjectType", "'" + *t + "' is not Image");
  if (need("NDims") != "3") fail(path, "NDims", "'" + need("NDims") + "'; smurf reads 3D images");
  if (const auto* c = get("ElementNumberOfChannels"); c && *c != "1") {
    fail(path, "ElementNumberOfChannels", "'" + *c + "'; smurf reads scalar images (1 channel)");
  }
  const bool ascii = get("BinaryData") && !boolean(path, "BinaryData", *get("BinaryData"));
  Grid grid;
  {
    const auto d = numbers(path, "DimSize", need("DimSize"), 3);
    for (int a = 0; a < 3; ++a) grid.size[a] = int(integer(path, "DimSize", d[a], 2, 1 << 20));
  }
  if (const auto [key, v] = either({"ElementSpacing", "ElementSize"}); v) {
    const auto s = numbers(path, key, *v, 3);
    grid.spacing = Vec3(s[0], s[1], s[2]);
  }
  if (const auto [key, v] = either({"Offset", "Position", "Origin"}); v) {
    const auto o = numbers(path, key, *v, 3);
    grid.origin = Vec3(o[0], o[1], o[2]);
  }
  if (const auto [key, v] = either({"TransformMatrix", "Rotation", "Orientation"}); v) {
    const auto m = numbers(path, key, *v, 9);
    Vec3 steps[3];
    for (int a = 0; a < 3; ++a) {
      const Vec3 dir(m[3 * a], m[3 * a + 1], m[3 * a + 2]);
      const double n = glm::length(dir);
      if (!(n > 0.0) || !std::isfinite(n)) fail(path, key, "the direction of index axis " + std::to_string(a) + " is zero");
      steps[a] = dir / n * grid.spacing[a];
    }
    setAxisSteps(grid, steps, path, key);
  }
  try {
    grid.validate("DimSize/ElementSpacing/TransformMatrix");
  } catch (const InvalidArgument& e) {
    fail(path, "", e.what());
  }
  const VoxelType type = metaType(path, need("ElementType"));
  Endian endian = Endian::Little;
  if (const auto [key, v] = either({"BinaryDataByteOrderMSB", "ElementByteOrderMSB"}); v) {
    endian = boolean(path, key, *v) ? Endian::Big : Endian::Little;
  }
  const bool compressed = get("CompressedData") && boolean(path, "CompressedData", *get("CompressedData"));
  if (compressed && ascii) fail(path, "CompressedData", "True with ASCII data (BinaryData = False)");
  long long headerSize = 0;
  if (const auto* h = get("HeaderSize")) {
    headerSize = integer(path, "HeaderSize", parseNumber(path, "HeaderSize", *h), -1, 1ll << 40);
    if (headerSize == -1 && compressed) fail(path, "HeaderSize", "-1 is only valid for uncompressed data");
  }
  std::uintmax_t compressedSize = 0;  // 0: to the end of the file
  if (const auto* c = get("CompressedDataSize"); c && compressed) {
    compressedSize = std::uintmax_t(integer(path, "CompressedDataSize", parseNumber(path, "CompressedDataSize", *c), 1, 1ll << 50));
  }
  const std::size_t bytes = dataBytes(path, grid, type);

  // Where the voxels are: the files and the bytes each holds.
  std::vector<fs::path> files;
  std::uintmax_t localOffset = 0;
  const std::string dfLower = lower(dataFile);
  if (dfLower == "local") {
    files.push_back(path);
    localOffset = dataStart;
  } else if (dfLower.rfind("list", 0) == 0) {
    const std::string dims = trim(dataFile.substr(4));
    if (!dims.empty() && lower(dims) != "2d") fail(path, "ElementDataFile", "'" + dataFile + "': only lists of 2D slices are supported");
    std::istringstream rest(text.substr(dataStart));
    for (std::string name; std::getline(rest, name);) {
      name = trim(name);
      if (!name.empty()) files.push_back(path.parent_path() / name);
    }
    if (files.size() != std::size_t(grid.size[2])) {
      fail(path, "ElementDataFile", "the list names " + std::to_string(files.size()) + " files; DimSize has " +
                                        std::to_string(grid.size[2]) + " slices");
    }
  } else if (dataFile.find('%') != std::string::npos) {
    for (const auto& name : patternFiles(path, dataFile, std::size_t(grid.size[2]))) files.push_back(path.parent_path() / name);
  } else {
    if (dataFile.empty()) fail(path, "ElementDataFile", "empty");
    files.push_back(path.parent_path() / dataFile);
  }
  if (files.size() > 1 && compressedSize) fail(path, "CompressedDataSize", "not supported with several data files");

  std::vector<unsigned char> data;  // grows as the files give their data (no reserve on the header's word)
  std::vector<float> asciiData;
  const std::size_t perFile = bytes / files.size();
  for (const auto& file : files) {
    const auto size = fileSize(file);
    std::uintmax_t offset = file == path && dfLower == "local" ? localOffset : std::uintmax_t(std::max(headerSize, 0ll));
    if (ascii) {
      if (offset > size) fail(file, "data", "missing (the file ends with the header)");
      if (headerSize == -1) fail(path, "HeaderSize", "-1 is only valid for binary data");
      const auto bytesOf = readBytes(file, offset, std::size_t(size - offset));
      const auto part = asciiValues(file, std::string(bytesOf.begin(), bytesOf.end()), perFile / voxelBytes(type), type);
      asciiData.insert(asciiData.end(), part.begin(), part.end());
    } else if (compressed) {
      if (offset > size) fail(file, "data", "missing (the file ends with the header)");
      const std::uintmax_t available = size - offset;
      if (compressedSize > available) {
        fail(file, "CompressedDataSize", std::to_string(compressedSize) + " bytes, but the file holds " +
                                             std::to_string(available) + " after the header");
      }
      const auto packed = readBytes(file, offset, std::size_t(compressedSize ? compressedSize : available));
      auto part = gunzip(file, packed, perFile);
      if (data.empty()) data = std::move(part);
      else data.insert(data.end(), part.begin(), part.end());
    } else {
      if (headerSize == -1) {
        if (size < perFile) fail(file, "data", "the file has " + std::to_string(size) + " bytes, the image needs " + std::to_string(perFile));
        offset = size - perFile;
      }
      if (size != offset + perFile) {
        fail(file, "data", "the file has " + std::to_string(size) + " bytes, the header needs " + std::to_string(offset) +
                               " + " + std::to_string(perFile));
      }
      auto part = readBytes(file, offset, perFile);
      if (data.empty()) data = std::move(part);
      else data.insert(data.end(), part.begin(), part.end());
    }
  }
  if (ascii) return makeVolume(path, grid, std::move(asciiData));
  return makeVolume(path, grid, storedSamples(data.data(), grid.sampleCount(), type, endian));
}

void writeMetaImage(const SampledScalVolData& volume, const fs::path& path, bool compress) {
  static_assert(std::endian::native == std::endian::little, "writeMetaImage assumes a little-endian host");
  const SampleView samples = volume.samples();
  const auto* raw = static_cast<const unsigned char*>(samples.data());
  const std::size_t rawBytes = samples.bytes();
  const char* elementType = "MET_FLOAT";
  switch (samples.type()) {
    case VoxelType::UInt8: elementType = "MET_UCHAR"; break;
    case VoxelType::Int8: elementType = "MET_CHAR"; break;
    case VoxelType::UInt16: elementType = "MET_USHORT"; break;
    case VoxelType::Int16: elementType = "MET_SHORT"; break;
    default: break;
  }
  std::vector<unsigned char> packed;
  if (compress) {
    uLongf size = compressBound(uLong(rawBytes));
    packed.resize(size);
    if (compress2(packed.data(), &size, raw, uLong(rawBytes), 6) != Z_OK) {
      throw FileError("'" + path.string() + "': zlib compression failed");
    }
    packed.resize(size);
  }
  const Grid g = withUnitDirections(volume.grid());
  std::ostringstream h;
  h.precision(17);
  h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = "
    << (compress ? "True" : "False") << '\n';
  if (compress) h << "CompressedDataSize = " << packed.size() << '\n';
  h << "TransformMatrix =";
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) h << ' ' << g.direction[a][b];
  }
  h << "\nOffset = " << g.origin.x << ' ' << g.origin.y << ' ' << g.origin.z << "\nElementSpacing = " << g.spacing.x
    << ' ' << g.spacing.y << ' ' << g.spacing.z << "\nDimSize = " << g.size[0] << ' ' << g.size[1] << ' ' << g.size[2]
    << "\nElementType = " << elementType << "\nElementDataFile = LOCAL\n";
  const std::string header = h.str();
  detail::writeAtomically(path, "'" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    out << header;
    if (compress) out.write(reinterpret_cast<const char*>(packed.data()), std::streamsize(packed.size()));
    else out.write(reinterpret_cast<const char*>(raw), std::streamsize(rawBytes));
    out.close();
    return bool(out);
  });
}

}  // namespace smurf
