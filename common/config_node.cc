#include "common/config_node.h"

#include <cmath>
#include <sstream>

namespace hilnet {

namespace {
std::string describe(const nlohmann::json& v) {
  std::string s = v.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}
}  // namespace

ConfigNode::ConfigNode(const nlohmann::json* object, std::string file, std::string path)
    : object_(object), file_(std::move(file)), path_(std::move(path)) {
  if (object_ != nullptr && !object_->is_object()) {
    throw ConfigError(file_ + ": " + (path_.empty() ? "<top>" : path_) +
                      ": expected a mapping, got " + describe(*object_));
  }
}

std::string ConfigNode::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

const std::vector<std::string>& reserved_names() {
  // The run's own security identities and files, and the plant's process name.
  static const std::vector<std::string> names{"plant", "operator", "monitor", "ca", "governance", "discovery_server"};
  return names;
}

std::string name_problem(const std::string& value, bool allow_reserved) {
  if (value.empty() || value.size() > 64) return "a name must have 1 to 64 characters";
  for (const char c : value) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return "a name may hold only letters, digits, '_' and '-' ([A-Za-z0-9_-]{1,64})";
  }
  for (const auto& r : reserved_names()) {
    if (!allow_reserved && value == r) return "'" + value + "' is reserved for the run's own use";
  }
  return "";
}

std::string ConfigNode::name(const std::string& key, const std::string& default_value) {
  const std::string v = text(key, default_value);
  check_name(key, v);
  return v;
}

void ConfigNode::check_name(const std::string& key, const std::string& value) const {
  const std::string problem = name_problem(value);
  if (!problem.empty()) fail(key, describe(nlohmann::json(value)) + ": " + problem);
}

void ConfigNode::fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_ + ": " + key_path(key) + ": " + problem);
}

bool ConfigNode::has(const std::string& key) const {
  return object_ != nullptr && object_->contains(key) && !(*object_)[key].is_null();
}

const nlohmann::json* ConfigNode::value(const std::string& key) {
  read_.insert(key);
  if (!has(key)) return nullptr;
  return &(*object_)[key];
}

double ConfigNode::as_number(const std::string& key, const nlohmann::json& v) const {
  if (!v.is_number()) fail(key, "expected a number, got " + describe(v));
  double d = v.get<double>();
  if (!std::isfinite(d)) fail(key, "expected a finite number, got " + describe(v));
  return d;
}

double ConfigNode::number(const std::string& key, double default_value, double min, double max) {
  const nlohmann::json* v = value(key);
  if (v == nullptr) return default_value;
  double d = as_number(key, *v);
  if (d < min || d > max) {
    std::ostringstream os;
    os << "value " << d << " is out of range [" << min << ", " << max << "]";
    fail(key, os.str());
  }
  return d;
}

double ConfigNode::required_number(const std::string& key, double min, double max) {
  if (!has(key)) fail(key, "missing required key");
  return number(key, 0.0, min, max);
}

long long ConfigNode::integer(const std::string& key, long long default_value, long long min,
                              long long max) {
  const nlohmann::json* v = value(key);
  if (v == nullptr) return default_value;
  if (!v->is_number_integer()) fail(key, "expected an integer, got " + describe(*v));
  long long i = v->get<long long>();
  if (i < min || i > max) {
    fail(key, "value " + std::to_string(i) + " is out of range [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  }
  return i;
}

bool ConfigNode::boolean(const std::string& key, bool default_value) {
  const nlohmann::json* v = value(key);
  if (v == nullptr) return default_value;
  if (!v->is_boolean()) fail(key, "expected true or false, got " + describe(*v));
  return v->get<bool>();
}

std::string ConfigNode::text(const std::string& key, const std::string& default_value,
                             const std::vector<std::string>& allowed) {
  const nlohmann::json* v = value(key);
  if (v == nullptr) return default_value;
  if (!v->is_string()) fail(key, "expected a string, got " + describe(*v));
  std::string s = v->get<std::string>();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == s;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key, "value '" + s + "' is not one of: " + list);
  }
  return s;
}

std::string ConfigNode::required_text(const std::string& key,
                                      const std::vector<std::string>& allowed) {
  if (!has(key)) fail(key, "missing required key");
  return text(key, "", allowed);
}

std::vector<double> ConfigNode::numbers(const std::string& key,
                                        const std::vector<double>& default_value) {
  const nlohmann::json* v = value(key);
  if (v == nullptr) return default_value;
  if (!v->is_array()) fail(key, "expected a list of numbers, got " + describe(*v));
  std::vector<double> out;
  for (const auto& e : *v) out.push_back(as_number(key, e));
  return out;
}

std::vector<std::vector<double>> ConfigNode::matrix(const std::string& key, std::size_t rows, std::size_t cols) {
  const nlohmann::json* v = value(key);
  if (v == nullptr) fail(key, "missing");
  if (!v->is_array() || v->size() != rows) {
    fail(key, "expected " + std::to_string(rows) + " rows of " + std::to_string(cols) + " numbers, got " + describe(*v));
  }
  std::vector<std::vector<double>> out;
  for (const auto& row : *v) {
    if (!row.is_array() || row.size() != cols) {
      fail(key, "row " + std::to_string(out.size() + 1) + ": expected " + std::to_string(cols) + " numbers, got " +
                    describe(row));
    }
    out.emplace_back();
    for (const auto& e : row) out.back().push_back(as_number(key, e));
  }
  return out;
}

ConfigNode ConfigNode::child(const std::string& key) {
  const nlohmann::json* v = value(key);
  return ConfigNode(v, file_, key_path(key));
}

void ConfigNode::skip(const std::string& key) { read_.insert(key); }

void ConfigNode::finish() const {
  if (object_ == nullptr) return;
  for (const auto& [key, v] : object_->items()) {
    if (read_.count(key) == 0) fail(key, "unknown key");
  }
}

}  // namespace hilnet
