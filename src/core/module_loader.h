#pragma once
// Modules that live next to one of smurf's libraries (internal): the image codec
// (libsmurf_oiio.so, beside libsmurf_render) and the OpenVDB side (libsmurf_vdb.so, beside
// libsmurf_volume). Each is opened on first use, so that a program that never needs it does
// not load OpenImageIO or OpenVDB.

#include <initializer_list>
#include <string>
#include <vector>

namespace smurf::detail {

// A module's entry points, in the order asked for; empty, with `error` saying what failed,
// when it could not be loaded.
struct ModuleEntries {
  std::vector<void*> entry;
  std::string error;
  bool loaded() const { return !entry.empty(); }
};

// Opens the module file `module` from the folder of the library that holds `anchor` (any
// function of that library) with RTLD_NOW | RTLD_LOCAL and looks up `symbols` in it. The error
// names `what` ("the image module") and the module's path: the folder not found, the module
// not opened, or a symbol missing. The module stays loaded for the process.
ModuleEntries loadModuleBeside(const void* anchor, const char* module, const char* what,
                               std::initializer_list<const char*> symbols);

}  // namespace smurf::detail
