// Validating reader over a JSON/YAML configuration tree. Not real-time safe.
//
// Every problem is reported as one line "FILE: KEY: PROBLEM" so that a broken
// scenario fails before anything starts and names exactly what is wrong.
#pragma once

#include <nlohmann/json.hpp>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hilnet {

class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Why `value` may not be a name (empty when it may): it must match
// [A-Za-z0-9_-]{1,64}, and unless allow_reserved, not be one of reserved_names().
std::string name_problem(const std::string& value, bool allow_reserved = false);
// Names a run gives its own files and identities (plant, operator, ...).
const std::vector<std::string>& reserved_names();

// A view of one object in the tree. Reading a key marks it as known; finish()
// rejects the keys nobody read, which catches typos and stale keys.
class ConfigNode {
 public:
  ConfigNode(const nlohmann::json* object, std::string file, std::string path);

  bool has(const std::string& key) const;

  double number(const std::string& key, double default_value, double min, double max);
  double required_number(const std::string& key, double min, double max);
  long long integer(const std::string& key, long long default_value, long long min, long long max);
  bool boolean(const std::string& key, bool default_value);
  std::string text(const std::string& key, const std::string& default_value,
                   const std::vector<std::string>& allowed = {});
  std::string required_text(const std::string& key, const std::vector<std::string>& allowed = {});
  std::vector<double> numbers(const std::string& key, const std::vector<double>& default_value);
  // A required rows x cols matrix given as a list of rows.
  std::vector<std::vector<double>> matrix(const std::string& key, std::size_t rows, std::size_t cols);

  // The raw value at key (null when absent), marked as read; for shapes the
  // typed readers do not cover. Report problems with fail().
  const nlohmann::json* raw(const std::string& key) { return value(key); }
  // The object at key; an absent key gives an empty node (every default applies).
  ConfigNode child(const std::string& key);
  // Marks a key as known without reading it (handled elsewhere).
  void skip(const std::string& key);

  // Throws for the first key in this object that was never read.
  void finish() const;

  // A name that becomes a file name, a DDS name or a process argument
  // (a controller, an instance, a host, a netns): [A-Za-z0-9_-]{1,64}, none
  // of the reserved ones. Fails at key otherwise.
  std::string name(const std::string& key, const std::string& default_value);
  void check_name(const std::string& key, const std::string& value) const;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  const std::string& file() const { return file_; }
  std::string key_path(const std::string& key) const;

 private:
  const nlohmann::json* value(const std::string& key);
  double as_number(const std::string& key, const nlohmann::json& v) const;

  const nlohmann::json* object_;  // may be null: an absent section
  std::string file_;
  std::string path_;
  std::set<std::string> read_;
};

}  // namespace hilnet
