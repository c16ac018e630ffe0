// The emulated link: seeded delays, jitter and loss on both paths, as the
// plant's loop applies them (lockstep, in process), and the delay line the
// real-time loop holds packets in.
#include "tests/unit/expect_error.h"
#include "analysis/samples_table.h"
#include "controller_client/c2d.h"
#include "run/inprocess_run.h"
#include "run/scenario.h"
#include "transport/link_emulator.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

TEST(LinkPath, SameSeedSameDelaysAndJitterStaysInItsBand) {
  LinkPathSettings s;
  s.delay_s = 100e-6;
  s.jitter_s = 40e-6;
  LinkPath a(s, 7), b(s, 7), c(s, 8);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double da = a.delay_s(), db = b.delay_s();
    EXPECT_EQ(da, db);
    EXPECT_GE(da, 60e-6 - 1e-12);
    EXPECT_LE(da, 140e-6 + 1e-12);
    differs |= c.delay_s() != da;
  }
  EXPECT_TRUE(differs);
}

TEST(LinkPath, LossRateAndNormalJitterHaveTheirConfiguredStatistics) {
  LinkPathSettings s;
  s.delay_s = 200e-6;
  s.jitter_s = 20e-6;
  s.jitter = LinkPathSettings::Jitter::kNormal;
  s.loss = 0.1;
  LinkPath p(s, 3);
  const int n = 100000;
  int lost = 0;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    lost += p.lose() ? 1 : 0;
    const double d = p.delay_s();
    sum += d;
    sum2 += d * d;
  }
  EXPECT_NEAR(static_cast<double>(lost) / n, 0.1, 0.005);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 200e-6, 0.5e-6);
  EXPECT_NEAR(sd, 20e-6, 0.5e-6);
}

TEST(LinkPath, EmpiricalJitterDrawsOnlyTheGivenLatencies) {
  LinkPathSettings s;
  s.delay_s = 10e-6;
  s.jitter = LinkPathSettings::Jitter::kEmpirical;
  s.empirical_s = {50e-6, 80e-6, 400e-6};
  LinkPath p(s, 1);
  std::array<int, 3> seen{};
  for (int i = 0; i < 3000; ++i) {
    const double d = p.delay_s();
    const auto it = std::find_if(s.empirical_s.begin(), s.empirical_s.end(), [&](double e) { return std::fabs(e + 10e-6 - d) < 1e-12; });
    ASSERT_NE(it, s.empirical_s.end()) << d;
    ++seen[static_cast<std::size_t>(it - s.empirical_s.begin())];
  }
  for (int k : seen) EXPECT_GT(k, 800);
  EXPECT_NEAR(s.mean_delay_s(), 10e-6 + 530e-6 / 3, 1e-12);
}

TEST(DelayLine, ReleasesInDueOrderAndRefusesWhenFull) {
  DelayLine<int, 4> line;
  EXPECT_TRUE(line.push(300, 3));
  EXPECT_TRUE(line.push(100, 1));
  EXPECT_TRUE(line.push(200, 2));
  EXPECT_TRUE(line.push(400, 4));
  EXPECT_FALSE(line.push(50, 0));
  EXPECT_EQ(line.next_due_ns(), 100);
  EXPECT_FALSE(line.due(99));
  std::vector<int> out;
  while (line.due(1000)) out.push_back(line.pop());
  EXPECT_EQ(out, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(line.next_due_ns(), std::numeric_limits<int64_t>::max());
}

// A lockstep run in process with the link configured: what the plant logs.
struct LinkRun {
  nlohmann::json stats;
  std::vector<double> latency_us;
};

LinkRun run_with(const std::vector<std::string>& sets) {
  const std::string dir = (fs::temp_directory_path() / ("hilnet_link_" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  std::vector<std::string> all{"mode=inprocess", "duration_s=1.0"};
  all.insert(all.end(), sets.begin(), sets.end());
  const Scenario s = load_scenario(source_dir() + "/deploy/scenarios/bearing_step_lockstep.yaml", all);
  run_inprocess(s, dir, true);
  LinkRun r;
  std::ifstream in(dir + "/plant_stats.json");
  r.stats = nlohmann::json::parse(in);
  // The table must outlive the loop: a range-for over a column of a
  // temporary reads freed memory (it once compared garbage here).
  const SamplesTable table = read_samples_csv(dir + "/samples.csv");
  for (double l : table.column("latency_us")) {
    if (!std::isnan(l)) r.latency_us.push_back(l);
  }
  fs::remove_all(dir);
  return r;
}

TEST(LinkEmulation, LockstepLatencyIsComputationPlusBothPathsDelays) {
  const LinkRun r = run_with({"link.delay_us=120", "link.measurement.delay_us=50"});
  ASSERT_FALSE(r.latency_us.empty());
  for (double l : r.latency_us) ASSERT_NEAR(l, 30 + 50 + 120, 1e-3);
  EXPECT_FALSE(r.stats["contact"].get<bool>());
}

TEST(LinkEmulation, JitterSpreadsTheLatencyAndOvertakenCommandsAreDroppedAsStale) {
  const LinkRun r = run_with({"link.delay_us=300", "link.jitter_us=250", "link.seed=5"});
  const auto [lo, hi] = std::minmax_element(r.latency_us.begin(), r.latency_us.end());
  EXPECT_GE(*lo, 30 + 50 - 1e-6);
  EXPECT_LE(*hi, 30 + 550 + 1e-6);
  EXPECT_GT(*hi - *lo, 400.0);
  const double mean = std::accumulate(r.latency_us.begin(), r.latency_us.end(), 0.0) / static_cast<double>(r.latency_us.size());
  // Jitter of +-250 us at T = 200 us reorders answers: the plant applies the
  // newest and counts the overtaken ones. Those are the slow ones, so what is
  // applied is faster on average than the link's mean of 330 us.
  EXPECT_LT(mean, 320.0);
  EXPECT_GT(mean, 250.0);
  EXPECT_GT(r.stats["stale_commands"].get<int>(), 100);
  // The same seed gives the same run.
  EXPECT_EQ(run_with({"link.delay_us=300", "link.jitter_us=250", "link.seed=5"}).latency_us, r.latency_us);
}

TEST(LinkEmulation, LostPacketsAreCountedAndTheirSamplesGoUnanswered) {
  const LinkRun r = run_with({"link.loss=0.05", "link.measurement.loss=0.05"});
  const double samples = r.stats["samples"].get<double>();
  const double lost_c = r.stats["link_lost_commands"].get<double>(), lost_m = r.stats["link_lost_measurements"].get<double>();
  EXPECT_NEAR(lost_m / samples, 0.05, 0.015);
  EXPECT_NEAR(lost_c / (samples - lost_m), 0.05, 0.015);
  EXPECT_EQ(static_cast<double>(r.latency_us.size()), samples - lost_c - lost_m);
  EXPECT_FALSE(r.stats["contact"].get<bool>());  // 5 % each way: the loop holds
}

TEST(LinkEmulation, BadLinkSettingsFailBeforeAnythingRuns) {
  const std::string scenario = source_dir() + "/deploy/scenarios/bearing_step_lockstep.yaml";
  EXPECT_ERROR(load_scenario(scenario, {"link.loss=1.5"}), ConfigError, "link.loss: value 1.5 is out of range");
  EXPECT_ERROR(load_scenario(scenario, {"link.jitter=gaussian"}), ConfigError, "link.jitter: ");
  EXPECT_ERROR(load_scenario(scenario, {"link.jitter=empirical"}), ConfigError, "empirical");
  EXPECT_ERROR(load_scenario(scenario, {"link.delay_us=-1"}), ConfigError, "link.delay_us: value -1 is out of range");
  EXPECT_ERROR(load_scenario(scenario, {"link.empirical_file=/nonexistent/samples.csv", "link.jitter=empirical"}), ConfigError, "/nonexistent/samples.csv");
  EXPECT_ERROR(load_scenario(scenario, {"link.delay_ms=1"}), ConfigError, "link.delay_ms: unknown key");
}

// The modified z-transform: a delay of one whole sample is z^-1 exactly, and
// the response is continuous as the fractional delay approaches a sample.
TEST(ZohDelayedResponse, WholeSampleIsZInverseAndFractionsAreContinuous) {
  design::StateSpace g;  // 1 / (s^2 + 2 s + 100)
  g.A = Eigen::MatrixXd{{0, 1}, {-100, -2}};
  g.B = Eigen::MatrixXd{{0}, {1}};
  g.C = Eigen::MatrixXd{{1, 0}};
  g.D = Eigen::MatrixXd::Zero(1, 1);
  const double T = 2e-3, w = 30.0;
  const std::complex<double> z = std::exp(std::complex<double>(0, w * T));
  const auto d0 = design::zoh_delayed_response(g, T, 0.0, w);
  const design::StateSpace d = design::c2d_zoh(g, T);
  const Eigen::MatrixXcd x = (z * Eigen::MatrixXcd::Identity(2, 2) - d.A.cast<std::complex<double>>()).partialPivLu().solve(d.B.cast<std::complex<double>>());
  EXPECT_LT(std::abs(d0 - (d.C.cast<std::complex<double>>() * x)(0, 0)), 1e-12);
  EXPECT_LT(std::abs(design::zoh_delayed_response(g, T, T, w) - d0 / z), 1e-12);
  EXPECT_LT(std::abs(design::zoh_delayed_response(g, T, T * (1 - 1e-9), w) - d0 / z), 1e-8);
  // A small delay tau takes about w tau of phase (and nothing of the magnitude).
  const auto dt = design::zoh_delayed_response(g, T, 1e-4, w);
  EXPECT_NEAR(std::arg(d0) - std::arg(dt), w * 1e-4, 1e-5);
  EXPECT_NEAR(std::abs(dt), std::abs(d0), 1e-3 * std::abs(d0));
}

}  // namespace
}  // namespace hilnet
