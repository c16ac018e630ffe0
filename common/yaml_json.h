// YAML files read into JSON trees, so one validating reader serves both. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace hilnet {

// Plain scalars become null, bool, integer or floating point where they parse as
// such; quoted scalars stay strings. Throws ConfigError naming the file.
nlohmann::json load_yaml_file(const std::string& path);
nlohmann::json yaml_text_to_json(const std::string& text, const std::string& origin);

// Parses one "--set" value with the same scalar rules.
nlohmann::json parse_scalar(const std::string& text);

// Sets a dotted key ("bearing.mass_kg") in a tree, creating objects on the way.
void set_dotted(nlohmann::json& tree, const std::string& dotted_key, const nlohmann::json& value);
// Whether the tree has a value at the dotted key ("params.kp_a_per_m"), through objects only.
bool has_dotted(const nlohmann::json& tree, const std::string& dotted_key);

}  // namespace hilnet
