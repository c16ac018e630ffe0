// Live swap and failover over Fast DDS: several controller processes for one
// plant, exclusive ownership deciding whose commands the plant applies.
#include "tests/integration/run_helpers.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace hilnet_it;

namespace {
nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}
}  // namespace

TEST(SwapLoop, ScheduledSwapInLockstepHandsOverOnceAtItsSample) {
  const std::string dir = run_dir("swap");
  const auto s = hilnet_run("bearing_swap_run.yaml", dir);
  ASSERT_EQ(s["mode"], "lockstep");
  // Exactly one hand-over, lead-lag (id 1) to sliding (id 2), at the swap
  // sample t = 0.5 s (+ d), with no sample left unanswered in between.
  ASSERT_EQ(s["takeovers"].size(), 1u) << s["takeovers"].dump();
  const auto& t = s["takeovers"][0];
  EXPECT_EQ(t["from_id"], 1);
  EXPECT_EQ(t["to_id"], 2);
  EXPECT_EQ(t["samples"], 0);
  EXPECT_NEAR(t["t_s"].get<double>(), 0.5 + 30e-6, 1e-9);
  EXPECT_EQ(s["rejected_commands"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["watchdog_trips"], 0);
  const auto sliding = read_json(dir + "/controller_stats_sliding.json");
  const auto leadlag = read_json(dir + "/controller_stats.json");
  EXPECT_EQ(sliding["final_role"], "active");
  EXPECT_GT(sliding["final_strength"].get<int>(), 10);  // raised above the lead-lag's for the hand-over
  EXPECT_EQ(leadlag["final_role"], "standby");
  EXPECT_EQ(sliding["takeovers"], 1);
  // The shadow published nothing before the swap: about half the run's samples.
  EXPECT_NEAR(sliding["published"].get<double>(), 2500, 5);
}

TEST(SwapLoop, ASecondControllerNeedsExclusiveOwnership) {
  const Result r = run(kBin + "/hilnet check " + kScenarios + "bearing_swap_run.yaml --set dds.command_qos=plain");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("dds.command_qos"), std::string::npos) << r.output;
  const Result unknown = run(kBin + "/hilnet check " + kScenarios + "bearing_swap_run.yaml --set swaps.0.to=nobody");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.output.find("no controller named 'nobody'"), std::string::npos) << unknown.output;
}

TEST(SwapLoop, HotStandbyTakesOverFromAKilledControllerBeforeTheWatchdog) {
  const auto s = realtime_run_without_host_stall("bearing_failover.yaml", "failover", "");
  ASSERT_TRUE(s.contains("killed_controller_at_s")) << s.dump();
  const double killed = s["killed_controller_at_s"].get<double>();
  // The last hand-over to the standby (id 2) after the kill is the failover.
  const nlohmann::json* failover = nullptr;
  for (const auto& t : s["takeovers"]) {
    if (t["to_id"] == 2 && t["t_s"].get<double>() >= killed) failover = &t;
  }
  ASSERT_NE(failover, nullptr) << s["takeovers"].dump();
  const double samples = (*failover)["samples"].get<double>();
  std::cout << "failover: killed at " << killed << " s, standby in control at " << (*failover)["t_s"] << " s after "
            << samples << " samples without a fresh command\n";
  EXPECT_LT(samples, s["watchdog_timeout_s"].get<double>() * 5000.0);  // well inside the watchdog's 100 samples
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_EQ(s["samples"], 10000);
}
