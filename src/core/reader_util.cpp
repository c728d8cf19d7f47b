// What every file reader needs (see reader_util.h), and the scalar types of scalar_types.h.

#include "reader_util.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <sstream>
#include <type_traits>

#include "large_arrays.h"
#include "smurf/core/error.h"

namespace smurf {
using detail::lower;
using detail::trim;

std::size_t voxelBytes(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: case VoxelType::Int8: return 1;
    case VoxelType::Int16: case VoxelType::UInt16: return 2;
    case VoxelType::Int32: case VoxelType::UInt32: case VoxelType::Float32: return 4;
    case VoxelType::Int64: case VoxelType::UInt64: case VoxelType::Float64: return 8;
  }
  return 1;
}

VoxelType parseVoxelType(const std::string& name) {
  const std::string n = lower(trim(name));
  if (n == "uint8" || n == "uchar" || n == "unsigned char" || n == "uint8_t" || n == "unsigned_char") return VoxelType::UInt8;
  if (n == "int8" || n == "signed char" || n == "int8_t" || n == "char") return VoxelType::Int8;
  if (n == "int16" || n == "short" || n == "short int" || n == "signed short" || n == "signed short int" || n == "int16_t") return VoxelType::Int16;
  if (n == "uint16" || n == "ushort" || n == "unsigned short" || n == "unsigned short int" || n == "uint16_t" || n == "unsigned_short") return VoxelType::UInt16;
  if (n == "int32" || n == "int" || n == "signed int" || n == "int32_t") return VoxelType::Int32;
  if (n == "uint32" || n == "uint" || n == "unsigned int" || n == "uint32_t" || n == "unsigned_int") return VoxelType::UInt32;
  if (n == "int64" || n == "long long" || n == "long long int" || n == "signed long long" || n == "signed long long int" || n == "longlong" || n == "int64_t") return VoxelType::Int64;
  if (n == "uint64" || n == "unsigned long long" || n == "unsigned long long int" || n == "ulonglong" || n == "uint64_t") return VoxelType::UInt64;
  if (n == "float32" || n == "float") return VoxelType::Float32;
  if (n == "float64" || n == "double") return VoxelType::Float64;
  throw InvalidArgument("unknown voxel type '" + name +
                        "'; use uint8, int8, int16, uint16, int32, uint32, int64, uint64, float32 or float64");
}

const char* voxelTypeName(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return "uint8";
    case VoxelType::Int8: return "int8";
    case VoxelType::Int16: return "int16";
    case VoxelType::UInt16: return "uint16";
    case VoxelType::Int32: return "int32";
    case VoxelType::UInt32: return "uint32";
    case VoxelType::Int64: return "int64";
    case VoxelType::UInt64: return "uint64";
    case VoxelType::Float32: return "float32";
    case VoxelType::Float64: return "float64";
  }
  return "?";
}

namespace detail {
namespace fs = std::filesystem;

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Header text as it may appear in a message: bytes that are not printable ASCII as \xNN,
// and no more than 400 characters of it (a binary file is not echoed to the terminal).
std::string printable(const std::string& text) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= 400) return out + "...";
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

[[noreturn]] void fail(const fs::path& path, const std::string& field, const std::string& problem) {
  throw FileError("'" + path.string() + "': " + (field.empty() ? "" : printable(field) + ": ") + printable(problem));
}

// A decimal number as the formats write them: [+-]digits[.digits][(e|E)[+-]digits]. Nothing
// else (strtod also takes hexadecimal, "inf", "nan" and leading blanks).
bool decimal(const std::string& t) {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
    return i - from;
  };
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == t.size();
}

// A number in a message, as %g prints it (std::to_string of 1e63 is 64 digits long).
std::string printNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

// A decimal number (see decimal()), or a FileError naming the field.
double parseNumber(const fs::path& path, const std::string& field, const std::string& t) {
  if (!decimal(t)) fail(path, field, "'" + t + "' is not a number");
  return std::strtod(t.c_str(), nullptr);
}

std::uintmax_t fileSize(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) fail(path, "", "cannot open: " + ec.message());
  return size;
}

// Bytes [offset, offset + count) of a file, after checking the file holds them.
namespace {
// The file opened at `offset`, after checking that it holds `count` bytes from there.
std::ifstream openHolding(const fs::path& path, std::uintmax_t offset, std::size_t count) {
  const auto size = fileSize(path);
  if (offset > size || size - offset < count) {
    fail(path, "data", "the file has " + std::to_string(size) + " bytes, but the header needs " +
                           std::to_string(offset) + " + " + std::to_string(count) +
                           " (truncated file?)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "", "cannot open for reading");
  in.seekg(std::streamoff(offset));
  return in;
}
}  // namespace

std::vector<unsigned char> readBytes(const fs::path& path, std::uintmax_t offset, std::size_t count) {
  std::ifstream in = openHolding(path, offset, count);
  std::vector<unsigned char> bytes;
  reserveLarge(bytes, count);  // a volume's bytes: fresh huge pages fault in tens of times faster
  bytes.resize(count);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(count));
  if (!in) fail(path, "data", "read error");
  return bytes;
}

std::string readText(const fs::path& path, std::size_t limit) {
  const auto size = fileSize(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "", "cannot open for reading");
  std::string s(std::min<std::uintmax_t>(size, limit), '\0');
  in.read(s.data(), std::streamsize(s.size()));
  if (in.gcount() != std::streamsize(s.size())) fail(path, "", "read error (the file changed while it was read?)");
  return s;
}

namespace {

// n samples of type S at p (byte-swapped when `swap`) into out as T: one tight loop per type.
template <class S, class T>
void convertSamples(const unsigned char* p, std::size_t n, bool swap, T* out) {
  using Bits = std::conditional_t<sizeof(S) == 1, std::uint8_t,
               std::conditional_t<sizeof(S) == 2, std::uint16_t, std::conditional_t<sizeof(S) == 4, std::uint32_t, std::uint64_t>>>;
  for (std::size_t i = 0; i < n; ++i) {
    Bits b;
    std::memcpy(&b, p + i * sizeof(S), sizeof(S));
    if constexpr (sizeof(S) == 2) {
      if (swap) b = __builtin_bswap16(b);
    } else if constexpr (sizeof(S) == 4) {
      if (swap) b = __builtin_bswap32(b);
    } else if constexpr (sizeof(S) == 8) {
      if (swap) b = __builtin_bswap64(b);
    }
    S v;
    std::memcpy(&v, &b, sizeof(S));
    out[i] = T(v);
  }
}

}  // namespace

std::size_t firstNonFinite(const float* samples, std::size_t n) {
  constexpr std::size_t kBlock = 4096;
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t e = std::min(n, b + kBlock);
    std::uint32_t bad = 0;
    for (std::size_t i = b; i < e; ++i) {
      std::uint32_t u;
      std::memcpy(&u, samples + i, 4);
      bad |= std::uint32_t((u & 0x7f800000u) == 0x7f800000u);  // all exponent bits: inf or NaN
    }
    if (bad) {
      for (std::size_t i = b; i < e; ++i) {
        if (!std::isfinite(samples[i])) return i;
      }
    }
  }
  return n;
}

// `count` voxels of type t and byte order e from p into out[0, count), as T.
template <class T>
void convertInto(const unsigned char* p, std::size_t count, VoxelType t, Endian e, T* out) {
  const bool swap = (e == Endian::Big) != (std::endian::native == std::endian::big);
  switch (t) {
    case VoxelType::UInt8: convertSamples<std::uint8_t>(p, count, swap, out); break;
    case VoxelType::Int8: convertSamples<std::int8_t>(p, count, swap, out); break;
    case VoxelType::Int16: convertSamples<std::int16_t>(p, count, swap, out); break;
    case VoxelType::UInt16: convertSamples<std::uint16_t>(p, count, swap, out); break;
    case VoxelType::Int32: convertSamples<std::int32_t>(p, count, swap, out); break;
    case VoxelType::UInt32: convertSamples<std::uint32_t>(p, count, swap, out); break;
    case VoxelType::Int64: convertSamples<std::int64_t>(p, count, swap, out); break;
    case VoxelType::UInt64: convertSamples<std::uint64_t>(p, count, swap, out); break;
    case VoxelType::Float32: convertSamples<float>(p, count, swap, out); break;
    case VoxelType::Float64: convertSamples<double>(p, count, swap, out); break;
  }
}

template <class T>
void appendConverted(const unsigned char* p, std::size_t count, VoxelType t, Endian e, std::vector<T>& out) {
  constexpr std::size_t kStage = 2048;  // samples converted at a time (16 KiB of doubles at most)
  T stage[kStage];
  const std::size_t n = voxelBytes(t);
  for (std::size_t done = 0; done < count; done += kStage) {
    const std::size_t m = std::min(kStage, count - done);
    convertInto(p + done * n, m, t, e, stage);
    out.insert(out.end(), stage, stage + m);
  }
}

template <class T>
std::vector<T> convertTo(const unsigned char* p, std::size_t count, VoxelType t, Endian e) {
  std::vector<T> out;
  reserveLarge(out, count);
  appendConverted(p, count, t, e, out);
  return out;
}

template <class T>
void readInto(const fs::path& path, std::uintmax_t offset, std::size_t count, VoxelType t, Endian e,
              std::vector<T>& out) {
  const std::size_t n = voxelBytes(t);
  std::ifstream in = openHolding(path, offset, count * n);
  // Small enough to come from the heap and stay in cache (a buffer of megabytes would be fresh
  // pages each time, cleared by the kernel and again by the vector).
  constexpr std::size_t kChunk = std::size_t(1) << 16;  // bytes read at a time
  const std::size_t perChunk = kChunk / n;
  std::vector<unsigned char> buffer(perChunk * n);
  for (std::size_t done = 0; done < count; done += perChunk) {
    const std::size_t m = std::min(perChunk, count - done);
    in.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(m * n));
    if (!in) fail(path, "data", "read error");
    appendConverted(buffer.data(), m, t, e, out);
  }
}

#define SMURF_SAMPLE_TYPE(T)                                                                                 \
  template void appendConverted<T>(const unsigned char*, std::size_t, VoxelType, Endian, std::vector<T>&); \
  template void readInto<T>(const fs::path&, std::uintmax_t, std::size_t, VoxelType, Endian, std::vector<T>&);
SMURF_SAMPLE_TYPE(float)
SMURF_SAMPLE_TYPE(std::uint8_t)
SMURF_SAMPLE_TYPE(std::int8_t)
SMURF_SAMPLE_TYPE(std::uint16_t)
SMURF_SAMPLE_TYPE(std::int16_t)
#undef SMURF_SAMPLE_TYPE
template void appendConverted<double>(const unsigned char*, std::size_t, VoxelType, Endian, std::vector<double>&);
template std::vector<float> convertTo<float>(const unsigned char*, std::size_t, VoxelType, Endian);
template std::vector<double> convertTo<double>(const unsigned char*, std::size_t, VoxelType, Endian);
template std::vector<std::uint8_t> convertTo<std::uint8_t>(const unsigned char*, std::size_t, VoxelType, Endian);
template std::vector<std::int8_t> convertTo<std::int8_t>(const unsigned char*, std::size_t, VoxelType, Endian);
template std::vector<std::uint16_t> convertTo<std::uint16_t>(const unsigned char*, std::size_t, VoxelType, Endian);
template std::vector<std::int16_t> convertTo<std::int16_t>(const unsigned char*, std::size_t, VoxelType, Endian);

std::vector<double> numbers(const fs::path& path, const std::string& field, const std::string& text,
                            std::size_t want) {
  std::istringstream s(text);
  std::vector<double> v;
  std::string tok;
  while (s >> tok) v.push_back(parseNumber(path, field, tok));
  if (v.size() != want) {
    fail(path, field, "expected " + std::to_string(want) + " numbers, got " + std::to_string(v.size()));
  }
  return v;
}

long long integer(const fs::path& path, const std::string& field, double value, long long lo, long long hi) {
  if (!(value >= double(lo) && value <= double(hi)) || value != std::floor(value)) {
    fail(path, field, printNumber(value) + " is not an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  }
  return static_cast<long long>(value);
}

namespace {
constexpr std::size_t kInflateChunk = std::size_t(1) << 22;  // output grows by at most 4 MiB a step
constexpr std::size_t kInflateFeed = std::size_t(1) << 30;   // zlib counts input in 32 bits
}  // namespace

Inflater::Inflater(const fs::path& path, const unsigned char* data, std::size_t size, bool raw)
    : path_(path), zs_(std::make_unique<z_stream>()), data_(data), size_(size) {
  *zs_ = z_stream{};
  if (inflateInit2(zs_.get(), raw ? -15 : 15 + 32) != Z_OK) fail(path, "data", "zlib initialisation failed");
}

Inflater::~Inflater() { inflateEnd(zs_.get()); }

std::size_t Inflater::inflateInto(unsigned char* out, std::size_t n) {
  z_stream& zs = *zs_;
  zs.next_out = out;
  zs.avail_out = uInt(n);
  const std::size_t fed = std::size_t(zs.next_in ? zs.next_in - data_ : 0);
  if (zs.avail_in == 0 && fed < size_) {
    zs.next_in = const_cast<unsigned char*>(data_ + fed);
    zs.avail_in = uInt(std::min(kInflateFeed, size_ - fed));
  }
  const int rc = inflate(&zs, Z_NO_FLUSH);
  const std::size_t got = n - zs.avail_out;
  produced_ += got;
  const std::size_t left = zs.next_in ? size_ - std::size_t(zs.next_in - data_) : size_;
  if (rc == Z_STREAM_END) {
    // Another gzip member may follow (concatenated .gz files, as parallel gzip writes them).
    const unsigned char* next = zs.next_in;
    if (!(left >= 2 && next[0] == 0x1f && next[1] == 0x8b && inflateReset(&zs) == Z_OK)) ended_ = true;
  } else if (rc == Z_BUF_ERROR && left == 0) {
    ended_ = true;  // the input ends inside the stream
  } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
    fail(path_, "data", "corrupt compressed data after " + std::to_string(produced_) + " bytes (zlib: " +
                            (zs.msg ? std::string(zs.msg) : "error " + std::to_string(rc)) + ")");
  }
  return got;
}

std::vector<unsigned char> Inflater::read(std::size_t count) {
  std::vector<unsigned char> out;
  while (out.size() < count) {
    if (ended_) {
      fail(path_, "data", "the compressed data ends after " + std::to_string(produced_) + " bytes; the header needs " +
                              std::to_string(produced_ + count - out.size()) + " (truncated or corrupt)");
    }
    const std::size_t old = out.size();
    const std::size_t grow = std::min(kInflateChunk, count - old);
    try {
      out.resize(old + grow);
    } catch (const std::bad_alloc&) {
      fail(path_, "data", "out of memory after inflating " + std::to_string(produced_) + " of the " +
                              std::to_string(produced_ + count - old) + " bytes the sizes claim");
    }
    out.resize(old + inflateInto(out.data() + old, grow));
  }
  return out;
}

void Inflater::expectEnd() {
  unsigned char extra;
  while (!ended_) {
    if (inflateInto(&extra, 1) != 0) {
      fail(path_, "data", "the compressed data holds more than the " + std::to_string(produced_ - 1) +
                              " bytes the sizes say");
    }
  }
}

std::vector<unsigned char> Inflater::readToEnd(std::size_t limit) {
  std::vector<unsigned char> out;
  while (!ended_) {
    const std::size_t old = out.size();
    if (old >= limit) {
      unsigned char extra;
      if (inflateInto(&extra, 1) == 0) continue;
      fail(path_, "data", "the compressed data inflates to more than " + std::to_string(limit) + " bytes");
    }
    try {
      out.resize(old + std::min(kInflateChunk, limit - old));
    } catch (const std::bad_alloc&) {
      fail(path_, "data", "out of memory after inflating " + std::to_string(produced_) + " bytes");
    }
    out.resize(old + inflateInto(out.data() + old, out.size() - old));
  }
  return out;
}

std::vector<unsigned char> gunzip(const fs::path& path, const std::vector<unsigned char>& in, std::size_t expected) {
  Inflater inflater(path, in.data(), in.size());
  auto out = inflater.read(expected);
  inflater.expectEnd();
  return out;
}

}  // namespace detail
}  // namespace smurf
