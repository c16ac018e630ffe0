// A controller that dies of anything, from outside the run (not the
// scenario's own scheduled fault), leaves the report, a safe plant and a
// clean machine: summary.json and its report written, the plant's watchdog
// in its safe state and logged, no process of the run and nothing it made
// in /dev/shm left behind.
#include "run_helpers.h"

#include <signal.h>

#include <chrono>
#include <fstream>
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

// A memory cgroup (v1: this machine's PID 1 is not systemd) with a limit,
// removed again when the test is done with it.
class MemoryCgroup {
 public:
  explicit MemoryCgroup(const std::string& name) : path_("/sys/fs/cgroup/memory/" + name) { fs::create_directories(path_); }
  ~MemoryCgroup() {
    for (int i = 0; i < 100 && ::rmdir(path_.c_str()) != 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  void limit(uint64_t bytes) const { std::ofstream(path_ + "/memory.limit_in_bytes") << bytes; }
  bool add(pid_t pid) const {
    std::ofstream procs(path_ + "/cgroup.procs");
    procs << pid;
    procs.flush();
    return procs.good();
  }
  // The kernel's count of its OOM kills in this group (memory.oom_control).
  int oom_kills() const {
    std::ifstream in(path_ + "/memory.oom_control");
    std::string key;
    for (long value = 0; in >> key >> value;) {
      if (key == "oom_kill") return static_cast<int>(value);
    }
    return -1;
  }

 private:
  std::string path_;
};

// The owner runs a law that, from 1.0 s of emulated time on, leaks 16 MiB
// every sample (tests/probes/allocating_law.cc) in a memory cgroup limited to
// 256 MiB more than it had: the kernel's OOM killer ends it.
TEST(DeadController, AnOutOfMemoryKillLeavesTheReportASafePlantAndNothingBehind) {
  if (!fs::exists("/sys/fs/cgroup/memory/cgroup.procs")) GTEST_SKIP() << "no cgroup v1 memory controller here";
  const std::string dir = run_dir("oom_kill");
  fs::create_directories(dir + "_files");
  std::ofstream(dir + "_files/leaking_law.yaml") << "type: plugin\nname: leaking\nsample_rate_hz: 5000\nlibrary: " << HILNET_LIB_DIR
                                                  << "/libhilnet_allocating_law.so\nparams: {allocate: grow, grow_from_s: 1.0, "
                                                     "grow_bytes_per_step: 16777216}\n";
  std::string scenario = file_text(kScenarios + "bearing_step.yaml");
  const std::string owner = "controller: leadlag_3_12";
  ASSERT_NE(scenario.find(owner), std::string::npos);
  scenario.replace(scenario.find(owner), owner.size(), "controller: " + dir + "_files/leaking_law.yaml");
  std::ofstream(dir + "_files/bearing_step_leaking.yaml") << scenario;
  const std::set<std::string> shm_before = shm_entries();
  const MemoryCgroup group("hilnet_oom_" + std::to_string(::getpid()));
  BackgroundRun r(dir + "_files/bearing_step_leaking.yaml", dir, "--outputs summary --set duration_s=2");
  ASSERT_TRUE(r.wait_started(0.0));
  const pid_t controller = pid_in_run("controller_client", dir, " --slot 0");
  ASSERT_GT(controller, 0);
  // v1 charges a group only with what its processes allocate once in it.
  group.limit(256u << 20);
  ASSERT_TRUE(group.add(controller));
  const nlohmann::json s = r.finish();
  std::cout << "OOM kills in the group: " << group.oom_kills() << "; watchdog tripped at " << s["watchdog_trip_s"] << " s\n";
  expect_clean_end(dir, s, shm_before);
  EXPECT_EQ(s["controllers_lost"][0]["exit_code"], -SIGKILL);
  EXPECT_EQ(group.oom_kills(), 1);
  EXPECT_GE(s["watchdog_trip_s"].get<double>(), 1.0);  // it held the plant until it leaked
}

}  // namespace
}  // namespace hilnet_it
