#include "deploy/cli/stall_detector.h"

#include "analysis/stall_attribution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace hilnet {

namespace {
// How often each canary wakes. Waking every loop period (200 us at 5 kHz)
// cost the loop itself here: bearing_step.yaml's misses went from 0.4-0.8 %
// to 1.0-1.2 % with the canaries alone and to 1.7-2.2 % with the run-delay
// sampler beside them (a wake on this hypervisor is an address-space switch
// into another process). Every 2 ms they cost nothing measurable (0.67-0.78 %
// against 0.37-0.83 % in the same series), and a stall shorter than that is
// below what matters here: a watchdog trip takes 20 ms.
constexpr int64_t kCanaryPeriodNs = 2'000'000;
// A canary wake later than this is a gap. Timed wakes of a SCHED_FIFO thread
// in this kind of VM come 10-60 us late; 100 us is clear of that.
constexpr int64_t kCanaryThresholdNs = 100'000;
// Run delay and CPU pressure read every 5 ms, below the canaries and above
// every loop: read every millisecond they cost the loop 0.2-0.4 % misses
// more; every 5 ms 0.40-0.53 % against 0.35-0.43 % without the detector in
// the same series (p99 +20 us).
constexpr int64_t kSamplerPeriodNs = 5'000'000;
constexpr int kSamplerPriority = 98;
}  // namespace

RunStallDetector::RunStallDetector(double period_s, double duration_s)
    : period_ns_(std::llround(period_s * 1e9)),
      duration_s_(duration_s),
      canaries_(kCanaryPeriodNs, kCanaryThresholdNs) {}

void RunStallDetector::watch(std::vector<WatchedThread> loop_threads) {
  sampler_ = std::make_unique<ThreadSchedSampler>(std::move(loop_threads), kSamplerPeriodNs, kSamplerPriority, duration_s_ + 60.0);
}

nlohmann::json RunStallDetector::finish(const std::string& plant_stats_path) {
  canaries_.stop();
  if (sampler_) sampler_->stop();
  std::ifstream in(plant_stats_path);
  const nlohmann::json plant = nlohmann::json::parse(in, nullptr, false);
  if (plant.is_discarded() || !plant.contains("late_samples")) return nullptr;
  StallInputs inputs;
  inputs.period_ns = period_ns_;
  try {
    const nlohmann::json& late = plant["late_samples"];
    const std::size_t n = std::min({late.at("seq").size(), late.at("at_monotonic_ns").size(), late.at("latency_ns").size()});
    inputs.late_samples.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      inputs.late_samples.push_back({late["seq"][i].get<uint64_t>(), late["at_monotonic_ns"][i].get<int64_t>(),
                                     late["latency_ns"][i].get<int64_t>()});
    }
    if (plant.contains("watchdog_trip_monotonic_ns")) {
      inputs.trips.push_back({plant.at("last_valid_command_monotonic_ns").get<int64_t>(), plant["watchdog_trip_monotonic_ns"].get<int64_t>()});
    }
  } catch (const nlohmann::json::exception& e) {
    // Not the plant's record as it writes it: no verdicts rather than wrong ones.
    std::fprintf(stderr, "hilnet run: warning: %s: late_samples unreadable (%s); misses not attributed\n", plant_stats_path.c_str(),
                 e.what());
    return nullptr;
  }
  inputs.canary_gaps = canaries_.gaps();
  inputs.canary_cpus = canaries_.cpus();
  inputs.canary_resolution_ns = canaries_.resolution_ns();
  inputs.canaries_realtime = canaries_.all_realtime();
  if (sampler_) {
    inputs.loop_threads = sampler_->threads();
    inputs.cpu_pressure = sampler_->cpu_pressure();
  }
  const StallAttribution a = attribute_stalls(inputs);
  nlohmann::json j = stall_attribution_json(inputs, a);
  j["detector"]["sampler_realtime"] = sampler_ && sampler_->realtime();
  j["detector"]["canary_period_us"] = static_cast<double>(canaries_.period_ns()) * 1e-3;
  return j;
}

}  // namespace hilnet
