#pragma once
// Modules that live next to one of smurf's libraries (internal): the image codec
// (libsmurf_oiio.so, beside libsmurf_render) and the OpenVDB side (libsmurf_vdb.so, beside
// libsmurf_volume). Each is opened on first use, so that a program that never needs it does
// not load OpenImageIO or OpenVDB.

#include <initializer_list>
#include <string>

namespace smurf::detail {

// Opens the module file `module` from the folder of the library that holds `anchor` (any
// function of that library) with RTLD_NOW | RTLD_LOCAL, and looks up `symbols` in it, in
// order, into `out` (as many entries). False, with `error` saying what failed and naming
// `what` ("the image module") and the module's path, when the folder cannot be found, the
// module cannot be opened or lacks a symbol. The module stays loaded for the process.
bool loadModuleBeside(const void* anchor, const char* module, const char* what, std::initializer_list<const char*> symbols,
                      void** out, std::string& error);

}  // namespace smurf::detail
