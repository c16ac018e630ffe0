// Code of the user's own that a scenario names: a controller or plant plugin
// (a shared library built outside hilnet) or a Python module. Where it is,
// its params, and loading a plugin library. Not real-time safe.
#pragma once

#include "common/config_node.h"

#include <cstdint>
#include <string>

namespace hilnet {

struct UserCodeSource {
  std::string path;                                  // the library or module file (resolved)
  std::string path_key = "library";                  // where the path sits, for messages
  nlohmann::json params = nlohmann::json::object();  // the params: mapping, for the user's code to read
  std::string params_path = "params";                // where params sit, for messages
};

// The file at `key` (relative to the file being read) and the `params:`
// mapping beside it. Throws ConfigError.
void read_user_code_source(ConfigNode& n, const char* key, UserCodeSource& out);

// Throws ConfigError "FILE: KEY: no file PATH" unless the file is there.
void require_user_code_file(const UserCodeSource& source, const std::string& file);

// What a kind of plugin exports: its ABI version function (returns uint32_t)
// and its factory, and the macro that writes them.
struct PluginSymbols {
  const char* kind;        // "controller" or "plant", for messages
  const char* macro;       // "HILNET_CONTROLLER_PLUGIN"
  const char* abi_symbol;  // "hilnet_plugin_abi_version"
  const char* create_symbol;
  uint32_t abi_version;    // the one this hilnet was built with
};

// Loads the library once per process and never unloads it (its code must
// outlive everything it made, and live tuning makes more from it), checks
// its ABI version and returns its factory. ConfigError naming the file and
// key otherwise.
void* load_plugin_factory(const UserCodeSource& source, const std::string& file, const PluginSymbols& symbols);

}  // namespace hilnet
