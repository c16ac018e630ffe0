#include "analysis/samples_table.h"

#include "analysis/mat_file.h"
#include "plant_server/sample_log.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hilnet {

int SamplesTable::index(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const SampleColumn& SamplesTable::column(const std::string& name) const {
  const int i = index(name);
  if (i < 0) throw std::runtime_error("samples.csv has no column '" + name + "'");
  return columns[static_cast<std::size_t>(i)];
}

std::string first_measured_column(const SamplesTable& table) {
  const std::string prefix = "reference_";
  return table.names.size() > 1 && table.names[1].rfind(prefix, 0) == 0 ? table.names[1].substr(prefix.size()) : "";
}

SamplesTable read_samples_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  SamplesTable t;
  std::string line, cell;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  std::stringstream header(line);
  while (std::getline(header, cell, ',')) t.names.push_back(cell);
  t.columns.resize(t.names.size());
  while (std::getline(in, line)) {
    std::size_t col = 0, start = 0;
    while (col < t.names.size()) {
      const std::size_t comma = line.find(',', start);
      const std::string v = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      t.columns[col].push_back(v.empty() ? std::nan("") : std::strtod(v.c_str(), nullptr));
      ++col;
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    for (; col < t.names.size(); ++col) t.columns[col].push_back(std::nan(""));
  }
  return t;
}

void write_samples_mat(const SamplesTable& t, const SamplesNotes& notes, const std::string& path) {
  MatFile mat(path, MatFile::Compression::kZlib);
  for (std::size_t i = 0; i < t.names.size(); ++i) mat.write_doubles(t.names[i], t.columns[i].data(), t.columns[i].size(), 1);
  // Column names are MATLAB names already; a unit is looked up beside them:
  // containers.Map(column_names, column_units).
  std::vector<std::string> units;
  for (const std::string& name : t.names) {
    const auto u = notes.units.find(name);
    units.push_back(u == notes.units.end() ? "" : u->second);
  }
  mat.write_strings(kSamplesMatNotes[kColumnNames], t.names);
  mat.write_strings(kSamplesMatNotes[kColumnUnits], units);
  // controller_names{controller_ids == controller_id(k)}: who was applied at sample k.
  std::vector<std::string> names;
  std::vector<double> ids;
  for (const auto& [name, id] : notes.controllers) {
    names.push_back(name);
    ids.push_back(static_cast<double>(id));
  }
  mat.write_strings(kSamplesMatNotes[kControllerNames], names);
  mat.write_doubles(kSamplesMatNotes[kControllerIds], ids.data(), ids.size(), 1);
}

}  // namespace hilnet
