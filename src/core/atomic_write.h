#pragma once
// Whole-or-nothing output files (internal): the writer fills a temporary file in the target's
// folder (so the final rename is atomic), and only a complete file is moved into place; on
// any failure the temporary is removed and a FileError names the file.

#include <filesystem>
#include <functional>
#include <string>

namespace smurf::detail {

// `write` fills the file at the path it is given and returns false (with `error` set, or
// left empty for a generic "write failed") when it could not. `where` starts the message,
// e.g. "writing image 'a.png'". The temporary keeps the target's extension.
void writeAtomically(const std::filesystem::path& path, const std::string& where,
                     const std::function<bool(const std::filesystem::path& tmp, std::string& error)>& write);

}  // namespace smurf::detail
