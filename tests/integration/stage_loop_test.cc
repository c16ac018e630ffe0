// The maglev stage end to end: nine phase currents over Fast DDS at 5 kHz,
// lockstep and real time, started by `hilnet run`.
#include "tests/integration/run_helpers.h"

#include <cmath>

namespace {

using namespace hilnet_it;

const std::string kShort = "--set duration_s=2.5";  // the first step and its second after

TEST(StageLoop, LockstepOverDdsEqualsInProcess) {
  const std::string a = run_dir("stage_lock"), c = run_dir("stage_inproc");
  const auto sa = hilnet_run("stage_vertical_steps.yaml", a, kShort);
  hilnet_run("stage_vertical_steps.yaml", c, kShort + " --set mode=inprocess");
  ASSERT_EQ(sa["transport"], "fastdds");
  EXPECT_TRUE(file_text(a + "/samples.csv") == file_text(c + "/samples.csv")) << "stage over DDS differs from in-process";
  ASSERT_TRUE(sa["metrics"].contains("z"));
  EXPECT_LT(sa["metrics"]["z"]["error_after_1s"].get<double>(), 0.08e-6);
  EXPECT_EQ(sa["shm_leftovers"], 0);
}

// Real time: the run completes and the first step meets the paper's figure,
// x within 0.15 um a second after it (0.069 um in the runs of
// docs/results.md, the same as in lockstep).
TEST(StageLoop, RealTimeOverDds) {
  const auto s = realtime_run_without_host_stall("stage_horizontal_steps.yaml", "stage_rt", kShort);
  ASSERT_EQ(s["mode"], "realtime");
  EXPECT_EQ(s["samples"], 12500);
  EXPECT_EQ(s["watchdog_trips"], 0);
  ASSERT_TRUE(s["metrics"].contains("x"));
  ASSERT_TRUE(s["metrics"]["x"]["error_after_1s"].is_number());
  EXPECT_LT(std::abs(s["metrics"]["x"]["error_after_1s"].get<double>()), 0.15e-6);
  std::cout << "stage real time: x error after 1 s " << s["metrics"]["x"]["error_after_1s"].get<double>() * 1e6
            << " um, latency p50 " << s["latency_us"]["p50"] << " us\n";
}

}  // namespace
