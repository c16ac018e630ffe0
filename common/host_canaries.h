// The host-stall detector's witnesses: one canary thread per CPU, pinned
// there at the highest SCHED_FIFO priority, waking every period and
// recording each wake that came later than it asked by more than a
// threshold. Nothing on this machine outranks a canary, so a canary that
// did not run was kept off its CPU by the host itself (a hypervisor taking
// the vCPU, an interrupt storm, a real-time hog of the same priority), not
// by any process's scheduling. Not real-time safe to build or stop; the
// canaries themselves never allocate.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace hilnet {

// A stretch of time a canary wanted to run and did not, CLOCK_MONOTONIC.
struct CanaryGap {
  int cpu = 0;
  int64_t start_ns = 0;   // when it asked to wake
  int64_t length_ns = 0;  // how much later it woke
};

// What one canary was granted and saw.
struct CanaryCpu {
  int cpu = 0;
  bool realtime = false;  // SCHED_FIFO granted; otherwise its gaps mean little
  int priority = 0;
  bool pinned = false;
  uint64_t wakes = 0;
  int64_t max_gap_ns = 0;
  uint64_t gaps_dropped = 0;  // beyond the record's capacity
};

class HostCanaries {
 public:
  // Starts one canary per CPU this process may run on. period_ns: how often
  // each wakes; threshold_ns: a later wake than this is a gap.
  HostCanaries(int64_t period_ns, int64_t threshold_ns);
  ~HostCanaries();
  HostCanaries(const HostCanaries&) = delete;
  HostCanaries& operator=(const HostCanaries&) = delete;

  // Stops and joins the canaries; their records are final after this.
  void stop();
  std::vector<CanaryGap> gaps() const;  // every CPU's, in time order
  std::vector<CanaryCpu> cpus() const;
  int64_t period_ns() const noexcept { return period_ns_; }
  int64_t threshold_ns() const noexcept { return threshold_ns_; }
  // The shortest stall the canaries are sure to see: one that falls between
  // two wakes, or makes a wake less than the threshold late, goes unnoticed.
  int64_t resolution_ns() const noexcept { return period_ns_ + threshold_ns_; }
  // Whether every canary got SCHED_FIFO on its own CPU: only then is a gap
  // the host's, on that CPU.
  bool all_realtime() const;

 private:
  struct Canary {
    CanaryCpu info;
    std::vector<CanaryGap> gaps;  // reserved before the thread starts
    std::thread thread;
  };
  void run(Canary& c) noexcept;

  int64_t period_ns_;
  int64_t threshold_ns_;
  std::atomic<bool> stop_{false};
  std::vector<Canary> canaries_;
  bool stopped_ = false;
};

}  // namespace hilnet
