// Helpers of the end-to-end tests: run `hilnet run` and read what it wrote.
#pragma once

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

namespace hilnet_it {

namespace fs = std::filesystem;
const std::string kBin = HILNET_BIN_DIR;
const std::string kScenarios = std::string(HILNET_SOURCE_DIR) + "/deploy/scenarios/";

struct Result {
  int exit_code = -1;
  std::string output;
};

Result run(const std::string& cmd) {
  Result r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  while (p != nullptr && std::fgets(buf.data(), buf.size(), p) != nullptr) r.output += buf.data();
  const int status = p != nullptr ? ::pclose(p) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string run_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hilnet_it_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  return d.string();
}

// A shipped scenario by its file name, or any other by its path.
inline std::string scenario_path(const std::string& scenario) {
  return scenario.find('/') == std::string::npos ? kScenarios + scenario : scenario;
}

nlohmann::json hilnet_run(const std::string& scenario, const std::string& dir, const std::string& sets = "") {
  const Result r = run(kBin + "/hilnet run " + scenario_path(scenario) + " --out " + dir + " " + sets);
  std::cout << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir + "/summary.json");
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// A `hilnet run` in the background, for what a test does to it meanwhile.
class BackgroundRun {
 public:
  BackgroundRun(const std::string& scenario, const std::string& dir, const std::string& sets)
      : dir_(dir), thread_([this, scenario, sets] { result_ = run(kBin + "/hilnet run " + scenario_path(scenario) + " --out " + dir_ + " " + sets); }) {}
  ~BackgroundRun() {
    if (thread_.joinable()) thread_.join();
  }
  // Waits until the plant has started its loop (plant_started.json), then t_s more.
  bool wait_started(double then_s) const {
    for (int i = 0; i < 600 && !fs::exists(dir_ + "/plant_started.json"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::duration<double>(then_s));
    return fs::exists(dir_ + "/plant_started.json");
  }
  nlohmann::json finish() {
    thread_.join();
    std::cout << result_.output;
    EXPECT_EQ(result_.exit_code, 0) << result_.output;
    std::ifstream in(dir_ + "/summary.json");
    return in ? nlohmann::json::parse(in) : nlohmann::json::object();
  }

 private:
  std::string dir_;
  Result result_;
  std::thread thread_;
};

// One column of a CSV file (samples.csv), as the text of each cell.
std::vector<std::string> csv_column(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header, out;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  const auto col = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string c;
    for (std::size_t i = 0; i <= col && std::getline(ls, c, ','); ++i) {
    }
    out.push_back(c);
  }
  return out;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A JSON file the run wrote; an empty object when there is none.
inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// The run's processes (their command lines hold `--out DIR`), with their
// command lines, NULs shown as spaces.
inline std::vector<std::pair<pid_t, std::string>> processes_of(const std::string& dir) {
  std::vector<std::pair<pid_t, std::string>> found;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = file_text(e.path().string() + "/cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(" --out " + dir + " ") != std::string::npos) found.emplace_back(std::stoi(pid), cmdline);
  }
  return found;
}

// The pid of the run's process running the binary `name` (and whose command
// line holds `also`), waiting up to 2 s for it; -1 when none.
inline pid_t pid_in_run(const std::string& name, const std::string& dir, const std::string& also = "") {
  for (int i = 0; i < 100; ++i) {
    for (const auto& [pid, cmdline] : processes_of(dir)) {
      if (cmdline.find("/" + name + " ") != std::string::npos && cmdline.find(also) != std::string::npos) return pid;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

// The running test's name, for the lines ./hilnet test counts.
inline std::string test_name() {
  const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
  return t == nullptr ? std::string("?") : std::string(t->test_suite_name()) + "." + t->name();
}

// A rerun, said where ./hilnet test finds and counts it.
inline void note_retry(const std::string& why) { std::cout << "hilnet-retry: " << test_name() << ": " << why << "\n"; }

// A check skipped because the machine could not give it a meaning (a floor
// out of range), said where ./hilnet test counts it. Never a pass.
inline void note_environment(const std::string& why) { std::cout << "hilnet-env: " << test_name() << ": " << why << "\n"; }

// The stall detector's proof that the run's watchdog trip was the host's
// (summary.json "stalls", analysis/stall_attribution.h): a canary on the
// controller's CPU kept off it for at least half the silence. "" when there
// was no trip or it was not proven the host's (the product's, the
// scheduler's, or beyond what the detector saw): such a run stands.
inline std::string host_stall_proof(const nlohmann::json& s) {
  if (s.value("watchdog_trips", 0) == 0 || !s.contains("stalls")) return "";
  for (const auto& e : s["stalls"]["episodes"]) {
    if (e.value("kind", "") != "watchdog_trip") continue;
    if (e.value("cause", "") != "host") return "";
    std::ostringstream os;
    os << "watchdog trip at " << s.value("watchdog_trip_s", -1.0) << " s after " << e["stall_us"].get<double>() * 1e-3
       << " ms without a command; the canary on CPU " << e["canary_cpu"] << " was kept off it for "
       << e["canary_gap_us"].get<double>() * 1e-3 << " ms of them";
    return os.str();
  }
  return "";
}

// The stall detector's proof that the host took a loop's CPU for at least
// min_stall_s at once, in the 100 ms before `at_ns` (CLOCK_MONOTONIC, the
// failure's time: a contact, a hand-over), up to it; "" when none.
inline std::string host_stall_before(const nlohmann::json& s, int64_t at_ns, double min_stall_s) {
  if (!s.contains("stalls") || at_ns < 0) return "";
  for (const auto& e : s["stalls"]["episodes"]) {
    if (e.value("cause", "") != "host" || e["stall_us"].get<double>() < min_stall_s * 1e6) continue;
    const auto start = e["at_monotonic_ns"].get<int64_t>();
    const auto end = start + static_cast<int64_t>(e["stall_us"].get<double>() * 1e3);
    if (start <= at_ns && end >= at_ns - 100'000'000) {
      return "a host stall of " + std::to_string(e["stall_us"].get<double>() * 1e-3) + " ms just before it: " + e.dump();
    }
  }
  return "";
}

// The stall detector's proof that the host took a loop's CPU for at least
// min_stall_s at once somewhere in the run (its longest such episode); ""
// when none. Not tied to the failure: prefer host_stall_before.
inline std::string host_stall_of_at_least(const nlohmann::json& s, double min_stall_s) {
  if (!s.contains("stalls")) return "";
  double longest_us = 0.0;
  nlohmann::json proof;
  for (const auto& e : s["stalls"]["episodes"]) {
    if (e.value("cause", "") == "host" && e["stall_us"].get<double>() > longest_us) {
      longest_us = e["stall_us"].get<double>();
      proof = e;
    }
  }
  if (longest_us < min_stall_s * 1e6) return "";
  return "a host stall of " + std::to_string(longest_us * 1e-3) + " ms: " + proof.dump();
}

// Whether k_loop misses in n_loop samples are more than `ratio` times a floor
// of k_floor misses in n_floor samples beyond what chance gives: the
// probability, were the loop's rate exactly `ratio` times the floor's, of at
// least k_loop of the k_loop + k_floor misses falling to the loop (two Poisson
// counts, conditioned on their sum, split binomially). A loop and a floor of
// 50-100 misses each vary by 15-20 % from run to run on their own; a plain
// ratio bound fails a sound loop on that, and this does not. A small value
// (below 1e-2) says the loop is at fault: a loop at twice a floor of 100
// misses is, 2.7 times it is by far (1e-6).
inline double chance_of_misses_at_ratio(uint64_t k_loop, uint64_t n_loop, uint64_t k_floor, uint64_t n_floor,
                                         double ratio) {
  const uint64_t n = k_loop + k_floor;
  if (k_loop == 0) return 1.0;
  const double p = ratio * n_loop / (ratio * n_loop + static_cast<double>(n_floor));
  if (p >= 1.0) return 1.0;
  double tail = 0.0;  // P(X >= k_loop), X ~ Binomial(n, p), summed in logs
  for (uint64_t x = k_loop; x <= n; ++x) {
    const double log_term = std::lgamma(n + 1.0) - std::lgamma(x + 1.0) - std::lgamma(n - x + 1.0) +
                            x * std::log(p) + (n - x) * std::log1p(-p);
    tail += std::exp(log_term);
  }
  return std::min(1.0, tail);
}

// A watchdog trip that was not proven the host's, said for the log.
inline std::string trip_verdict(const nlohmann::json& s) {
  if (!s.contains("stalls")) return "no stall detector in this run";
  for (const auto& e : s["stalls"]["episodes"]) {
    if (e.value("kind", "") == "watchdog_trip") return "the detector says " + e.value("cause", std::string("?")) + ": " + e.dump();
  }
  return "no trip episode";
}

// A real-time run on this shared VM can lose a controller process to the host
// for longer than the watchdog's timeout (docs/performance.md, "Watchdog trips
// from controller stalls"); such an attempt says nothing about the loop. Up
// to `attempts` runs; a run is repeated only when the stall detector proved
// its trip the host's (printed as hilnet-retry), and any other run is
// returned as it is, for the test to judge.
inline nlohmann::json realtime_run_without_host_stall(const std::string& scenario, const std::string& name,
                                                      const std::string& sets, int attempts = 3) {
  nlohmann::json s;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    s = hilnet_run(scenario, run_dir(name + "_" + std::to_string(attempt)), sets + " --set mode=realtime");
    if (s.value("watchdog_trips", 1) == 0) break;
    const std::string proof = host_stall_proof(s);
    if (proof.empty()) {
      std::cout << name << " attempt " << attempt << ": watchdog tripped, not proven the host's (" << trip_verdict(s) << ")\n";
      break;
    }
    if (attempt + 1 < attempts) note_retry(proof);
  }
  return s;
}

}  // namespace hilnet_it
