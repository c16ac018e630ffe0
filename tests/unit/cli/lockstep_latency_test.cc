// Lockstep latency d may exceed one sample period (the thesis fits 300 us, 1.5
// samples, to its measured phase): the answer to sample k then takes effect
// after sample k+1, and the step response changes smoothly as d crosses T.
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

struct StepAtLatency {
  StepMetrics metrics;
  nlohmann::json stats;
};

StepAtLatency step_at_latency(double latency_s) {
  const std::string dir = (fs::temp_directory_path() / ("hilnet_latency_" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  const Scenario s = load_scenario(source_dir() + "/deploy/scenarios/bearing_step_lockstep.yaml",
                                   {"mode=inprocess", "duration_s=1.0", "lockstep.latency_s=" + std::to_string(latency_s)});
  run_inprocess(s, dir, true);
  std::ifstream in(dir + "/plant_stats.json");
  StepAtLatency r{{}, nlohmann::json::parse(in)};
  const SamplesTable t = read_samples_csv(dir + "/samples.csv");
  r.metrics = step_metrics(t.column("t_s"), t.column("position_m"), s.controller().reference);
  fs::remove_all(dir);
  return r;
}

TEST(LockstepLatency, StepResponseIsContinuousAcrossOnePeriod) {
  const StepAtLatency below = step_at_latency(190e-6), above = step_at_latency(210e-6);
  for (const auto* r : {&below, &above}) {
    ASSERT_TRUE(r->metrics.settling_time_s.has_value());
    EXPECT_FALSE(r->stats["contact"].get<bool>());
    EXPECT_EQ(r->stats["watchdog_trips"].get<int>(), 0);
  }
  // 20 us more delay takes about 1 degree at the crossover: overshoot moves a little, and up.
  EXPECT_GT(*above.metrics.overshoot_pct, *below.metrics.overshoot_pct);
  EXPECT_LT(*above.metrics.overshoot_pct - *below.metrics.overshoot_pct, 1.0);
}

TEST(LockstepLatency, ThesisFittedDelayOfOneAndAHalfSamplesStaysStable) {
  const StepAtLatency r = step_at_latency(300e-6);
  ASSERT_TRUE(r.metrics.settling_time_s.has_value());
  EXPECT_FALSE(r.stats["contact"].get<bool>());
  EXPECT_GT(*r.metrics.overshoot_pct, *step_at_latency(30e-6).metrics.overshoot_pct);
}

}  // namespace
}  // namespace hilnet
