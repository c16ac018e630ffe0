// A controller that dies of anything, from outside the run (not the
// scenario's own scheduled fault), leaves the report, a safe plant and a
// clean machine: summary.json and its report written, the plant's watchdog
// in its safe state and logged, no process of the run and nothing it made
// in /dev/shm left behind.
#include "run_helpers.h"

#include <signal.h>

#include <random>
#include <set>

namespace hilnet_it {
namespace {

std::set<std::string> shm_entries() {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator("/dev/shm")) names.insert(e.path().filename().string());
  return names;
}

// What every death must leave: the report, the plant safe by its watchdog
// and logged, the controller counted as lost, nothing behind.
void expect_clean_end(const std::string& dir, const nlohmann::json& s, const std::set<std::string>& shm_before) {
  ASSERT_TRUE(fs::exists(dir + "/summary.json"));
  const Result report = run(kBin + "/hilnet report " + dir);
  EXPECT_EQ(report.exit_code, 0) << report.output;
  EXPECT_TRUE(fs::exists(dir + "/report.html"));
  EXPECT_EQ(s["watchdog_trips"], 1);
  ASSERT_FALSE(s["transitions"].empty());
  EXPECT_EQ(s["transitions"].back()["to"], "safe");
  EXPECT_EQ(s["controllers_lost"].size(), 1u);
  EXPECT_NE(file_text(dir + "/plant_server.log").find("watchdog tripped"), std::string::npos);
  EXPECT_TRUE(processes_of(dir).empty());
  std::set<std::string> left;
  for (const auto& name : shm_entries()) {
    if (shm_before.count(name) == 0) left.insert(name);
  }
  EXPECT_TRUE(left.empty()) << *left.begin();
  EXPECT_EQ(s["shm_leftovers"], 0);
}

TEST(DeadController, TenExternalKillsAtRandomMomentsEachLeaveTheReportASafePlantAndNothingBehind) {
  std::mt19937 random(std::random_device{}());
  std::uniform_real_distribution<double> moment_s(0.05, 1.4);
  for (int k = 0; k < 10; ++k) {
    const std::string dir = run_dir("external_kill_" + std::to_string(k));
    const std::set<std::string> shm_before = shm_entries();
    BackgroundRun r("bearing_step.yaml", dir, "--outputs summary --set duration_s=1.5");
    const double at_s = moment_s(random);
    ASSERT_TRUE(r.wait_started(at_s));
    const pid_t controller = pid_in_run("controller_client", dir, " --slot 0");
    ASSERT_GT(controller, 0);
    ::kill(controller, SIGKILL);
    std::cout << "kill " << k << ": SIGKILL at " << at_s << " s\n";
    const nlohmann::json s = r.finish();
    expect_clean_end(dir, s, shm_before);
    EXPECT_EQ(s["controllers_lost"][0]["exit_code"], -SIGKILL);
  }
}

TEST(DeadController, AControllerStoppedPastTheWatchdogIsKilledAfterThePlantEndsAndTheRunReports) {
  const std::string dir = run_dir("stopped_controller");
  const std::set<std::string> shm_before = shm_entries();
  BackgroundRun r("bearing_step.yaml", dir, "--outputs summary --set duration_s=1.5");
  ASSERT_TRUE(r.wait_started(0.5));
  const pid_t controller = pid_in_run("controller_client", dir, " --slot 0");
  ASSERT_GT(controller, 0);
  ::kill(controller, SIGSTOP);  // never continued
  const nlohmann::json s = r.finish();
  expect_clean_end(dir, s, shm_before);
  EXPECT_EQ(s["stalls"]["trips_by_cause"]["product"], 1);  // no canary saw the host take it
}

}  // namespace
}  // namespace hilnet_it
