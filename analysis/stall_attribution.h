// Whose fault each deadline miss and watchdog trip of a real-time run was,
// from the host-stall detector's records (common/host_canaries.h,
// common/thread_sched_sampler.h) and the plant's late samples:
//   host:         a canary on a CPU a loop thread was on was kept off it for
//                 at least half the stall the miss needs (nothing outranks a
//                 canary: the CPU itself was taken away), and no loop thread
//                 ran through that gap (a loop spinning at the canaries' own
//                 priority keeps them off too: that is ours);
//   scheduler:    no such gap, but a loop thread waited runnable for at
//                 least half of it, or some task did (CPU pressure: the
//                 middleware's receive threads, which carry the samples,
//                 are not watched one by one);
//   product:      neither: the loop did not ask to run, or ran and was slow;
//   unattributed: neither, and the stall is shorter than the detector sees.
// A record after the fact: nothing in the loop waits for it.
#pragma once

#include "common/host_canaries.h"
#include "common/thread_sched_sampler.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hilnet {

enum class StallCause { kHost, kScheduler, kProduct, kUnattributed };
constexpr std::array<StallCause, 4> kStallCauses{StallCause::kHost, StallCause::kScheduler, StallCause::kProduct,
                                                 StallCause::kUnattributed};
const char* to_string(StallCause c) noexcept;

// A sample whose command was not applied by the next sample.
struct LateSample {
  uint64_t seq = 0;
  int64_t at_ns = 0;       // CLOCK_MONOTONIC when the plant took it
  int64_t latency_ns = -1;  // until its command was applied; -1: never
};

// The plant's watchdog: its last valid command and its trip, CLOCK_MONOTONIC.
struct WatchdogTrip {
  int64_t last_valid_ns = 0;
  int64_t trip_ns = 0;
};

// Consecutive late samples are one stall: the loop lost the CPU once.
struct StallEpisode {
  enum class Kind { kMisses, kTrip } kind = Kind::kMisses;
  uint64_t first_seq = 0;
  uint64_t samples = 0;        // late samples in it (0 for a trip)
  int64_t window_start_ns = 0;  // where its cause may lie
  int64_t window_end_ns = 0;
  int64_t stall_ns = 0;         // how long the loop must have been held up
  StallCause cause = StallCause::kProduct;
  int64_t canary_gap_ns = 0;    // the evidence: the longest overlapping canary gap on a loop CPU
  int canary_cpu = -1;
  int64_t run_delay_ns = 0;     // and the loop threads' run delay over the window
  int64_t cpu_pressure_ns = 0;  // and the time some task waited runnable
  bool loop_held_cpu = false;   // a loop thread ran through the canary's gap (a loop at its priority)
};

struct StallInputs {
  int64_t period_ns = 0;
  std::vector<LateSample> late_samples;  // in seq order
  std::vector<WatchdogTrip> trips;
  std::vector<CanaryGap> canary_gaps;
  std::vector<CanaryCpu> canary_cpus;
  int64_t canary_resolution_ns = 0;
  bool canaries_realtime = false;
  std::vector<WatchedThread> loop_threads;  // the plant's and the controllers' loop threads
  std::vector<SchedSample> cpu_pressure;    // the machine's: any task waiting runnable
};

struct StallAttribution {
  std::array<uint64_t, 4> misses{};  // late samples per cause, in kStallCauses order
  std::array<uint64_t, 4> trips{};
  std::vector<StallEpisode> episodes;
  // Samples from the first trip on: the plant was safe and took no command,
  // a consequence of the trip, not stalls of their own.
  uint64_t misses_after_trip = 0;
  uint64_t miss_count(StallCause c) const noexcept { return misses[static_cast<std::size_t>(c)]; }
  uint64_t trip_count(StallCause c) const noexcept { return trips[static_cast<std::size_t>(c)]; }
};

StallAttribution attribute_stalls(const StallInputs& in);

// The run's stalls.json: counts by cause, the detector's settings and what it
// was granted, and every episode (summary.json keeps the first ones).
nlohmann::json stall_attribution_json(const StallInputs& in, const StallAttribution& a);

}  // namespace hilnet
