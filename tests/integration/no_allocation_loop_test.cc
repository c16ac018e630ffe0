// The real-time loops of both processes never allocate, over DDS, with the
// link's delay, a swap, a failover and the watchdog on the path. Every
// process of the run has tests/probes/alloc_probe.cc preloaded: it counts,
// per thread, the malloc family and mmap, munmap, mremap, brk and sbrk (and
// the same as direct syscall()s), in 1 ms bins. The loop threads are picked
// out by their ids (summary.json "threads", role "loop"), so the
// middleware's own threads and the writer threads are not counted; the
// window is the run's sampling, from 50 ms after the plant's first sample
// (the first samples may warm what they touch) to its last.
//
// The counterparts: a shadow whose law builds a std::vector every sample,
// and one that maps a page with a direct mmap system call every sample
// (tests/probes/allocating_law.cc), are both caught on their loop threads.
#include "tests/integration/run_helpers.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <string>

namespace {

using namespace hilnet_it;

const std::string kLibDir = HILNET_LIB_DIR;
constexpr double kWarmUpS = 0.05;

struct LoopAllocations {
  std::string process;
  int tid = 0;
  uint64_t events = 0;             // in the window
  std::map<std::string, uint64_t> by_kind;  // kind: milliseconds with one
  bool table_full = false;         // the probe's bins ran out: events after them unseen
  // The milliseconds of the window with at least one call of this kind.
  uint64_t kind_bins(const std::string& kind) const {
    const auto it = by_kind.find(kind);
    return it == by_kind.end() ? 0 : it->second;
  }
};

// Runs `scenario` (a shipped one by its name, or a path) with the probe preloaded into every process of the run.
// Run again (up to three times) only after an unscheduled watchdog trip the
// stall detector proves the host's: the path under test is then not the one run.
nlohmann::json probed_run(const std::string& scenario, const std::string& dir, const std::string& sets) {
  nlohmann::json s;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::string probe_dir = dir + "_probe";
    fs::remove_all(probe_dir);
    fs::remove_all(dir);
    fs::create_directories(probe_dir);
    const Result r = run("HILNET_ALLOC_PROBE_DIR=" + probe_dir + " LD_PRELOAD=" + kLibDir + "/libhilnet_alloc_probe.so " + kBin +
                         "/hilnet run " + scenario_path(scenario) + " --out " + dir + " " + sets);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    s = read_json(dir + "/summary.json");
    const std::string proof = sets.find("kill_controller_at_s") == std::string::npos ? host_stall_proof(s) : "";
    if (proof.empty() || attempt == 2) break;
    note_retry(proof);
  }
  return s;
}

// Each loop thread's allocations inside the run's sampling window, from the
// probe's files; a process without a file (killed: it ran no exit handler)
// is listed with tid 0.
std::vector<LoopAllocations> loop_allocations(const std::string& dir, const nlohmann::json& s) {
  const auto plant_stats = read_json(dir + "/plant_stats.json");
  const int64_t t0_ns = plant_stats["t0_monotonic_ns"].get<int64_t>();
  const int64_t end_ns = t0_ns + static_cast<int64_t>(s["samples"].get<double>() / s["sample_rate_hz"].get<double>() * 1e9);
  std::vector<LoopAllocations> out;
  for (const auto& process : s["threads"]) {
    const std::string path = dir + "_probe/alloc_" + std::to_string(process["pid"].get<int>()) + ".json";
    if (!fs::exists(path)) {
      out.push_back({process["process"].get<std::string>()});
      continue;
    }
    const auto probe = read_json(path);
    EXPECT_EQ(probe["lost_threads"], 0) << path;
    const int64_t bin_ns = probe["bin_ns"].get<int64_t>();
    // Whole bins inside the window only.
    const int64_t first_bin = (t0_ns + static_cast<int64_t>(kWarmUpS * 1e9)) / bin_ns + 1, last_bin = end_ns / bin_ns - 1;
    for (const auto& thread : process["threads"]) {
      if (thread["role"] != "loop") continue;
      LoopAllocations a{process["process"].get<std::string>(), thread["tid"].get<int>()};
      for (const auto& t : probe["threads"]) {
        if (t["tid"] != a.tid) continue;
        a.table_full = t["bins_full"].get<bool>() && t["last_ns"].get<int64_t>() / bin_ns >= first_bin;
        for (const auto& bin : t["bins"]) {
          const int64_t at = bin[0].get<int64_t>();
          if (at < first_bin || at > last_bin) continue;
          a.events += bin[1].get<uint64_t>();
          for (std::size_t k = 0; k < probe["kinds"].size(); ++k) {
            if (bin[2].get<uint32_t>() & (1u << k)) ++a.by_kind[probe["kinds"][k].get<std::string>()];
          }
        }
      }
      out.push_back(a);
    }
  }
  return out;
}

std::string said(const LoopAllocations& a) {
  std::string s = a.process + " loop thread " + std::to_string(a.tid) + ": " + std::to_string(a.events) + " allocations in the window";
  for (const auto& [kind, bins] : a.by_kind) s += ", " + kind + " in " + std::to_string(bins) + " ms";
  return s + (a.table_full ? " (the probe's table filled up)" : "");
}

// The loops of every process that ended by itself allocate nothing, the
// plant's always among them; those a fault killed (`killed` of them, no more)
// are named.
void expect_no_loop_allocation(const std::string& dir, const nlohmann::json& s, int killed) {
  int without_file = 0;
  bool plant_checked = false;
  for (const auto& a : loop_allocations(dir, s)) {
    if (a.tid == 0) {
      ++without_file;
      std::cout << a.process << ": killed, no probe file\n";
      continue;
    }
    plant_checked = plant_checked || a.process == "plant";
    std::cout << said(a) << "\n";
    EXPECT_EQ(a.events, 0u) << said(a);
    EXPECT_FALSE(a.table_full) << said(a);
  }
  EXPECT_EQ(without_file, killed);
  EXPECT_TRUE(plant_checked);
}

TEST(NoAllocationLoop, ASwapThroughADelayedLinkAllocatesOnNoLoopThread) {
  const std::string dir = run_dir("noalloc_swap");
  const auto s = probed_run("bearing_swap_run.yaml", dir, "--set mode=realtime --set link.delay_us=100");
  ASSERT_EQ(s["mode"], "realtime");
  // The swap was made (in real time a stalled owner may also fail over and
  // back: more takeovers than the swap's one, each on the path too).
  EXPECT_EQ(s["swaps"]["honoured"], 1) << s["takeovers"].dump();
  expect_no_loop_allocation(dir, s, 0);
}

TEST(NoAllocationLoop, AFailoverToTheStandbyAllocatesOnNoLoopThread) {
  const std::string dir = run_dir("noalloc_failover");
  const auto s = probed_run("bearing_failover.yaml", dir, "");
  EXPECT_GE(s["handovers"]["failovers"].get<int>(), 1) << s["takeovers"].dump();
  expect_no_loop_allocation(dir, s, 1);
}

TEST(NoAllocationLoop, AWatchdogTripAllocatesOnNoLoopThread) {
  const std::string dir = run_dir("noalloc_watchdog");
  const auto s = probed_run("bearing_step.yaml", dir, "--set duration_s=2 --set faults.kill_controller_at_s=1.0");
  EXPECT_EQ(s["watchdog_trips"], 1);
  expect_no_loop_allocation(dir, s, 1);
}

// The counterparts, in one run: two shadows beside the lead-lag, one building
// a std::vector every sample, one mapping a page with a direct mmap system
// call every sample. Both are caught; the plant's and the owner's loops stay
// clean beside them.
TEST(NoAllocationLoop, AVectorPerSampleAndADirectMmapOnTheLoopThreadAreCaught) {
  const std::string dir = run_dir("noalloc_counterparts");
  fs::create_directories(dir + "_laws");
  for (const char* how : {"vector", "mmap"}) {
    std::ofstream(dir + "_laws/" + how + ".yaml") << "type: plugin\nname: allocating_" << how << "\nsample_rate_hz: 5000\nlibrary: "
                                                 << kLibDir << "/libhilnet_allocating_law.so\nparams:\n  allocate: " << how << "\n";
  }
  std::ofstream(dir + "_laws/bearing_step_shadows.yaml")
      << file_text(kScenarios + "bearing_step.yaml") << "extra_controllers:\n"
      << "  - {controller: " << dir << "_laws/vector.yaml, name: vector, role: shadow, strength: 3}\n"
      << "  - {controller: " << dir << "_laws/mmap.yaml, name: mmap, role: shadow, strength: 2}\n";
  const auto s = probed_run(dir + "_laws/bearing_step_shadows.yaml", dir, "--set duration_s=2");
  ASSERT_EQ(s["threads"].size(), 4u) << s["threads"].dump();
  std::map<std::string, LoopAllocations> by_process;
  for (const auto& a : loop_allocations(dir, s)) {
    std::cout << said(a) << "\n";
    by_process[a.process] = a;
  }
  ASSERT_TRUE(by_process.count("controller vector") && by_process.count("controller mmap")) << s["threads"].dump();
  const auto& vector = by_process["controller vector"];
  EXPECT_GT(vector.events, 1000u) << said(vector);  // about one per sample: 9750 in the window
  EXPECT_GT(vector.kind_bins("malloc"), 0u) << said(vector);
  const auto& mmap = by_process["controller mmap"];
  EXPECT_GT(mmap.kind_bins("mmap"), 1000u) << said(mmap);  // one or more in nearly every millisecond
  EXPECT_GT(mmap.kind_bins("munmap"), 1000u) << said(mmap);
  EXPECT_EQ(by_process["plant"].events, 0u) << said(by_process["plant"]);
  EXPECT_EQ(by_process["controller leadlag_3_12"].events, 0u) << said(by_process["controller leadlag_3_12"]);
}

}  // namespace
