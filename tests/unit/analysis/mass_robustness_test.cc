// Thesis §3.3, §4.2, §5.4-5.5: a 40 Hz, 50 um sine with weights added to the
// target, in process. Each sliding variant keeps the amplitude within 2 um at
// +400 g; the linear controller, designed for the nominal mass, does not.
#include "analysis/samples_table.h"
#include "run/inprocess_run.h"
#include "run/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

double sine_amplitude_m(const std::string& controller, double added_kg) {
  const std::string dir = (fs::temp_directory_path() / ("hilnet_mass_" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  const Scenario s = load_scenario(
      source_dir() + "/deploy/scenarios/bearing_step_lockstep.yaml",
      {"mode=inprocess", "duration_s=1.0", "controller=" + controller, "reference.type=sine",
       "reference.amplitude_m=50e-6", "reference.frequency_hz=40", "reference.start_s=0.1",
       "bearing.added_mass_kg=" + std::to_string(added_kg)});
  run_inprocess(s, dir, true);
  const SamplesTable t = read_samples_csv(dir + "/samples.csv");
  fs::remove_all(dir);
  double lo = 1, hi = -1;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.column("t_s")[i] < 0.5) continue;  // settled: the last 20 periods
    lo = std::min(lo, t.column("position_m")[i]);
    hi = std::max(hi, t.column("position_m")[i]);
  }
  return (hi - lo) / 2;
}

class SlidingRobustness : public ::testing::TestWithParam<const char*> {};

TEST_P(SlidingRobustness, FourHundredGramsChangeTheAmplitudeByLessThanTwoMicrons) {
  const double a0 = sine_amplitude_m(GetParam(), 0.0);
  const double a400 = sine_amplitude_m(GetParam(), 0.4);
  EXPECT_NEAR(a0, 50e-6, 2e-6);  // tracks the 50 um sine
  EXPECT_LT(std::abs(a400 - a0), 2e-6) << a0 << " -> " << a400;
}

INSTANTIATE_TEST_SUITE_P(EveryVariant, SlidingRobustness,
                         ::testing::Values("sliding_mass", "sliding_mass_actuator_inside", "sliding_mass_actuator_outside"));

TEST(LinearRobustness, OneHundredGramsChangeTheLeadLagAmplitudeByPercents) {
  // The thesis measured about 8 % (Fig. 3-12); the emulation gives about 5 %:
  // see docs/results.md. What must hold is that it is several percent, far
  // more than the sliding controllers' change at four times the mass.
  const double a0 = sine_amplitude_m("leadlag_3_12", 0.0);
  const double a100 = sine_amplitude_m("leadlag_3_12", 0.1);
  const double change = (a100 - a0) / a0;
  EXPECT_GT(change, 0.03);
  EXPECT_LT(change, 0.12);
}

}  // namespace
}  // namespace hilnet
