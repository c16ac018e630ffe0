// samples.csv read back as named columns of doubles (empty cells are NaN). Not real-time safe.
#pragma once

#include <string>
#include <vector>

namespace hilnet {

struct SamplesTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  const std::vector<double>& column(const std::string& name) const;  // throws if absent
  int index(const std::string& name) const;                          // -1 if absent
  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};

SamplesTable read_samples_csv(const std::string& path);
// Writes every column as a double vector into a MATLAB 5 .mat file (libmatio).
void write_samples_mat(const SamplesTable& t, const std::string& path);

}  // namespace hilnet
