#include "smurf/volume/readers.h"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <unistd.h>

#include "../core/atomic_write.h"
#include "grid_util.h"
#include "vtk_array.h"
#include "smurf/core/error.h"

namespace smurf {
namespace fs = std::filesystem;

using namespace detail;

RawFormat parseRawFormat(const std::string& spec) {
  std::vector<std::string> parts;
  std::stringstream s(spec);
  for (std::string p; std::getline(s, p, ':');) parts.push_back(p);
  if (parts.size() < 2 || parts.size() > 4) {
    throw InvalidArgument("raw format '" + spec + "': expected SXxSYxSZ:TYPE[:ENDIAN][:DX,DY,DZ]");
  }
  RawFormat f;
  {
    std::istringstream d(parts[0]);
    char x1 = 0, x2 = 0;
    if (!(d >> f.grid.size[0] >> x1 >> f.grid.size[1] >> x2 >> f.grid.size[2]) || x1 != 'x' ||
        x2 != 'x' || !d.eof()) {
      throw InvalidArgument("raw format '" + spec + "': size '" + parts[0] + "' is not SXxSYxSZ");
    }
  }
  f.type = parseVoxelType(parts[1]);
  std::size_t next = 2;
  if (parts.size() > next && (parts[next] == "little" || parts[next] == "big")) {
    f.endian = parts[next] == "big" ? Endian::Big : Endian::Little;
    ++next;
  }
  if (parts.size() > next) {
    std::istringstream d(parts[next]);
    char c1 = 0, c2 = 0;
    if (!(d >> f.grid.spacing.x >> c1 >> f.grid.spacing.y >> c2 >> f.grid.spacing.z) || c1 != ',' ||
        c2 != ',' || !d.eof()) {
      throw InvalidArgument("raw format '" + spec + "': spacing '" + parts[next] +
                            "' is not DX,DY,DZ (or an endianness 'little' / 'big')");
    }
    ++next;
  }
  if (next != parts.size()) throw InvalidArgument("raw format '" + spec + "': unexpected '" + parts[next] + "'");
  f.grid.validate("raw format '" + spec + "'");
  return f;
}

std::shared_ptr<SampledScalVolData> readRaw(const fs::path& path, const RawFormat& format) {
  const std::size_t bytes = dataBytes(path, format.grid, format.type);
  const auto size = fileSize(path);
  if (size != format.headerBytes + bytes) {
    fail(path, "size", "the file has " + std::to_string(size) + " bytes, the format needs " +
                           std::to_string(format.headerBytes) + " + " + std::to_string(bytes));
  }
  return makeVolume(path, format.grid,
                    readStoredSamples(path, format.headerBytes, format.grid.sampleCount(), format.type, format.endian));
}

std::shared_ptr<SampledScalVolData> readNrrd(const fs::path& path) {
  const std::string text = readText(path, 1 << 20);  // headers are small; data is read apart
  if (text.rfind("NRRD000", 0) != 0) fail(path, "magic", "not a NRRD file (no 'NRRD000x' first line)");
  std::size_t pos = text.find('\n');
  if (pos == std::string::npos) fail(path, "header", "ends after the first line");
  ++pos;
  std::map<std::string, std::string> fields;
  bool blankLine = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      blankLine = true;
      break;
    }
    if (line[0] == '#') continue;
    if (line.find(":=") != std::string::npos) continue;  // key/value pairs: not needed here
    const auto colon = line.find(": ");
    if (colon == std::string::npos) fail(path, "header", "line '" + line + "' is not 'field: value'");
    fields[lower(trim(line.substr(0, colon)))] = trim(line.substr(colon + 2));
  }
  auto need = [&](const std::string& f) -> const std::string& {
    auto it = fields.find(f);
    if (it == fields.end()) fail(path, f, "missing");
    return it->second;
  };
  auto get = [&](const std::string& f) -> const std::string* {
    auto it = fields.find(f);
    return it == fields.end() ? nullptr : &it->second;
  };
  if (need("dimension") != "3") fail(path, "dimension", "only 3 is supported, got " + need("dimension"));
  VoxelType type;
  try {
    type = parseVoxelType(need("type"));
  } catch (const InvalidArgument&) {
    fail(path, "type", "unknown type '" + need("type") + "'");
  }
  Grid grid;
  {
    const auto s = numbers(path, "sizes", need("sizes"), 3);
    for (int a = 0; a < 3; ++a) {
      if (!(s[a] >= 2 && s[a] <= (1 << 20)) || s[a] != std::floor(s[a])) {
        fail(path, "sizes", "each size must be an integer between 2 and 2^20");
      }
      grid.size[a] = int(s[a]);
    }
  }
  if (const auto* sp = get("spacings")) {
    const auto s = numbers(path, "spacings", *sp, 3);
    grid.spacing = Vec3(s[0], s[1], s[2]);
  }
  if (const auto* dirs = get("space directions")) {
    // "(ax,ay,az) (bx,by,bz) (cx,cy,cz)": the world step of each index axis. Their lengths
    // are the spacings, their directions the grid's (axis-aligned when they are the axes).
    std::string t = *dirs;
    for (char& c : t) {
      if (c == '(' || c == ')' || c == ',') c = ' ';
    }
    const auto d = numbers(path, "space directions", t, 9);
    const Vec3 steps[3] = {Vec3(d[0], d[1], d[2]), Vec3(d[3], d[4], d[5]), Vec3(d[6], d[7], d[8])};
    setAxisSteps(grid, steps, path, "space directions");
  }
  if (const auto* org = get("space origin")) {
    std::string t = *org;
    for (char& c : t) {
      if (c == '(' || c == ')' || c == ',') c = ' ';
    }
    const auto o = numbers(path, "space origin", t, 3);
    grid.origin = Vec3(o[0], o[1], o[2]);
  }
  try {
    grid.validate("sizes/spacings");
  } catch (const InvalidArgument& e) {
    fail(path, "", e.what());
  }
  const std::string encoding = lower(need("encoding"));
  if (encoding != "raw" && encoding != "gzip" && encoding != "gz") {
    fail(path, "encoding", "'" + encoding + "' is not supported (use raw or gzip)");
  }
  Endian endian = Endian::Little;
  if (const auto* e = get("endian")) {
    if (*e == "big") endian = Endian::Big;
    else if (*e != "little") fail(path, "endian", "must be little or big, got '" + *e + "'");
  } else if (voxelBytes(type) > 1) {
    fail(path, "endian", "missing (required for multi-byte types)");
  }
  long long byteSkip = 0;
  if (const auto* b = get("byte skip")) {
    const double skip = parseNumber(path, "byte skip", *b);
    if (skip != std::floor(skip) || std::fabs(skip) > 1e15) fail(path, "byte skip", "'" + *b + "' is not an integer");
    byteSkip = static_cast<long long>(skip);
  }
  if (byteSkip < -1) fail(path, "byte skip", "must be >= -1");
  if (byteSkip == -1 && encoding != "raw") fail(path, "byte skip", "-1 is only valid for raw encoding");
  const std::size_t bytes = dataBytes(path, grid, type);

  fs::path dataPath = path;
  std::uintmax_t offset = pos;  // attached: data after the blank line
  const std::string* df = get("data file");
  if (!df) df = get("datafile");
  if (df) {
    if (df->rfind("LIST", 0) == 0 || df->find('%') != std::string::npos) {
      fail(path, "data file", "lists and patterns of data files are not supported");
    }
    dataPath = path.parent_path() / *df;
    offset = 0;
  } else if (!blankLine) {
    fail(path, "header", "no blank line before the data and no 'data file' field");
  }
  if (encoding == "raw") {
    if (byteSkip == -1) {
      const auto size = fileSize(dataPath);
      if (size < bytes) fail(dataPath, "data", "shorter than the sizes say");
      offset = size - bytes;
    } else {
      offset += std::uintmax_t(byteSkip);
    }
    if (fileSize(dataPath) != offset + bytes) {
      fail(path, "data", "the file has " + std::to_string(fileSize(dataPath)) + " bytes, the header needs " +
                             std::to_string(offset) + " + " + std::to_string(bytes));
    }
    return makeVolume(dataPath, grid, readStoredSamples(dataPath, offset, grid.sampleCount(), type, endian));
  }
  const auto size = fileSize(dataPath);
  if (offset > size) fail(dataPath, "data", "missing");
  const auto compressed = readBytes(dataPath, offset, std::size_t(size - offset));
  const auto data = gunzip(dataPath, compressed, bytes + std::size_t(byteSkip));
  return makeVolume(dataPath, grid, storedSamples(data.data() + byteSkip, grid.sampleCount(), type, endian));
}

namespace detail {

// A point-data array of a VTK legacy STRUCTURED_POINTS file: `kind` is "SCALARS" (one
// component) or "VECTORS" (three), `field` its name or empty for the first of that kind.
VtkArray readVtkArray(const fs::path& path, const std::string& kind, const std::string& field) {
  const auto size = fileSize(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "", "cannot open for reading");
  auto line = [&](const char* what) {
    std::string l;
    if (!std::getline(in, l)) fail(path, what, "file ends early");
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return l;
  };
  if (line("version").rfind("# vtk DataFile", 0) != 0) fail(path, "header", "not a VTK legacy file");
  line("title");
  const std::string mode = trim(line("format"));
  if (mode != "ASCII" && mode != "BINARY") fail(path, "format", "must be ASCII or BINARY, got '" + mode + "'");
  const bool binary = mode == "BINARY";
  Grid grid;
  bool haveDims = false;
  std::size_t points = 0;
  std::string word;
  auto token = [&](const char* what) {
    std::string t;
    if (!(in >> t)) fail(path, what, "file ends early");
    return t;
  };
  auto number = [&](const char* what) {
    return parseNumber(path, what, token(what));
  };
  // `count` numbers of type t: big-endian binary, or ASCII.
  auto readValues = [&](std::size_t count, VoxelType t, const std::string& what) {
    std::vector<float> values;
    if (binary) {
      const std::uintmax_t offset = std::uintmax_t(in.tellg());
      const std::size_t bytes = count * voxelBytes(t);
      if (offset > size || size - offset < bytes) fail(path, what, "data truncated");
      std::vector<unsigned char> data(bytes);
      in.read(reinterpret_cast<char*>(data.data()), std::streamsize(bytes));
      values = convert(data.data(), count, t, Endian::Big);
    } else {
      // Every ASCII number takes at least two bytes: refuse a header that claims more
      // numbers than the file can hold before allocating for them.
      if (count > size / 2) fail(path, what, "the file is too short for " + std::to_string(count) + " numbers");
      values.resize(count);
      for (auto& v : values) v = float(number("data"));
    }
    return values;
  };
  bool curvilinear = false;
  std::vector<float> nodes;
  auto skipData = [&](std::size_t count, VoxelType t) {
    if (binary) {
      in.seekg(std::streamoff(count * voxelBytes(t)), std::ios::cur);
    } else {
      for (std::size_t i = 0; i < count; ++i) number("data");
    }
  };
  while (in >> word) {
    if (word == "DATASET") {
      const std::string dataset = token("DATASET");
      if (dataset == "STRUCTURED_GRID" && kind == "VECTORS") {
        curvilinear = true;
      } else if (dataset != "STRUCTURED_POINTS") {
        fail(path, "DATASET", kind == "VECTORS" ? "only STRUCTURED_POINTS and STRUCTURED_GRID hold vector fields"
                                                : "only STRUCTURED_POINTS holds scalar volumes");
      }
    } else if (word == "POINTS" && curvilinear) {
      if (!haveDims) fail(path, "POINTS", "before DIMENSIONS");
      const double n = number("POINTS");
      if (n != double(grid.sampleCount())) {
        fail(path, "POINTS", printNumber(n) + " points for DIMENSIONS of " + std::to_string(grid.sampleCount()));
      }
      VoxelType type;
      try {
        type = parseVoxelType(token("POINTS"));
      } catch (const InvalidArgument& e) {
        fail(path, "POINTS", e.what());
      }
      std::string rest;
      std::getline(in, rest);
      nodes = readValues(3 * grid.sampleCount(), type, "POINTS");
    } else if (word == "DIMENSIONS") {
      for (int a = 0; a < 3; ++a) {
        const double d = number("DIMENSIONS");
        if (!(d >= 2 && d <= (1 << 20)) || d != std::floor(d)) fail(path, "DIMENSIONS", "each must be an integer between 2 and 2^20");
        grid.size[a] = int(d);
      }
      haveDims = true;
    } else if (word == "SPACING" || word == "ASPECT_RATIO") {
      for (int a = 0; a < 3; ++a) grid.spacing[a] = number("SPACING");
    } else if (word == "ORIGIN") {
      for (int a = 0; a < 3; ++a) grid.origin[a] = number("ORIGIN");
    } else if (word == "POINT_DATA") {
      const double n = number("POINT_DATA");
      if (!(n >= 1 && n <= 1e15) || n != std::floor(n)) fail(path, "POINT_DATA", printNumber(n) + " is not a point count");
      points = std::size_t(n);
      if (!haveDims) fail(path, "POINT_DATA", "before DIMENSIONS");
      try {
        grid.validate("DIMENSIONS/SPACING");
      } catch (const InvalidArgument& e) {
        fail(path, "", e.what());
      }
      if (points != grid.sampleCount()) {
        fail(path, "POINT_DATA", std::to_string(points) + " points for DIMENSIONS of " + std::to_string(grid.sampleCount()));
      }
    } else if (word == "SCALARS" || word == "VECTORS" || word == "NORMALS") {
      if (!points) fail(path, word, "before POINT_DATA");
      const std::string name = token(word.c_str());
      VoxelType type;
      try {
        type = parseVoxelType(token(word.c_str()));
      } catch (const InvalidArgument& e) {
        fail(path, word + " " + name, e.what());
      }
      std::size_t comps = word == "SCALARS" ? 1 : 3;
      std::string rest;
      std::getline(in, rest);
      if (word == "SCALARS" && !trim(rest).empty()) {
        const double n = parseNumber(path, "SCALARS " + name + " components", trim(rest));
        if (!(n >= 1 && n <= 4) || n != std::floor(n)) fail(path, "SCALARS " + name, "components must be 1 to 4");
        comps = std::size_t(n);
      }
      if (word == "SCALARS") {
        std::string lut = token("LOOKUP_TABLE");
        if (lut != "LOOKUP_TABLE") fail(path, "SCALARS " + name, "expected LOOKUP_TABLE, got '" + lut + "'");
        token("LOOKUP_TABLE");
        std::getline(in, rest);  // to the end of the line: binary data starts after it
      }
      const bool wanted = word == kind && (field.empty() || field == name);
      if (!wanted) {
        skipData(points * comps, type);
        continue;
      }
      const std::size_t need = kind == "SCALARS" ? 1 : 3;
      if (comps != need) {
        fail(path, word + " " + name, "has " + std::to_string(comps) + " components; need " + std::to_string(need));
      }
      if (curvilinear && nodes.empty()) fail(path, word + " " + name, "before POINTS");
      return VtkArray{grid, readValues(points * comps, type, word + " " + name), name, std::move(nodes), type};
    } else if (word == "LOOKUP_TABLE" || word == "FIELD" || word == "CELL_DATA" || word == "COLOR_SCALARS") {
      fail(path, word, "not supported before the wanted " + lower(kind));
    }
  }
  const std::string what = kind == "SCALARS" ? "scalar" : "vector";
  fail(path, kind, field.empty() ? "no " + what + " point data" : "no " + what + " array named '" + field + "'");
}

}  // namespace detail

std::shared_ptr<SampledScalVolData> readVtkScalars(const fs::path& path, const std::string& field) {
  detail::VtkArray a = detail::readVtkArray(path, "SCALARS", field);
  return makeVolume(path, a.grid, narrowedTo(std::move(a.values), a.type));
}

namespace {
// The extension that names a volume's format, lower case, a trailing .gz left out.
std::string volumeExtension(const fs::path& path) {
  std::string name = lower(path.filename().string());
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
  return lower(fs::path(name).extension().string());
}
}  // namespace

std::shared_ptr<SampledScalVolData> readVolume(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return readDicomSeries(path);
  const std::string ext = volumeExtension(path);
  if (ext == ".nrrd" || ext == ".nhdr") return readNrrd(path);
  if (ext == ".nii" || ext == ".hdr" || ext == ".img") return readNifti(path);
  if (ext == ".mha" || ext == ".mhd") return readMetaImage(path);
  if (ext == ".vtk") return readVtkScalars(path);
  if (ext == ".vti") return readVtiScalars(path);
  if (ext == ".vdb") fail(path, "", "an OpenVDB grid stays sparse: read it with readScalarField or readVdb");
  fail(path, "", "unknown volume format '" + ext +
                     "' (use .nrrd, .nhdr, .nii, .nii.gz, .hdr/.img, .mha, .mhd, .vtk, .vti or .vdb; raw files need an explicit format)");
}

std::shared_ptr<ScalVolData> readScalarField(const fs::path& path, const VolumeSelection& which) {
  const std::string ext = volumeExtension(path);
  const bool nifti = ext == ".nii" || ext == ".hdr" || ext == ".img";
  if (!which.grid.empty() && ext != ".vdb") fail(path, "grid", "names a grid of an OpenVDB (.vdb) file");
  if (which.frame >= 0 && !nifti) fail(path, "frame", "picks a volume of a NIfTI time series");
  if (ext == ".vdb") return readVdb(path, which.grid);
  if (nifti) return readNifti(path, which.frame);
  return readVolume(path);
}

void writeVolume(const SampledScalVolData& volume, const fs::path& path) {
  const std::string ext = volumeExtension(path);
  if (ext == ".nrrd") return writeNrrd(volume, path);
  if (ext == ".nii") return writeNifti(volume, path);
  if (ext == ".mha") return writeMetaImage(volume, path, true);
  if (ext == ".vti") return writeVti(volume, path);
  if (ext == ".vdb") return writeVdb(volume, path);
  throw InvalidArgument("writeVolume: '" + path.string() + "': unknown format '" + ext +
                        "' (use .nrrd, .nii, .nii.gz, .mha, .vti or .vdb)");
}

void writeNrrd(const SampledScalVolData& volume, const fs::path& path) {
  detail::writeAtomically(path, "'" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    const Grid& g = volume.grid();
    out.precision(17);
    const SampleView samples = volume.samples();
    const VoxelType type = samples.type();
    out << "NRRD0004\n# written by smurf\ntype: " << (type == VoxelType::Float32 ? "float" : voxelTypeName(type))
        << "\ndimension: 3\nsizes: " << g.size[0] << ' '
        << g.size[1] << ' ' << g.size[2] << "\nspace dimension: 3\nspace directions:";
    for (int a = 0; a < 3; ++a) {  // each index axis's world step
      const Vec3 step = g.axisAligned() ? Vec3(a == 0, a == 1, a == 2) * g.spacing[a] : g.direction[a] * g.spacing[a];
      out << " (" << step.x << ',' << step.y << ',' << step.z << ')';
    }
    out << "\nspace origin: (" << g.origin.x << ',' << g.origin.y << ',' << g.origin.z
        << ")\nendian: little\nencoding: raw\n\n";
    static_assert(std::endian::native == std::endian::little, "writeNrrd assumes a little-endian host");
    out.write(static_cast<const char*>(samples.data()), std::streamsize(samples.bytes()));
    out.close();
    return bool(out);
  });
}

}  // namespace smurf
