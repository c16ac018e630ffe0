// The keys every study file starts with. Not real-time safe.
#pragma once

#include "common/config_node.h"

#include <filesystem>
#include <string>
#include <vector>

namespace hilnet {

struct StudyHeader {
  std::string name;  // scenario: the study's name
  std::string base;  // the scenario file its runs start from, beside the study
};

// Reads study (must be `kind`), scenario, description and base; the caller
// reads its own keys from n and finishes it.
inline StudyHeader read_study_header(ConfigNode& n, const std::string& path, const std::string& kind) {
  StudyHeader h;
  n.required_text("study", {kind});
  h.name = n.required_text("scenario");
  n.text("description", "");
  h.base = (std::filesystem::path(path).parent_path() / n.required_text("base")).string();
  if (!std::filesystem::is_regular_file(h.base)) n.fail("base", "no scenario file " + h.base);
  return h;
}

// A study's variant: a name (also a directory name) and the --set overrides
// that make it.
struct NamedOverrides {
  std::string name;
  std::vector<std::string> sets;
};

// A {KEY: VALUE, ...} object as --set strings; fails at key otherwise.
inline std::vector<std::string> overrides_of(const ConfigNode& n, const std::string& key, const nlohmann::json& set) {
  if (!set.is_object()) n.fail(key, "expected {KEY: VALUE, ...}, got " + set.dump());
  std::vector<std::string> out;
  for (const auto& [k, v] : set.items()) out.push_back(k + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
  return out;
}

// The key of a "KEY=VALUE" override.
inline std::string override_key(const std::string& set) { return set.substr(0, set.find('=')); }

// Fails at key unless every override of o starts with `prefix` and none is
// one of `forbidden`: a variant must not change what its label says it is.
inline void require_override_keys(const ConfigNode& n, const std::string& key, const NamedOverrides& o,
                                  const std::string& prefix, const std::vector<std::string>& forbidden = {}) {
  for (const std::string& set : o.sets) {
    const std::string k = override_key(set);
    if (k.rfind(prefix, 0) != 0) n.fail(key, "'" + o.name + "' sets " + k + ": only " + prefix + "* here");
    for (const std::string& f : forbidden) {
      if (k == f) n.fail(key, "'" + o.name + "' sets " + k + ", which the study sets itself");
    }
  }
}

// key: a non-empty list of {name: NAME, set: {KEY: VALUE, ...}}, names unique.
inline std::vector<NamedOverrides> read_named_overrides(ConfigNode& n, const std::string& key) {
  const nlohmann::json* list = n.raw(key);
  if (list == nullptr || !list->is_array() || list->empty()) n.fail(key, "expected a non-empty list of {name, set}");
  std::vector<NamedOverrides> out;
  for (const nlohmann::json& e : *list) {
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string() || e.size() > 2 || (e.size() == 2 && !e.contains("set"))) {
      n.fail(key, "each entry is {name: NAME, set: {KEY: VALUE, ...}}, got " + e.dump());
    }
    NamedOverrides o{e["name"].get<std::string>(), {}};
    n.check_name(key, o.name);
    for (const NamedOverrides& before : out) {
      if (before.name == o.name) n.fail(key, "'" + o.name + "' appears twice");
    }
    if (e.contains("set")) o.sets = overrides_of(n, key, e["set"]);
    out.push_back(o);
  }
  return out;
}

}  // namespace hilnet
