// samples.mat holds the same columns as samples.csv, readable by MATLAB/Octave's loader (libmatio).
#include "analysis/samples_table.h"

#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <filesystem>

namespace hilnet {
namespace {

TEST(SamplesMat, RoundTripsEveryColumn) {
  SamplesTable t;
  t.names = {"t_s", "position_m", "latency_us"};
  t.columns = {{0.0, 2e-4, 4e-4}, {0.0, 1.5e-6, 2.5e-5}, {30.0, std::nan(""), 31.5}};
  const std::string path = (std::filesystem::temp_directory_path() / "hilnet_samples_test.mat").string();
  write_samples_mat(t, path);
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
  Mat_Close(mat);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hilnet
