#include "common/yaml_json.h"

#include "common/config_node.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hilnet {

namespace {

nlohmann::json scalar(const std::string& s, bool plain) {
  if (!plain) return s;
  if (s.empty() || s == "~" || s == "null") return nullptr;
  if (s == "true" || s == "True") return true;
  if (s == "false" || s == "False") return false;
  errno = 0;
  char* end = nullptr;
  // YAML 1.2's hexadecimal integers (0x100) are integers, not hex floats.
  const bool hex = s.rfind("0x", 0) == 0 || s.rfind("0X", 0) == 0;
  long long i = std::strtoll(s.c_str(), &end, hex ? 16 : 10);
  if (errno == 0 && end != nullptr && *end == '\0') return i;
  errno = 0;
  double d = std::strtod(s.c_str(), &end);
  if (errno == 0 && end != nullptr && *end == '\0') return d;
  return s;
}

// A YAML file is small, but its aliases can make it expand without bound
// (nine levels of ten aliases: 10^9 nodes from 1.2 KB; one long scalar
// aliased a few levels deep: gigabytes from 100 KB). Conversion counts every
// node it makes and every byte of text, aliases expanded, and stops at a budget.
constexpr std::size_t kMaxYamlBytes = 1u << 20;
constexpr std::size_t kMaxNodes = 1u << 18;
constexpr std::size_t kMaxExpandedBytes = 16u << 20;
constexpr int kMaxDepth = 64;

struct Budget {
  std::string origin;
  std::size_t nodes = 0;
  std::size_t bytes = 0;
  void add_text(std::size_t n) {
    bytes += n;
    if (bytes > kMaxExpandedBytes) {
      throw ConfigError(origin + ": expands to more than " + std::to_string(kMaxExpandedBytes >> 20) +
                        " MiB of text (aliases repeated within aliases?); refused");
    }
  }
};

nlohmann::json convert(const YAML::Node& node, Budget& budget, int depth) {
  if (++budget.nodes > kMaxNodes) {
    throw ConfigError(budget.origin + ": expands to more than " + std::to_string(kMaxNodes) +
                      " nodes (aliases repeated within aliases?); refused");
  }
  if (depth > kMaxDepth) throw ConfigError(budget.origin + ": nested deeper than " + std::to_string(kMaxDepth) + " levels; refused");
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Scalar:
      budget.add_text(node.Scalar().size());
      return scalar(node.Scalar(), node.Tag() == "?");
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& e : node) a.push_back(convert(e, budget, depth + 1));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : node) {
        const std::string key = kv.first.as<std::string>();
        budget.add_text(key.size());
        o[key] = convert(kv.second, budget, depth + 1);
      }
      return o;
    }
  }
  return nullptr;
}

}  // namespace

nlohmann::json yaml_text_to_json(const std::string& text, const std::string& origin) {
  if (text.size() > kMaxYamlBytes) {
    throw ConfigError(origin + ": larger than the " + std::to_string(kMaxYamlBytes >> 20) +
                      " MiB a configuration file may have; refused");
  }
  try {
    Budget budget{origin};
    return convert(YAML::Load(text), budget, 0);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

nlohmann::json load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  // Read at most one byte past the limit: a huge file is refused, not loaded.
  std::string text(kMaxYamlBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return yaml_text_to_json(text, path);
}

nlohmann::json parse_scalar(const std::string& text) {
  return yaml_text_to_json(text, "--set value");
}

bool has_dotted(const nlohmann::json& tree, const std::string& dotted_key) {
  const nlohmann::json* at = &tree;
  std::stringstream ss(dotted_key);
  for (std::string part; std::getline(ss, part, '.');) {
    if (!at->is_object() || !at->contains(part)) return false;
    at = &(*at)[part];
  }
  return at != &tree;
}

void set_dotted(nlohmann::json& tree, const std::string& dotted_key, const nlohmann::json& value) {
  nlohmann::json* at = &tree;
  std::stringstream ss(dotted_key);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (parts.empty()) throw ConfigError("--set: empty key");
  // A numeric part indexes a list (swaps.0.at_s); any other part a section.
  auto index_of = [&](const nlohmann::json& list, const std::string& p) -> std::size_t {
    const bool digits = !p.empty() && std::all_of(p.begin(), p.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!digits || std::stoul(p) >= list.size()) {
      throw ConfigError("--set " + dotted_key + ": '" + p + "' is not an index of a list of " + std::to_string(list.size()));
    }
    return std::stoul(p);
  };
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (at->is_array()) {
      at = &(*at)[index_of(*at, parts[i])];
      continue;
    }
    if (!at->is_object()) throw ConfigError("--set " + dotted_key + ": '" + parts[i] + "' is not a section");
    at = &(*at)[parts[i]];
    if (at->is_null()) *at = nlohmann::json::object();
  }
  if (at->is_array()) {
    (*at)[index_of(*at, parts.back())] = value;
    return;
  }
  if (!at->is_object()) throw ConfigError("--set " + dotted_key + ": parent is not a section");
  (*at)[parts.back()] = value;
}

}  // namespace hilnet
