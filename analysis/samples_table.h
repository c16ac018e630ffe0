// samples.csv read back as named columns of doubles (empty cells are NaN). Not real-time safe.
#pragma once

#include "common/huge_page_allocator.h"

#include <cstdint>
#include <map>
#include <string>
#include <utility>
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
// samples.csv's columns start t_s, then each channel's reference, then the
// channels: the first measured channel is the one the first reference names
// ("" when the table does not start so).
std::string first_measured_column(const SamplesTable& table);
// What samples.mat says beside the columns: each column's unit (plant_stats.json
// sample_units) and the name of each controller id (the controller_id column).
struct SamplesNotes {
  std::map<std::string, std::string> units;
  std::vector<std::pair<std::string, uint32_t>> controllers;
};
// Writes every column as a double vector into a MATLAB 5 .mat file
// (libmatio), and the notes: column_names and column_units (cells of the
// same length), controller_names and controller_ids.
void write_samples_mat(const SamplesTable& t, const SamplesNotes& notes, const std::string& path);

}  // namespace hilnet
