#include "swarmsight/runtime/registry.hpp"

#include <dlfcn.h>
#include <limits.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace swarmsight::runtime {

ComponentRegistry& ComponentRegistry::instance() {
  static ComponentRegistry r;
  return r;
}

void ComponentRegistry::add(const std::string& name, ComponentFactory factory) { factories_[name] = std::move(factory); }

const ComponentFactory* ComponentRegistry::find(const std::string& name) const {
  auto it = factories_.find(name);
  return it == factories_.end() ? nullptr : &it->second;
}

std::vector<std::string> ComponentRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : factories_) out.push_back(k);
  return out;
}

std::vector<std::string> component_search_path() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("SWARMSIGHT_COMPONENT_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) out.push_back(item);
  }
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n > 0) {
    buf[n] = 0;
    namespace fs = std::filesystem;
    const fs::path exe(buf);
    out.push_back((exe.parent_path() / ".." / "lib" / "swarmsight").lexically_normal().string());
  }
  return out;
}

void load_component_library(const std::string& name, const std::vector<std::string>& search_path) {
  auto& reg = ComponentRegistry::instance();
  if (reg.find(name)) return;
  const std::string file = "libswarmsight_" + name + ".so";
  std::string tried;
  for (const auto& dir : search_path) {
    const std::string path = dir + "/" + file;
    tried += (tried.empty() ? "" : ", ") + dir;
    if (!std::filesystem::exists(path)) continue;
    // RTLD_NOW: an unresolved symbol is a load error now, not a crash later.
    // Libraries stay loaded for the life of the process (no dlclose), so no
    // code is unmapped while Fast DDS threads may still reference it.
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) throw LoadError("component '" + name + "': cannot load " + path + ": " + dlerror());
    if (!reg.find(name))
      throw LoadError("component '" + name + "': " + path + " loaded but registered no component named '" + name + "'");
    return;
  }
  throw LoadError("component '" + name + "': library " + file + " not found in [" + tried + "]");
}

}  // namespace swarmsight::runtime
