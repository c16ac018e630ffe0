// The host-stall detector around one real-time run: canaries on every CPU
// from before the plant starts until it ends, the loop threads' run delay
// sampled from outside, and at the end each deadline miss and watchdog trip
// of the plant's record attributed (analysis/stall_attribution.h). Not
// real-time safe; the processes it watches pay nothing for it.
#pragma once

#include "common/host_canaries.h"
#include "common/thread_sched_sampler.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hilnet {

class RunStallDetector {
 public:
  // period_s: the loop's sample period; duration_s: the run's.
  RunStallDetector(double period_s, double duration_s);
  // The loop threads whose stalls make misses: the plant's and the
  // controllers' that own it at the start (a standby's or a shadow's stall
  // costs the plant nothing), each its process's main thread.
  void watch(std::vector<WatchedThread> loop_threads);
  // Stops both and attributes what plant_stats.json lists; null when the
  // plant wrote no record of a real-time loop.
  nlohmann::json finish(const std::string& plant_stats_path);

 private:
  int64_t period_ns_;
  double duration_s_;
  HostCanaries canaries_;
  std::unique_ptr<ThreadSchedSampler> sampler_;
};

}  // namespace hilnet
