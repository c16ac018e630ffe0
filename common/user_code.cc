#include "common/user_code.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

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
  // Opened once, checked by that descriptor, loaded through it: what is
  // checked is what runs, even if the path is swapped meanwhile.
  const int fd = ::open(source.path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw ConfigError(where + "cannot open " + source.path + ": " + std::strerror(errno));
  struct stat st {};
  std::string unsafe;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    unsafe = "not a regular file";
  } else if (st.st_uid != 0 && st.st_uid != ::geteuid()) {
    unsafe = "owned by uid " + std::to_string(st.st_uid) + ", neither root nor this user: code is loaded only from its own user";
  } else if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    unsafe = "writable by group or others: anyone could change the code this run loads";
  }
  if (!unsafe.empty()) {
    ::close(fd);
    throw ConfigError(where + source.path + ": " + unsafe);
  }
  // The descriptor stays open for the process's life (a plugin is never
  // unloaded): glibc finds an already loaded object by its name first, and a
  // reused /proc/self/fd/N would hand back the library loaded under it before.
  // A plugin's $ORIGIN is /proc/self/fd here: its own libraries must be found
  // by an absolute RUNPATH or the system's search path.
  const std::string by_descriptor = "/proc/self/fd/" + std::to_string(fd);
  void* handle = ::dlopen(by_descriptor.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    ::close(fd);
    throw ConfigError(where + "cannot load " + source.path + ": " + ::dlerror());
  }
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
