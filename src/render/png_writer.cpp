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

#include "../core/parallel_chunks.h"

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

// The zlib stream (RFC 1950) of the filtered rows, made in bands of kBandRows rows on every
// core: each band filtered and deflated on its own (raw deflate, RFC 1951), every band but the
// last ended by a full flush (byte-aligned, no reference back into it), so that the bands'
// deflate data joins into one stream; the Adler-32 of the whole is combined from the bands'.
// The bands do not depend on the thread count, so neither do the bytes.
constexpr int kBandRows = 64;

bool zlibStream(int width, int height, const float* rgb, std::vector<unsigned char>& stream, std::string& error) {
  const std::size_t rowBytes = std::size_t(width) * 3;
  // At least one band: its Z_FINISH ends the stream even for a picture without rows.
  const std::size_t bands = std::max<std::size_t>(1, std::size_t((height + kBandRows - 1) / kBandRows));
  std::vector<std::vector<unsigned char>> packed(bands);
  std::vector<uLong> adler(bands), sizes(bands);
  std::vector<char> failed(bands, 0);
  parallelChunks(bands, 1, 0, [&](std::size_t begin, std::size_t end) {
    std::vector<unsigned char> filtered, row(rowBytes), above(rowBytes);
    std::array<std::vector<unsigned char>, 5> trial;
    for (std::size_t b = begin; b < end; ++b) {
      const int y0 = int(b) * kBandRows, y1 = std::min(height, y0 + kBandRows);
      filtered.clear();
      auto levels = [&](int y, std::vector<unsigned char>& out) {
        const float* src = rgb + std::size_t(y) * rowBytes;
        for (std::size_t i = 0; i < rowBytes; ++i) out[i] = pngLevel(src[i]);
      };
      if (y0 > 0) levels(y0 - 1, above);
      else std::fill(above.begin(), above.end(), 0);
      for (int y = y0; y < y1; ++y) {
        levels(y, row);
        filterRow(row.data(), above.data(), rowBytes, filtered, trial);
        row.swap(above);
      }
      adler[b] = adler32(adler32(0L, Z_NULL, 0), filtered.data(), uInt(filtered.size()));
      sizes[b] = uLong(filtered.size());
      z_stream z{};
      if (deflateInit2(&z, 6, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
        failed[b] = 1;
        continue;
      }
      packed[b].resize(deflateBound(&z, uLong(filtered.size())) + 16);
      z.next_in = filtered.data();
      z.avail_in = uInt(filtered.size());
      z.next_out = packed[b].data();
      z.avail_out = uInt(packed[b].size());
      const int flush = b + 1 == bands ? Z_FINISH : Z_FULL_FLUSH;
      const int rc = deflate(&z, flush);
      if ((flush == Z_FINISH ? rc != Z_STREAM_END : rc != Z_OK) || z.avail_in != 0 || z.avail_out == 0) failed[b] = 1;
      packed[b].resize(packed[b].size() - z.avail_out);
      deflateEnd(&z);
    }
  });
  if (std::find(failed.begin(), failed.end(), 1) != failed.end()) {
    error = "zlib could not compress the picture";
    return false;
  }
  uLong check = adler32(0L, Z_NULL, 0);
  std::size_t total = 6;
  for (std::size_t b = 0; b < bands; ++b) {
    check = adler32_combine(check, adler[b], z_off_t(sizes[b]));
    total += packed[b].size();
  }
  stream.clear();
  stream.reserve(total);
  stream.push_back(0x78);  // deflate, 32 KiB window
  stream.push_back(0x9c);  // default level; 0x789c is a multiple of 31
  for (const auto& p : packed) stream.insert(stream.end(), p.begin(), p.end());
  const auto a = big32(std::uint32_t(check));
  stream.insert(stream.end(), a.begin(), a.end());
  return true;
}

}  // namespace

bool writePng(const std::filesystem::path& path, int width, int height, const float* rgb, std::string& error) {
  std::vector<unsigned char> packed;
  if (!zlibStream(width, height, rgb, packed, error)) return false;
  const std::size_t packedSize = packed.size();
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
