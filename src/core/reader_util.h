#pragma once
// What every file reader needs (internal): messages that name the file and the field,
// strict decimal numbers, bounded reads, conversion of binary numbers, and zlib/gzip
// inflation that grows only as data arrives.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "smurf/core/scalar_types.h"
#include "smurf/core/vec.h"

typedef struct z_stream_s z_stream;

namespace smurf::detail {

std::string lower(std::string s);
std::string trim(const std::string& s);
// Header text as it may appear in a message: bytes that are not printable ASCII as \xNN,
// and no more than 400 characters of it (a binary file is not echoed to the terminal).
std::string printable(const std::string& text);
// A FileError "'path': field: problem" (the field left out when empty).
[[noreturn]] void fail(const std::filesystem::path& path, const std::string& field, const std::string& problem);

// A decimal number as the formats write them: [+-]digits[.digits][(e|E)[+-]digits]. Nothing
// else (strtod also takes hexadecimal, "inf", "nan" and leading blanks).
bool decimal(const std::string& t);
// A number in a message, as %g prints it.
std::string printNumber(double x);
// A decimal number, or a FileError naming the field.
double parseNumber(const std::filesystem::path& path, const std::string& field, const std::string& t);
// Exactly `want` decimal numbers separated by blanks, or a FileError naming the field.
std::vector<double> numbers(const std::filesystem::path& path, const std::string& field, const std::string& text,
                            std::size_t want);
// An integer in [lo, hi], or a FileError naming the field.
long long integer(const std::filesystem::path& path, const std::string& field, double value, long long lo, long long hi);

std::uintmax_t fileSize(const std::filesystem::path& path);
// Bytes [offset, offset + count) of a file, after checking the file holds them.
std::vector<unsigned char> readBytes(const std::filesystem::path& path, std::uintmax_t offset, std::size_t count);
// The first `limit` bytes of a file (all of a shorter one).
std::string readText(const std::filesystem::path& path, std::size_t limit);

// The index of the first sample that is NaN or infinite, or n: the exponent bits scanned block by
// block (a loop the compiler vectorises), the offending block then sample by sample.
std::size_t firstNonFinite(const float* samples, std::size_t n);
// `count` voxels of type t and byte order e from p, as T (float: integers up to 16 bits and
// float32 exactly, wider types rounded; double: all but 64-bit integers beyond 2^53 exactly).
// Instantiated for float, double and (for voxels of their own type) the 8- and 16-bit integers.
template <class T>
std::vector<T> convertTo(const unsigned char* p, std::size_t count, VoxelType t, Endian e);
inline std::vector<float> convert(const unsigned char* p, std::size_t count, VoxelType t, Endian e) {
  return convertTo<float>(p, count, t, e);
}
// `count` voxels of type t and byte order e from p appended to out, as T (exact where T holds
// every value of t). Written once each, a few thousand at a time through a small buffer: a
// vector resized first would be filled with zeros first, a second pass over memory as large as
// the volume. Instantiated for float, double and the 8- and 16-bit integers.
template <class T>
void appendConverted(const unsigned char* p, std::size_t count, VoxelType t, Endian e, std::vector<T>& out);
// The same for `count` voxels of a file from `offset` on: read and converted 64 KiB at a time
// (no copy of the file's bytes is held), after checking the file holds them.
template <class T>
void readInto(const std::filesystem::path& path, std::uintmax_t offset, std::size_t count, VoxelType t, Endian e,
              std::vector<T>& out);
// zlib or gzip data (detected from its first bytes; concatenated gzip members are read on),
// inflated a piece at a time. The output grows as data actually arrives: a header that claims
// more than the stream holds allocates no more than the stream gives.
class Inflater {
 public:
  // `raw`: a bare deflate stream, without zlib's or gzip's header (DICOM's deflated syntax).
  Inflater(const std::filesystem::path& path, const unsigned char* data, std::size_t size, bool raw = false);
  ~Inflater();
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
  // The next `count` bytes; a FileError when the stream ends before them (truncated or
  // corrupt data) or memory runs out.
  std::vector<unsigned char> read(std::size_t count);
  // A FileError when the stream holds more than has been read.
  void expectEnd();
  // The rest of the stream, which must end (inside `data`) before it gives more than `limit`
  // bytes (a FileError otherwise).
  std::vector<unsigned char> readToEnd(std::size_t limit);

 private:
  // One inflate call into out[0, n): the bytes it gave (ended_ set at the stream's end).
  std::size_t inflateInto(unsigned char* out, std::size_t n);
  std::filesystem::path path_;
  std::unique_ptr<z_stream> zs_;
  const unsigned char* data_;
  std::size_t size_;
  std::size_t produced_ = 0;
  bool ended_ = false;
};

// All of a zlib or gzip stream, which must inflate to exactly `expected` bytes.
std::vector<unsigned char> gunzip(const std::filesystem::path& path, const std::vector<unsigned char>& in,
                                  std::size_t expected);

}  // namespace smurf::detail
