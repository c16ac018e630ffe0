#include "controller_client/plugin_law.h"

#include "controller_client/user_law_adapter.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>

namespace hilnet {

namespace {

namespace fs = std::filesystem;

struct Plugin {
  hilnet_plugin_create_fn* create = nullptr;
};

// Loaded once per process and never unloaded: a law's code must outlive every
// instance, and live tuning builds new ones from the same library.
const Plugin& load(const std::string& path, const std::string& file) {
  static std::mutex mutex;
  static std::map<std::string, Plugin> loaded;
  const std::lock_guard lock(mutex);
  if (const auto it = loaded.find(path); it != loaded.end()) return it->second;
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) throw ConfigError(file + ": library: cannot load: " + ::dlerror());
  auto* version = reinterpret_cast<hilnet_plugin_abi_version_fn*>(::dlsym(handle, "hilnet_plugin_abi_version"));
  auto* create = reinterpret_cast<hilnet_plugin_create_fn*>(::dlsym(handle, "hilnet_plugin_create"));
  if (version == nullptr || create == nullptr) {
    ::dlclose(handle);
    throw ConfigError(file + ": library: " + path + " is not a hilnet controller plugin (no HILNET_CONTROLLER_PLUGIN in it)");
  }
  if (const uint32_t v = version(); v != HILNET_PLUGIN_ABI_VERSION) {
    ::dlclose(handle);
    throw ConfigError(file + ": library: " + path + " was built against hilnet plugin ABI " + std::to_string(v) +
                      ", this hilnet has ABI " + std::to_string(HILNET_PLUGIN_ABI_VERSION) +
                      ": rebuild it against this hilnet's installed headers");
  }
  return loaded[path] = Plugin{create};
}

}  // namespace

void parse_plugin(ConfigNode& n, ControllerSettings& s) {
  read_user_law_source(n, "library", s.user);
  n.finish();
}

std::unique_ptr<UserLaw> make_plugin_law(const ControllerSettings& s, const UserLawContext& context) {
  require_user_law_file(s);
  const Plugin& plugin = load(s.user.path, s.file);
  std::unique_ptr<UserLaw> law;
  try {
    law.reset(plugin.create(ConfigNode(&s.user.params, s.file, s.user.params_path), context));
  } catch (const std::exception&) {
    throw;
  } catch (...) {
    throw ConfigError(s.file + ": library: " + s.user.path + ": creating the law threw something that is not a std::exception");
  }
  if (!law) throw ConfigError(s.file + ": library: " + s.user.path + " made no law");
  return law;
}

}  // namespace hilnet
