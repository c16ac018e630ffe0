#include "common/user_code.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>

namespace hilnet {

void read_user_code_source(ConfigNode& n, const char* key, UserCodeSource& out) {
  const std::filesystem::path given = n.required_text(key);
  const auto path = given.is_absolute() ? given : std::filesystem::path(n.file()).parent_path() / given;
  // Where it is, not whether it is there: every process parses every
  // scenario, and only the process that runs the code (and hilnet check)
  // needs the file.
  out.path = std::filesystem::weakly_canonical(path).string();
  out.path_key = n.key_path(key);
  const nlohmann::json* params = n.raw("params");
  if (params != nullptr && !params->is_null() && !params->is_object()) n.fail("params", "expected a mapping");
  out.params = params != nullptr && params->is_object() ? *params : nlohmann::json::object();
  out.params_path = n.key_path("params");
}

void require_user_code_file(const UserCodeSource& source, const std::string& file) {
  if (!std::filesystem::is_regular_file(source.path)) throw ConfigError(file + ": " + source.path_key + ": no file " + source.path);
}

void* load_plugin_factory(const UserCodeSource& source, const std::string& file, const PluginSymbols& symbols) {
  require_user_code_file(source, file);
  static std::mutex mutex;
  static std::map<std::string, void*> loaded;  // path + factory symbol -> factory
  const std::lock_guard lock(mutex);
  const std::string key = source.path + '\n' + symbols.create_symbol;
  if (const auto it = loaded.find(key); it != loaded.end()) return it->second;
  const std::string where = file + ": " + source.path_key + ": ";
  void* handle = ::dlopen(source.path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) throw ConfigError(where + "cannot load: " + ::dlerror());
  using AbiVersionFn = uint32_t();
  auto* version = reinterpret_cast<AbiVersionFn*>(::dlsym(handle, symbols.abi_symbol));
  void* create = ::dlsym(handle, symbols.create_symbol);
  if (version == nullptr || create == nullptr) {
    ::dlclose(handle);
    throw ConfigError(where + source.path + " is not a hilnet " + symbols.kind + " plugin (no " + symbols.macro + " in it)");
  }
  if (const uint32_t v = version(); v != symbols.abi_version) {
    ::dlclose(handle);
    throw ConfigError(where + source.path + " was built against hilnet " + symbols.kind + " plugin ABI " + std::to_string(v) +
                      ", this hilnet has ABI " + std::to_string(symbols.abi_version) +
                      ": rebuild it against this hilnet's installed headers");
  }
  return loaded[key] = create;
}

}  // namespace hilnet
