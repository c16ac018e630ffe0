// samples.mat holds the same columns as samples.csv, readable by MATLAB/Octave's loader (libmatio).
#include "analysis/samples_table.h"

#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace hilnet {
namespace {

TEST(SamplesMat, RoundTripsEveryColumn) {
  SamplesTable t;
  t.names = {"t_s", "position_m", "latency_us"};
  t.columns = {{0.0, 2e-4, 4e-4}, {0.0, 1.5e-6, 2.5e-5}, {30.0, std::nan(""), 31.5}};
  const std::string path = (std::filesystem::temp_directory_path() / "hilnet_samples_test.mat").string();
  SamplesNotes notes;
  notes.units = {{"t_s", "s"}, {"position_m", "m"}, {"latency_us", "us"}};
  notes.controllers = {{"leadlag", 1}, {"sliding", 7}};
  write_samples_mat(t, notes, path);
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  for (std::size_t c = 0; c < t.names.size(); ++c) {
    matvar_t* v = Mat_VarRead(mat, t.names[c].c_str());
    ASSERT_NE(v, nullptr) << t.names[c];
    ASSERT_EQ(v->class_type, MAT_C_DOUBLE);
    ASSERT_EQ(v->dims[0], 3u);
    const auto* d = static_cast<const double*>(v->data);
    for (int i = 0; i < 3; ++i) {
      if (std::isnan(t.columns[c][i])) EXPECT_TRUE(std::isnan(d[i]));
      else EXPECT_DOUBLE_EQ(d[i], t.columns[c][i]);
    }
    Mat_VarFree(v);
  }
  // The notes: one unit per column, beside the column names; the names of the controller ids.
  auto strings = [&](const char* name) {
    std::vector<std::string> out;
    matvar_t* v = Mat_VarRead(mat, name);
    EXPECT_NE(v, nullptr) << name;
    if (v == nullptr) return out;
    EXPECT_EQ(v->class_type, MAT_C_CELL);
    for (std::size_t i = 0; i < v->dims[0]; ++i) {
      const matvar_t* cell = Mat_VarGetCell(v, static_cast<int>(i));
      out.emplace_back(static_cast<const char*>(cell->data), cell->dims[1]);
    }
    Mat_VarFree(v);
    return out;
  };
  EXPECT_EQ(strings("column_names"), t.names);
  EXPECT_EQ(strings("column_units"), (std::vector<std::string>{"s", "m", "us"}));
  EXPECT_EQ(strings("controller_names"), (std::vector<std::string>{"leadlag", "sliding"}));
  matvar_t* ids = Mat_VarRead(mat, "controller_ids");
  ASSERT_NE(ids, nullptr);
  EXPECT_EQ(static_cast<const double*>(ids->data)[1], 7.0);
  Mat_VarFree(ids);
  Mat_Close(mat);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hilnet
