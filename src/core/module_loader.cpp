// Modules next to smurf's libraries (see module_loader.h).

#include "module_loader.h"

#include <dlfcn.h>

#include <filesystem>

namespace smurf::detail {

ModuleEntries loadModuleBeside(const void* anchor, const char* module, const char* what,
                               std::initializer_list<const char*> symbols) {
  ModuleEntries out;
  Dl_info self{};
  if (!dladdr(anchor, &self) || !self.dli_fname) {
    out.error = std::string("cannot find where the library that loads ") + what + " was loaded from";
    return out;
  }
  const std::filesystem::path path = std::filesystem::path(self.dli_fname).parent_path() / module;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    out.error = std::string(what) + " could not be loaded (" + (e ? std::string(e) : path.string()) + ")";
    return out;
  }
  std::vector<void*> entry;
  for (const char* symbol : symbols) {
    void* f = dlsym(handle, symbol);
    if (!f) {
      out.error = std::string(what) + " " + path.string() + " lacks its entry point " + symbol;
      return out;
    }
    entry.push_back(f);
  }
  out.entry = std::move(entry);
  return out;
}

}  // namespace smurf::detail
