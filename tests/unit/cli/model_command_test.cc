// `hilnet model bearing --linearize`: JSON and .mat carry the emulated plant's linearisation.
#include "tests/unit/expect_error.h"
#include "common/config_node.h"
#include "deploy/cli/model_command.h"

#include "controller_client/stepper_model.h"

#include <gtest/gtest.h>
#include <matio.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

TEST(ModelCommand, JsonHasTheThesisPlantAndEveryModelledState) {
  const std::string path = (fs::temp_directory_path() / "hilnet_model_test.json").string();
  write_linear_model({"bearing", {"flexure_enabled=false", "bearing.structural_mode.enabled=true"}, path});
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in);
  const auto& states = j["states"];
  ASSERT_EQ(states.size(), 7u);  // position, velocity, mode (2), coils (2), RC filter
  EXPECT_EQ(states[0], "position_m");
  EXPECT_EQ(j["inputs"], nlohmann::json({"coil1_current_A", "coil2_current_A"}));
  EXPECT_EQ(j["outputs"], nlohmann::json({"position_m"}));
  EXPECT_EQ(j["Ts"], 0.0);
  EXPECT_NEAR(j["A"][1][0].get<double>() / 17080.745, 1.0, 0.005);  // (3.5)
  ASSERT_EQ(j["A"].size(), 7u);
  ASSERT_EQ(j["A"][0].size(), 7u);
  ASSERT_EQ(j["B"][0].size(), 2u);
  ASSERT_EQ(j["C"].size(), 1u);
  fs::remove(path);
}

TEST(ModelCommand, MatFileLoadsBack) {
  const std::string path = (fs::temp_directory_path() / "hilnet_model_test.mat").string();
  write_linear_model({"bearing", {}, path});
  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  matvar_t* A = Mat_VarRead(mat, "A");
  ASSERT_NE(A, nullptr);
  EXPECT_EQ(A->dims[0], 5u);
  EXPECT_EQ(A->dims[1], 5u);
  const auto* a = static_cast<const double*>(A->data);
  EXPECT_NEAR(a[1] / (17080.745 - 2218.0 / 1.15), 1.0, 0.005);  // A(2,1), column-major, flexure on
  Mat_VarFree(A);
  matvar_t* states = Mat_VarRead(mat, "states");
  ASSERT_NE(states, nullptr);
  EXPECT_EQ(states->class_type, MAT_C_CELL);
  Mat_VarFree(states);
  Mat_Close(mat);
  fs::remove(path);
}

// The emulated stepper, linearised numerically, is the model a designer
// enters from (7.14)-(7.16): two independent codings of the same physics.
TEST(ModelCommand, StepperLinearisationIsTheDesignModel) {
  const std::string path = (fs::temp_directory_path() / ("hilnet_stepper_" + std::to_string(::getpid()) + ".json")).string();
  write_linear_model({"stepper", {}, path});
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in);
  fs::remove(path);
  const design::StateSpace d = design::stepper_state_space({});
  ASSERT_EQ(j["A"].size(), 8u);
  ASSERT_EQ(j["B"][0].size(), 2u);
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      EXPECT_NEAR(j["A"][r][c].get<double>(), d.A(r, c), 1e-6 * std::max(1.0, std::abs(d.A(r, c)))) << r << "," << c;
    }
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(j["B"][r][c].get<double>(), d.B(r, c), 1e-9) << r << "," << c;
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 8; ++c) EXPECT_NEAR(j["C"][r][c].get<double>(), d.C(r, c), 1e-9) << r << "," << c;
  }
  EXPECT_EQ(j["left_out"][0], "coulomb_friction");
}

TEST(ModelCommand, BadInputIsNamed) {
  EXPECT_ERROR(write_linear_model({"bearing", {"mass_kg=-1"}, "/tmp/x.json"}), ConfigError, "mass_kg: value -1 is out of range");
  EXPECT_ERROR(write_linear_model({"maglev", {}, "/tmp/x.json"}), ConfigError, "maglev");
  EXPECT_ERROR(write_linear_model({"stepper", {"m2_kg=0"}, "/tmp/x.json"}), ConfigError, "m2_kg: value 0 is out of range");
  EXPECT_ERROR(write_linear_model({"bearing", {}, "/tmp/x.txt"}), ConfigError, "/tmp/x.txt");
}

}  // namespace
}  // namespace hilnet
