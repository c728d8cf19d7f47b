#pragma once
// Helpers of the file-format tests: the folder of small files other projects wrote
// (data/formats/), gzip and deflate of test bytes, and the message of the FileError a reader throws.

#include <zlib.h>

#include <filesystem>
#include <string>

#include "smurf/core/error.h"

namespace smurf::testing {

/// data/formats/ of the source tree (SMURF_SOURCE_DIR is defined by the test's target).
inline std::filesystem::path formatFixtures() { return std::filesystem::path(SMURF_SOURCE_DIR) / "data" / "formats"; }

/// `data` deflated: as a gzip stream (windowBits 15 + 16), or a bare deflate stream (-15).
inline std::string deflated(const std::string& data, int windowBits) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, windowBits, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, uLong(data.size())) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = uInt(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = uInt(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}
inline std::string gzipped(const std::string& data) { return deflated(data, 15 + 16); }
/// A bare deflate stream (DICOM's deflated transfer syntax), padded to an even length.
inline std::string deflateRaw(const std::string& data) {
  std::string out = deflated(data, -15);
  if (out.size() % 2) out.push_back('\0');
  return out;
}
/// What a bare deflate stream inflates to.
inline std::string inflateRaw(const std::string& data) {
  z_stream zs{};
  inflateInit2(&zs, -15);
  std::string out;
  char chunk[1 << 14];
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = uInt(data.size());
  int rc = Z_OK;
  while (rc == Z_OK) {
    zs.next_out = reinterpret_cast<Bytef*>(chunk);
    zs.avail_out = sizeof chunk;
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(chunk, sizeof chunk - zs.avail_out);
  }
  inflateEnd(&zs);
  return out;
}

/// The message of the FileError `read` throws, or "(no error)".
template <class F>
std::string fileErrorOf(F read) {
  try {
    read();
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace smurf::testing
