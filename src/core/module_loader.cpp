// Modules next to smurf's libraries (see module_loader.h).

#include "module_loader.h"

#include <dlfcn.h>

#include <filesystem>

namespace smurf::detail {

bool loadModuleBeside(const void* anchor, const char* module, const char* what, std::initializer_list<const char*> symbols,
                      void** out, std::string& error) {
  Dl_info self{};
  if (!dladdr(anchor, &self) || !self.dli_fname) {
    error = std::string("cannot find where the library that loads ") + what + " was loaded from";
    return false;
  }
  const std::filesystem::path path = std::filesystem::path(self.dli_fname).parent_path() / module;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    error = std::string(what) + " could not be loaded (" + (e ? std::string(e) : path.string()) + ")";
    return false;
  }
  for (const char* symbol : symbols) {
    *out = dlsym(handle, symbol);
    if (!*out++) {
      error = std::string(what) + " " + path.string() + " lacks its entry point " + symbol;
      return false;
    }
  }
  return true;
}

}  // namespace smurf::detail
