// Thesis Fig. 3-11 and 4-6: 25 um steps starting at a range of gaps, in process.
// The lead-lag (3.12) loses stability away from the centre (thesis: 175 um);
// feedback linearisation (4.9)-(4.10) stays stable up to the pole faces.
#include "deploy/cli/run_report.h"
#include "run/inprocess_run.h"
#include "run/scenario.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

// True when the 25 um step from start_m ran without touching a pole face and settled.
bool stable_from(const std::string& controller, double start_m) {
  const std::string dir = (fs::temp_directory_path() / ("hilnet_op_" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  const std::string x = std::to_string(start_m), r = std::to_string(start_m + 25e-6);
  const Scenario s = load_scenario(source_dir() + "/deploy/scenarios/bearing_step_lockstep.yaml",
                                   {"mode=inprocess", "duration_s=1.2", "controller=" + controller,
                                    "bearing.initial_position_m=" + x, "reference.initial_m=" + x,
                                    "reference.final_m=" + r});
  run_inprocess(s, dir, true);
  std::ifstream in(dir + "/plant_stats.json");
  const auto stats = nlohmann::json::parse(in);
  const SamplesTable t = read_samples_csv(dir + "/samples.csv");
  const StepMetrics m = step_metrics(t.column("t_s"), t.column("position_m"), s.controller().reference);
  fs::remove_all(dir);
  return !stats["contact"].get<bool>() && m.settling_time_s.has_value();
}

TEST(OperatingPoints, LinearLoopLosesStabilityBetween125And225Microns) {
  for (double sign : {+1.0, -1.0}) {
    EXPECT_TRUE(stable_from("leadlag_3_12", sign * 125e-6)) << sign;
    EXPECT_FALSE(stable_from("leadlag_3_12", sign * 225e-6)) << sign;
  }
}

TEST(OperatingPoints, FeedbackLinearisationStaysStableToThePoleFaces) {
  // Nominal gap 260 um: a 25 um step from 225 um ends 10 um from the face.
  for (double start : {-250e-6, -225e-6, -175e-6, 0.0, 175e-6, 225e-6}) {
    EXPECT_TRUE(stable_from("feedback_linearization_4_10", start)) << start;
  }
}

}  // namespace
}  // namespace hilnet
