// PNG files written by smurf itself (see png_writer.h), after the PNG specification (ISO/IEC
// 15948): the signature, then chunks of length, type, data and CRC-32 over type and data:
// IHDR (size, 8 bits, colour type 2 = RGB), IDAT chunks with the zlib stream of the filtered
// rows, IEND.

#include "png_writer.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <vector>

namespace smurf::detail {

unsigned char pngLevel(float v) {
  if (!(v > 0.0f)) return 0;  // NaN too
  if (v >= 1.0f) return 255;
  return static_cast<unsigned char>(std::lround(double(v) * 255.0));  // exact: 24 + 8 bits fit a double
}

namespace {

// A 4-byte big-endian number.
std::array<unsigned char, 4> big32(std::uint32_t v) {
  return {static_cast<unsigned char>(v >> 24), static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 8),
          static_cast<unsigned char>(v)};
}

// Writes one chunk: length, type, data, CRC-32 of type and data.
void chunk(std::ofstream& out, const char (&type)[5], const unsigned char* data, std::size_t size) {
  const auto length = big32(std::uint32_t(size));
  out.write(reinterpret_cast<const char*>(length.data()), 4);
  out.write(type, 4);
  if (size > 0) out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(type), 4);
  if (size > 0) crc = crc32(crc, data, uInt(size));  // (zlib reads a null buffer as "start again")
  const auto check = big32(std::uint32_t(crc));
  out.write(reinterpret_cast<const char*>(check.data()), 4);
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

// Row `row` (bytes, 3 a pixel) under `above` (zeros for the first row) filtered each of the
// five ways; the filter whose bytes, read as signed, have the smallest sum of magnitudes (the
// specification's suggested heuristic) goes to `out` with its type byte first.
void filterRow(const unsigned char* row, const unsigned char* above, std::size_t n, std::vector<unsigned char>& out,
               std::array<std::vector<unsigned char>, 5>& trial) {
  std::size_t best = 0;
  long bestCost = -1;
  for (std::size_t type = 0; type < 5; ++type) {
    std::vector<unsigned char>& f = trial[type];
    f.resize(n);
    long cost = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const int a = i >= 3 ? row[i - 3] : 0, b = above[i], c = i >= 3 ? above[i - 3] : 0;
      const int predicted = type == 0 ? 0 : type == 1 ? a : type == 2 ? b : type == 3 ? (a + b) / 2 : paeth(a, b, c);
      f[i] = static_cast<unsigned char>(row[i] - predicted);
      cost += std::abs(static_cast<signed char>(f[i]));
    }
    if (bestCost < 0 || cost < bestCost) {
      bestCost = cost;
      best = type;
    }
  }
  out.push_back(static_cast<unsigned char>(best));
  out.insert(out.end(), trial[best].begin(), trial[best].end());
}

}  // namespace

bool writePng(const std::filesystem::path& path, int width, int height, const float* rgb, std::string& error) {
  const std::size_t rowBytes = std::size_t(width) * 3;
  std::vector<unsigned char> filtered, row(rowBytes), above(rowBytes, 0);
  filtered.reserve((rowBytes + 1) * std::size_t(height));
  std::array<std::vector<unsigned char>, 5> trial;
  for (int y = 0; y < height; ++y) {
    const float* src = rgb + std::size_t(y) * rowBytes;
    for (std::size_t i = 0; i < rowBytes; ++i) row[i] = pngLevel(src[i]);
    filterRow(row.data(), above.data(), rowBytes, filtered, trial);
    row.swap(above);
  }
  uLongf packedSize = compressBound(uLong(filtered.size()));
  std::vector<unsigned char> packed(packedSize);
  if (compress2(packed.data(), &packedSize, filtered.data(), uLong(filtered.size()), 6) != Z_OK) {
    error = "zlib could not compress the picture";
    return false;
  }
  std::ofstream out(path, std::ios::binary);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  out.write(reinterpret_cast<const char*>(signature), 8);
  std::array<unsigned char, 13> header{};
  const auto w = big32(std::uint32_t(width)), h = big32(std::uint32_t(height));
  std::copy(w.begin(), w.end(), header.begin());
  std::copy(h.begin(), h.end(), header.begin() + 4);
  header[8] = 8;  // bits a channel; then colour type 2 (RGB), deflate, adaptive filters, no interlace
  header[9] = 2;
  chunk(out, "IHDR", header.data(), header.size());
  constexpr std::size_t kIdat = std::size_t(1) << 20;  // chunks stay far below PNG's 2^31 - 1 bytes
  for (std::size_t at = 0; at < packedSize; at += kIdat) {
    chunk(out, "IDAT", packed.data() + at, std::min<std::size_t>(kIdat, packedSize - at));
  }
  chunk(out, "IEND", nullptr, 0);
  out.close();
  if (!out) {
    error = "could not write the file";
    return false;
  }
  return true;
}

}  // namespace smurf::detail
