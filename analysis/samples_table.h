// samples.csv read back as named columns of doubles (empty cells are NaN). Not real-time safe.
#pragma once

#include "common/huge_page_allocator.h"

#include <string>
#include <vector>

namespace hilnet {

// One column: 8 bytes a sample, tens of megabytes for a long run.
using SampleColumn = HugePageVector<double>;

struct SamplesTable {
  std::vector<std::string> names;
  std::vector<SampleColumn> columns;
  const SampleColumn& column(const std::string& name) const;  // throws if absent
  int index(const std::string& name) const;                          // -1 if absent
  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};

SamplesTable read_samples_csv(const std::string& path);
// Writes every column as a double vector into a MATLAB 5 .mat file (libmatio).
void write_samples_mat(const SamplesTable& t, const std::string& path);

}  // namespace hilnet
