#pragma once
// Helpers of the file-format tests: the folder of small files other projects wrote
// (data/formats/), gzip of test bytes, and the message of the FileError a reader throws.

#include <zlib.h>

#include <filesystem>
#include <string>

#include "smurf/core/error.h"

namespace smurf::testing {

/// data/formats/ of the source tree (SMURF_SOURCE_DIR is defined by the test's target).
inline std::filesystem::path formatFixtures() { return std::filesystem::path(SMURF_SOURCE_DIR) / "data" / "formats"; }

/// `data` as a gzip stream.
inline std::string gzipped(const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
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
