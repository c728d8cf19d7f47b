// NIfTI-1 and NIfTI-2 images (see readers.h). The header layouts are those of the NIfTI-1
// and NIfTI-2 standards (nifti1.h, nifti2.h): 348 bytes of 32-bit fields, or 540 of 64-bit
// ones; the first field, sizeof_hdr, tells the version and the byte order.

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

#include "../core/atomic_write.h"
#include "grid_util.h"
#include "smurf/core/error.h"
#include "smurf/volume/readers.h"

namespace smurf {
namespace fs = std::filesystem;
using namespace detail;

namespace {

constexpr std::size_t kNifti1Bytes = 348, kNifti2Bytes = 540;

// The fields of either version, widened to the NIfTI-2 types.
struct NiftiHeader {
  int version = 1;
  std::size_t bytes = kNifti1Bytes;
  Endian endian = Endian::Little;
  bool singleFile = true;  // magic n+1 / n+2 (data in the same file) or ni1 / ni2 (a pair)
  double dim[8] = {};
  int datatype = 0, bitpix = 0;
  double pixdim[8] = {};
  double voxOffset = 0.0;
  double sclSlope = 0.0, sclInter = 0.0;
  int qformCode = 0, sformCode = 0;
  double quatern[3] = {}, qoffset[3] = {};
  double srow[3][4] = {};
};

// A field of type T at `offset`, in the header's byte order.
template <class T>
T field(const unsigned char* header, std::size_t offset, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, header + offset, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// The header's version and byte order from sizeof_hdr; FileError when it is neither.
std::pair<int, bool> versionOf(const fs::path& path, const unsigned char* p, std::size_t size) {
  if (size < 4) fail(path, "sizeof_hdr", "the file is too short for a NIfTI header");
  const auto native = field<std::int32_t>(p, 0, false), swapped = field<std::int32_t>(p, 0, true);
  if (native == 348) return {1, false};
  if (swapped == 348) return {1, true};
  if (native == 540) return {2, false};
  if (swapped == 540) return {2, true};
  fail(path, "sizeof_hdr", std::to_string(native) + " (not a NIfTI file: NIfTI-1 has 348, NIfTI-2 540)");
}

VoxelType voxelTypeOf(const fs::path& path, int datatype) {
  switch (datatype) {
    case 2: return VoxelType::UInt8;
    case 4: return VoxelType::Int16;
    case 8: return VoxelType::Int32;
    case 16: return VoxelType::Float32;
    case 64: return VoxelType::Float64;
    case 256: return VoxelType::Int8;
    case 512: return VoxelType::UInt16;
    case 768: return VoxelType::UInt32;
    case 1024: return VoxelType::Int64;
    case 1280: return VoxelType::UInt64;
    default: break;
  }
  const char* name = datatype == 32 ? "complex64" : datatype == 128 ? "rgb24" : datatype == 1536 ? "float128"
                   : datatype == 1792 ? "complex128" : datatype == 2048 ? "complex256" : datatype == 2304 ? "rgba32"
                   : "unknown";
  fail(path, "datatype", std::to_string(datatype) + " (" + name +
                             ") is not a scalar type smurf reads (integers of 8 to 64 bits, float32, float64)");
}

NiftiHeader parseHeader(const fs::path& path, const unsigned char* p, std::size_t size) {
  NiftiHeader h;
  bool swap;
  std::tie(h.version, swap) = versionOf(path, p, size);
  h.bytes = h.version == 1 ? kNifti1Bytes : kNifti2Bytes;
  if (size < h.bytes) {
    fail(path, "header", "the file ends after " + std::to_string(size) + " of the header's " + std::to_string(h.bytes) +
                             " bytes");
  }
  h.endian = (std::endian::native == std::endian::little) != swap ? Endian::Little : Endian::Big;
  if (h.version == 1) {
    const char* magic = reinterpret_cast<const char*>(p + 344);
    if (std::memcmp(magic, "n+1\0", 4) == 0) h.singleFile = true;
    else if (std::memcmp(magic, "ni1\0", 4) == 0) h.singleFile = false;
    else fail(path, "magic", "'" + std::string(magic, 4) + "' is neither 'n+1' nor 'ni1' (an Analyze 7.5 header?)");
    for (int i = 0; i < 8; ++i) h.dim[i] = field<std::int16_t>(p, 40 + 2 * i, swap);
    h.datatype = field<std::int16_t>(p, 70, swap);
    h.bitpix = field<std::int16_t>(p, 72, swap);
    for (int i = 0; i < 8; ++i) h.pixdim[i] = field<float>(p, 76 + 4 * i, swap);
    h.voxOffset = field<float>(p, 108, swap);
    h.sclSlope = field<float>(p, 112, swap);
    h.sclInter = field<float>(p, 116, swap);
    h.qformCode = field<std::int16_t>(p, 252, swap);
    h.sformCode = field<std::int16_t>(p, 254, swap);
    for (int i = 0; i < 3; ++i) h.quatern[i] = field<float>(p, 256 + 4 * i, swap);
    for (int i = 0; i < 3; ++i) h.qoffset[i] = field<float>(p, 268 + 4 * i, swap);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) h.srow[r][c] = field<float>(p, 280 + 16 * r + 4 * c, swap);
    }
  } else {
    const char* magic = reinterpret_cast<const char*>(p + 4);
    if (std::memcmp(magic, "n+2\0", 4) == 0) h.singleFile = true;
    else if (std::memcmp(magic, "ni2\0", 4) == 0) h.singleFile = false;
    else fail(path, "magic", "'" + std::string(magic, 4) + "' is neither 'n+2' nor 'ni2'");
    if (std::memcmp(magic + 4, "\r\n\032\n", 4) != 0) {
      fail(path, "magic", "its last four bytes are not \\r\\n\\032\\n (the file was altered by a text-mode transfer?)");
    }
    h.datatype = field<std::int16_t>(p, 12, swap);
    h.bitpix = field<std::int16_t>(p, 14, swap);
    for (int i = 0; i < 8; ++i) h.dim[i] = double(field<std::int64_t>(p, 16 + 8 * i, swap));
    for (int i = 0; i < 8; ++i) h.pixdim[i] = field<double>(p, 104 + 8 * i, swap);
    h.voxOffset = double(field<std::int64_t>(p, 168, swap));
    h.sclSlope = field<double>(p, 176, swap);
    h.sclInter = field<double>(p, 184, swap);
    h.qformCode = field<std::int32_t>(p, 344, swap);
    h.sformCode = field<std::int32_t>(p, 348, swap);
    for (int i = 0; i < 3; ++i) h.quatern[i] = field<double>(p, 352 + 8 * i, swap);
    for (int i = 0; i < 3; ++i) h.qoffset[i] = field<double>(p, 376 + 8 * i, swap);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) h.srow[r][c] = field<double>(p, 400 + 32 * r + 8 * c, swap);
    }
  }
  return h;
}

// The number of 3D volumes in the image: dim[4] of a time series (dim[5..7] must be 1: vector
// and higher-dimensional images are not read).
long long volumesOf(const fs::path& path, const NiftiHeader& h) {
  const long long rank = integer(path, "dim[0]", h.dim[0], 1, 7);
  if (rank < 3) fail(path, "dim[0]", "a " + std::to_string(rank) + "D image; smurf reads 3D volumes");
  for (int i = 5; i <= rank; ++i) {
    if (h.dim[i] != 1) {
      fail(path, "dim[" + std::to_string(i) + "]", printNumber(h.dim[i]) + " (a vector or higher-dimensional image); "
                                                   "smurf reads 3D volumes and 4D time series of them");
    }
  }
  return rank >= 4 ? integer(path, "dim[4]", h.dim[4], 1, 1ll << 20) : 1;
}

// The grid (sizes and index-to-world map) the header describes.
Grid gridOf(const fs::path& path, const NiftiHeader& h) {
  Grid grid;
  for (int a = 0; a < 3; ++a) {
    grid.size[a] = int(integer(path, "dim[" + std::to_string(a + 1) + "]", h.dim[a + 1], 2, 1 << 20));
  }
  auto positivePixdim = [&](const char* method) {
    for (int a = 0; a < 3; ++a) {
      if (!(h.pixdim[a + 1] > 0.0) || !std::isfinite(h.pixdim[a + 1])) {
        fail(path, "pixdim[" + std::to_string(a + 1) + "]",
             printNumber(h.pixdim[a + 1]) + " (must be positive and finite for the " + method + ")");
      }
    }
  };
  if (h.sformCode > 0) {
    Vec3 steps[3];
    for (int a = 0; a < 3; ++a) steps[a] = Vec3(h.srow[0][a], h.srow[1][a], h.srow[2][a]);
    setAxisSteps(grid, steps, path, "srow_x/y/z");
    grid.origin = Vec3(h.srow[0][3], h.srow[1][3], h.srow[2][3]);
  } else if (h.qformCode > 0) {
    positivePixdim("qform");
    double b = h.quatern[0], c = h.quatern[1], d = h.quatern[2];
    double a2 = 1.0 - (b * b + c * c + d * d);
    if (!std::isfinite(a2)) fail(path, "quatern_b/c/d", "not finite");
    if (a2 < 1e-7) {  // a 180-degree rotation: (b, c, d) is a unit vector, written in float
      const double n = std::sqrt(b * b + c * c + d * d);
      b /= n, c /= n, d /= n;
      a2 = 0.0;
    }
    const double a = std::sqrt(a2);
    const glm::dmat3 rotation(a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c),   // column 0
                              2 * (b * c - a * d), a * a + c * c - b * b - d * d, 2 * (c * d + a * b),   // column 1
                              2 * (b * d + a * c), 2 * (c * d - a * b), a * a + d * d - c * c - b * b);  // column 2
    const double qfac = h.pixdim[0] < 0.0 ? -1.0 : 1.0;  // 0 counts as 1, as the standard says
    const Vec3 steps[3] = {rotation[0] * h.pixdim[1], rotation[1] * h.pixdim[2], rotation[2] * (qfac * h.pixdim[3])};
    setAxisSteps(grid, steps, path, "qform");
    grid.origin = Vec3(h.qoffset[0], h.qoffset[1], h.qoffset[2]);
  } else {
    positivePixdim("scaling without qform or sform");
    grid.spacing = Vec3(h.pixdim[1], h.pixdim[2], h.pixdim[3]);
  }
  try {
    grid.validate("grid");
  } catch (const InvalidArgument& e) {
    // The sizes are checked first (a count beyond 2^34 samples): the dims are to blame then.
    const bool tooMany = double(grid.size[0]) * grid.size[1] * grid.size[2] > double(1ull << 34);
    fail(path, tooMany ? "dim[1..3]" : h.sformCode > 0 ? "srow_x/y/z" : h.qformCode > 0 ? "qform" : "pixdim", e.what());
  }
  return grid;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool gzipped(const fs::path& path) { return endsWith(lower(path.filename().string()), ".gz"); }

// One of a .hdr / .img pair beside `path`: the same stem with `ext`, or `ext`.gz.
fs::path partner(const fs::path& path, const std::string& ext) {
  std::string name = path.filename().string();
  if (gzipped(path)) name.resize(name.size() - 3);
  fs::path p = path.parent_path() / (name.substr(0, name.size() - 4) + ext);
  std::error_code ec;
  if (!fs::exists(p, ec) && fs::exists(p.string() + ".gz", ec)) p += ".gz";
  return p;
}

}  // namespace

std::shared_ptr<SampledScalVolData> readNifti(const fs::path& path, int volume) {
  const std::string name = lower(path.filename().string());
  const std::string base = gzipped(path) ? name.substr(0, name.size() - 3) : name;
  const bool pair = endsWith(base, ".hdr") || endsWith(base, ".img");
  const fs::path headerPath = pair ? partner(path, ".hdr") : path;
  const fs::path dataPath = pair ? partner(path, ".img") : path;

  // The header, and for a compressed single file everything after it from the same stream.
  std::vector<unsigned char> fileBytes, header;
  std::unique_ptr<Inflater> inflater;
  if (gzipped(headerPath)) {
    fileBytes = readBytes(headerPath, 0, std::size_t(fileSize(headerPath)));
    inflater = std::make_unique<Inflater>(headerPath, fileBytes.data(), fileBytes.size());
    header = inflater->read(kNifti1Bytes);
    if (versionOf(headerPath, header.data(), header.size()).first == 2) {
      const auto rest = inflater->read(kNifti2Bytes - kNifti1Bytes);
      header.insert(header.end(), rest.begin(), rest.end());
    }
  } else {
    const std::string text = readText(headerPath, kNifti2Bytes);
    header.assign(text.begin(), text.end());
  }
  const NiftiHeader h = parseHeader(headerPath, header.data(), header.size());
  if (pair == h.singleFile) {
    fail(headerPath, "magic", pair ? "says the data follows the header in one file (n+1/n+2), but this is a .hdr/.img pair"
                                   : "says the data is in a separate .img file (ni1/ni2); open the .hdr or .img");
  }
  const Grid grid = gridOf(headerPath, h);
  const long long volumes = volumesOf(headerPath, h);
  if (volume < 0 && volumes > 1) {
    fail(headerPath, "dim[4]", std::to_string(volumes) + " volumes (a time series): pick one (readNifti's volume, the tool's "
                                                         "--frame, a scene's or read_volume's frame)");
  }
  if (volume >= volumes) {
    fail(headerPath, "dim[4]", "volume " + std::to_string(volume) + " asked for, but the series has " + std::to_string(volumes) +
                                   " (from 0)");
  }
  const std::size_t wanted = volume < 0 ? 0 : std::size_t(volume);
  const VoxelType type = voxelTypeOf(headerPath, h.datatype);
  if (std::size_t(h.bitpix) != 8 * voxelBytes(type)) {
    fail(headerPath, "bitpix", std::to_string(h.bitpix) + " does not match the datatype's " +
                                   std::to_string(8 * voxelBytes(type)) + " bits");
  }
  const std::size_t minOffset = pair ? 0 : h.bytes;
  const long long offset = integer(headerPath, "vox_offset", h.voxOffset, (long long)minOffset, 1ll << 40);
  const std::size_t bytes = dataBytes(headerPath, grid, type);
  if (double(bytes) * double(volumes) > double(1ull << 40)) fail(headerPath, "dim[4]", "the series holds more than 2^40 bytes");

  // Volume `wanted` of the series; the compressed stream inflated to its end (one volume at a
  // time, the others dropped), so that a cut or padded stream is still an error.
  auto pick = [&](Inflater& in) {
    std::vector<unsigned char> mine;
    for (long long v = 0; v < volumes; ++v) {
      auto part = in.read(bytes);
      if (std::size_t(v) == wanted) mine = std::move(part);
    }
    in.expectEnd();
    return mine;
  };
  std::vector<unsigned char> data;
  if (!pair && inflater) {
    inflater->read(std::size_t(offset) - h.bytes);  // extensions: not needed
    data = pick(*inflater);
  } else if (gzipped(dataPath)) {
    const auto compressed = readBytes(dataPath, 0, std::size_t(fileSize(dataPath)));
    Inflater image(dataPath, compressed.data(), compressed.size());
    image.read(std::size_t(offset));
    data = pick(image);
  } else {
    const std::uintmax_t all = std::uintmax_t(bytes) * std::uintmax_t(volumes);
    const auto size = fileSize(dataPath);
    if (size != std::uintmax_t(offset) + all) {
      fail(dataPath, "data", "the file has " + std::to_string(size) + " bytes, the header needs " + std::to_string(offset) +
                                 " + " + std::to_string(all) + " (vox_offset + the voxels)");
    }
    data = readBytes(dataPath, std::uintmax_t(offset) + wanted * bytes, bytes);
  }
  if (std::isinf(h.sclSlope) || (h.sclSlope != 0.0 && !std::isnan(h.sclSlope) && !std::isfinite(h.sclInter))) {
    fail(headerPath, "scl_slope/scl_inter", printNumber(h.sclSlope) + " / " + printNumber(h.sclInter) + " (not finite)");
  }
  if (h.sclSlope != 0.0 && !std::isnan(h.sclSlope) && !(h.sclSlope == 1.0 && h.sclInter == 0.0)) {
    // Scaled values are kept as float.
    std::vector<float> samples = convert(data.data(), grid.sampleCount(), type, h.endian);
    for (float& v : samples) v = float(h.sclSlope * double(v) + h.sclInter);
    return makeVolume(dataPath, grid, std::move(samples));
  }
  return makeVolume(dataPath, grid, storedSamples(data.data(), grid.sampleCount(), type, h.endian));
}

namespace {

// A rotation matrix as NIfTI's quaternion (b, c, d with a >= 0), by the largest of the four
// squared components (no cancellation).
std::array<double, 3> quaternionOf(const glm::dmat3& r) {
  const double t = r[0][0] + r[1][1] + r[2][2];
  double a, b, c, d;
  if (t > 0.0) {
    a = 0.5 * std::sqrt(1.0 + t);
    b = (r[1][2] - r[2][1]) / (4 * a), c = (r[2][0] - r[0][2]) / (4 * a), d = (r[0][1] - r[1][0]) / (4 * a);
  } else if (r[0][0] >= r[1][1] && r[0][0] >= r[2][2]) {
    b = 0.5 * std::sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]);
    a = (r[1][2] - r[2][1]) / (4 * b), c = (r[1][0] + r[0][1]) / (4 * b), d = (r[2][0] + r[0][2]) / (4 * b);
  } else if (r[1][1] >= r[2][2]) {
    c = 0.5 * std::sqrt(1.0 - r[0][0] + r[1][1] - r[2][2]);
    a = (r[2][0] - r[0][2]) / (4 * c), b = (r[1][0] + r[0][1]) / (4 * c), d = (r[2][1] + r[1][2]) / (4 * c);
  } else {
    d = 0.5 * std::sqrt(1.0 - r[0][0] - r[1][1] + r[2][2]);
    a = (r[0][1] - r[1][0]) / (4 * d), b = (r[2][0] + r[0][2]) / (4 * d), c = (r[2][1] + r[1][2]) / (4 * d);
  }
  if (a < 0.0) b = -b, c = -c, d = -d;
  return {b, c, d};
}

template <class T>
void put(std::vector<unsigned char>& h, std::size_t offset, T value) {
  static_assert(std::endian::native == std::endian::little, "writeNifti assumes a little-endian host");
  std::memcpy(h.data() + offset, &value, sizeof(T));
}

}  // namespace

void writeNifti(const SampledScalVolData& volume, const fs::path& path) {
  const Grid g = withUnitDirections(volume.grid());
  const SampleView samples = volume.samples();
  // The header, an empty extension flag, the voxels.
  std::vector<unsigned char> h(kNifti1Bytes + 4 + samples.bytes(), 0);
  if (g.size[0] > 32767 || g.size[1] > 32767 || g.size[2] > 32767) {
    throw InvalidArgument("writeNifti: '" + path.string() + "': NIfTI-1 sizes are at most 32767");
  }
  put<std::int32_t>(h, 0, 348);
  const std::int16_t dim[8] = {3, std::int16_t(g.size[0]), std::int16_t(g.size[1]), std::int16_t(g.size[2]), 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) put(h, 40 + 2 * i, dim[i]);
  std::int16_t datatype = 16;  // float32
  switch (samples.type()) {
    case VoxelType::UInt8: datatype = 2; break;
    case VoxelType::Int8: datatype = 256; break;
    case VoxelType::UInt16: datatype = 512; break;
    case VoxelType::Int16: datatype = 4; break;
    default: break;
  }
  put<std::int16_t>(h, 70, datatype);
  put<std::int16_t>(h, 72, std::int16_t(8 * voxelBytes(samples.type())));  // bitpix
  // Direction: a rotation (qfac 1) or a mirrored one (qfac -1, the k axis flipped) gets a
  // qform beside the sform.
  glm::dmat3 r = g.direction;
  double qfac = glm::determinant(r) < 0.0 ? -1.0 : 1.0;
  r[2] *= qfac;
  const glm::dmat3 e = glm::transpose(r) * r - glm::dmat3(1.0);
  double off = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) off = std::max(off, std::fabs(e[i][j]));
  }
  const bool rotation = off < 1e-6;
  put<float>(h, 76, float(qfac));
  for (int a = 0; a < 3; ++a) put<float>(h, 80 + 4 * a, float(g.spacing[a]));
  put<float>(h, 108, float(kNifti1Bytes + 4));  // vox_offset
  std::strncpy(reinterpret_cast<char*>(h.data() + 148), "written by smurf", 80);
  put<std::int16_t>(h, 252, rotation ? 1 : 0);  // qform_code: scanner
  put<std::int16_t>(h, 254, 1);                 // sform_code: scanner
  if (rotation) {
    const auto q = quaternionOf(r);
    for (int i = 0; i < 3; ++i) put<float>(h, 256 + 4 * i, float(q[i]));
    for (int i = 0; i < 3; ++i) put<float>(h, 268 + 4 * i, float(g.origin[i]));
  }
  for (int row = 0; row < 3; ++row) {
    for (int a = 0; a < 3; ++a) put<float>(h, 280 + 16 * row + 4 * a, float(g.direction[a][row] * g.spacing[a]));
    put<float>(h, 280 + 16 * row + 12, float(g.origin[row]));
  }
  std::memcpy(h.data() + 344, "n+1\0", 4);
  std::memcpy(h.data() + kNifti1Bytes + 4, samples.data(), samples.bytes());

  detail::writeAtomically(path, "'" + path.string() + "'", [&](const fs::path& tmp, std::string& error) {
    if (gzipped(path)) {
      gzFile out = gzopen(tmp.c_str(), "wb6");
      if (!out) {
        error = "cannot open for writing";
        return false;
      }
      std::size_t done = 0;
      while (done < h.size()) {
        const unsigned n = unsigned(std::min<std::size_t>(h.size() - done, 1u << 30));
        if (gzwrite(out, h.data() + done, n) != int(n)) break;
        done += n;
      }
      return gzclose(out) == Z_OK && done == h.size();
    }
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      error = "cannot open for writing";
      return false;
    }
    out.write(reinterpret_cast<const char*>(h.data()), std::streamsize(h.size()));
    out.close();
    return bool(out);
  });
}

}  // namespace smurf
