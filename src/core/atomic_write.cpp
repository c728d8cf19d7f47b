#include "atomic_write.h"

#include <unistd.h>

#include <atomic>
#include <system_error>

#include "smurf/core/error.h"

namespace smurf::detail {

void writeAtomically(const std::filesystem::path& path, const std::string& where,
                     const std::function<bool(const std::filesystem::path& tmp, std::string& error)>& write) {
  static std::atomic<int> counter{0};
  std::filesystem::path tmp = path;
  std::string name = ".";  // appended piecewise: GCC 12 warns falsely on "." + string
  name += path.stem().string();
  name += ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  name += path.extension().string();
  tmp.replace_filename(name);
  std::string error;
  bool ok = false;
  try {
    ok = write(tmp, error);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw FileError(where + ": " + (error.empty() ? std::string("write failed") : error));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string reason = ec.message();  // before the removal below resets ec
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw FileError(where + ": cannot move the finished file into place: " + reason);
  }
}

}  // namespace smurf::detail
