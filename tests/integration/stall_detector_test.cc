// The host-stall detector tells the three kinds of stall apart in a real
// run of the bearing at 5 kHz over Fast DDS, the controller's loop pinned to
// the last CPU (analysis/stall_attribution.h):
//   - the controller stopped (SIGSTOP) for 100 ms: as far as the canaries can
//     see, the product's (nothing else wanted that CPU);
//   - a SCHED_FIFO-99 hog on the controller's CPU for 100 ms: the host's
//     (nothing of ours can outrank it; the canary there could not run);
//   - ordinary hogs on the controller's CPU beside its ordinary-priority
//     loop: the scheduler's (the loop waited runnable).
#include "run_helpers.h"

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/types.h>

#include <ctime>
#include <functional>
#include <vector>

namespace hilnet_it {
namespace {

int last_cpu() { return static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN)) - 1; }

// A child that spins on `cpu` for `seconds`, as SCHED_FIFO at `fifo_priority`
// (0: an ordinary process), then exits.
pid_t spin_on(int cpu, int fifo_priority, double seconds) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  ::sched_setaffinity(0, sizeof(one), &one);
  if (fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = fifo_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0) ::_exit(3);
  }
  timespec start{}, now{};
  ::clock_gettime(CLOCK_MONOTONIC, &start);
  do {
    ::clock_gettime(CLOCK_MONOTONIC, &now);
  } while ((now.tv_sec - start.tv_sec) + (now.tv_nsec - start.tv_nsec) * 1e-9 < seconds);
  ::_exit(0);
}

int exit_status(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kSets = " --outputs summary --set duration_s=2.0 --set realtime.controller_thread.cpu=" + std::to_string(last_cpu());

void print_stalls(const nlohmann::json& s) {
  std::cout << "misses " << s["deadline_misses"] << ", trips " << s["watchdog_trips"] << "; by cause: misses "
            << s["stalls"]["misses_by_cause"] << ", trips " << s["stalls"]["trips_by_cause"] << "\n";
  for (const auto& e : s["stalls"]["episodes"]) {
    if (e["stall_us"].get<double>() > 5000) std::cout << "  episode " << e << "\n";
  }
}

// A run with `fault` done to it 1 s after the plant started; what it reported.
nlohmann::json run_with_fault(const std::string& name, const std::function<void(const std::string& dir)>& fault,
                              const std::string& more_sets = "") {
  const std::string dir = run_dir(name);
  BackgroundRun r("bearing_step.yaml", dir, kSets + more_sets);
  EXPECT_TRUE(r.wait_started(1.0));
  fault(dir);
  const nlohmann::json s = r.finish();
  print_stalls(s);
  return s;
}

// The run's first controller (the owner) stopped for 100 ms, then continued.
void stop_controller_for_100_ms(const std::string& dir) {
  const pid_t controller = pid_in_run("controller_client", dir, " --slot 0");
  ASSERT_GT(controller, 0);
  ::kill(controller, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(controller, SIGCONT);
}

TEST(StallDetector, AStoppedControllerIsTheProductsAsTheCanariesSeeIt) {
  const nlohmann::json s = run_with_fault("stall_sigstop", stop_controller_for_100_ms);
  ASSERT_EQ(s["watchdog_trips"], 1);
  EXPECT_EQ(s["stalls"]["trips_by_cause"]["product"], 1);
}

TEST(StallDetector, ARealTimeHogOnTheControllersCpuIsTheHosts) {
  const nlohmann::json s = run_with_fault("stall_rt_hog", [](const std::string&) {
    const pid_t hog = spin_on(last_cpu(), sched_get_priority_max(SCHED_FIFO), 0.1);
    ASSERT_EQ(exit_status(hog), 0) << "SCHED_FIFO refused";
  });
  ASSERT_EQ(s["watchdog_trips"], 1);
  EXPECT_EQ(s["stalls"]["trips_by_cause"]["host"], 1);
}

TEST(StallDetector, OrdinaryHogsBesideAnOrdinaryLoopAreTheSchedulers) {
  const std::string dir = run_dir("stall_ordinary_hogs");
  BackgroundRun r("bearing_step.yaml", dir, kSets);
  ASSERT_TRUE(r.wait_started(0.6));
  std::vector<pid_t> hogs;
  for (int i = 0; i < 4; ++i) hogs.push_back(spin_on(last_cpu(), 0, 1.0));
  for (pid_t h : hogs) EXPECT_EQ(exit_status(h), 0);
  const nlohmann::json s = r.finish();
  print_stalls(s);
  const nlohmann::json& misses = s["stalls"]["misses_by_cause"];
  const uint64_t scheduler = misses["scheduler"], total = s["deadline_misses"];
  // The hogs' second is half the run: most misses come from it, and they
  // are the scheduler's; none is the host's to that extent.
  EXPECT_GT(total, 0u);
  EXPECT_GT(scheduler, total / 2);
  EXPECT_EQ(s["stalls"]["trips_by_cause"]["product"], 0);
  EXPECT_EQ(s["stalls"]["trips_by_cause"]["host"], 0);
}

}  // namespace
}  // namespace hilnet_it

namespace hilnet_it {
namespace {

// A plant that loses its CPU holds its emulated time (docs/performance.md);
// the run ends on the plant's clock: the controller commands to the plant's
// last sample and the run reports no trip. Forced: the plant stopped five
// times for 100 ms.
TEST(PlantClock, APlantThatHeldItsTimeIsCommandedToItsLastSample) {
  const std::string dir = run_dir("plant_held");
  BackgroundRun r("bearing_step.yaml", dir, "--outputs csv --set duration_s=2.0");
  ASSERT_TRUE(r.wait_started(0.8));
  const pid_t plant = pid_in_run("plant_server", dir);
  ASSERT_GT(plant, 0);
  for (int i = 0; i < 5; ++i) {
    ::kill(plant, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::kill(plant, SIGCONT);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const nlohmann::json s = r.finish();
  ASSERT_TRUE(s.contains("samples")) << "no summary";
  EXPECT_GE(s.value("emulator_paused_s", 0.0), 0.4);
  EXPECT_EQ(s["watchdog_trips"], 0) << s["stalls"].dump();
  EXPECT_EQ(s["samples"], s["samples_planned"]);
  // The controller commanded to the end: nearly every one of the last 100
  // samples answered (one may come too late: the plant ends a period after
  // its last sample, and a late answer is a miss, not silence).
  const auto latency = csv_column(dir + "/samples.csv", "latency_us");
  ASSERT_EQ(latency.size(), 10000u);
  int answered = 0;
  for (std::size_t k = latency.size() - 100; k < latency.size(); ++k) {
    answered += !latency[k].empty() && latency[k].find_first_not_of("0123456789.") == std::string::npos ? 1 : 0;
  }
  EXPECT_GE(answered, 90) << "last cell '" << latency.back() << "'";
}

}  // namespace
}  // namespace hilnet_it

namespace hilnet_it {
namespace {

// Redundancy as the answer to a stall: the owner stopped for 100 ms, which
// trips the watchdog without a standby (StallDetector above), is carried by
// the hot standby on the other CPU; the owner takes the plant back when it
// answers again, and no hand-over is spurious.
TEST(Redundancy, AHotStandbyCarriesThePlantThroughAStalledOwner) {
  const nlohmann::json s = run_with_fault("hot_standby_sigstop", stop_controller_for_100_ms, " --set redundancy=hot_standby");
  std::cout << "hand-overs " << s["handovers"] << ", takeovers " << s["takeovers"] << "\n";
  EXPECT_EQ(s["watchdog_trips"], 0);
  EXPECT_FALSE(s["contact"].get<bool>());
  EXPECT_GE(s["handovers"]["failovers"], 1);
  EXPECT_GE(s["handovers"]["to_stronger"], 1);
  EXPECT_EQ(s["handovers"]["spurious"], 0);
  EXPECT_EQ(s["takeovers"].back()["to_id"], 1);  // the owner has the plant at the end
}

}  // namespace
}  // namespace hilnet_it
