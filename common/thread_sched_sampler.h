// Samples other processes' loop threads from outside: every period, each
// thread's cumulative run delay (time it was runnable but waited for a CPU,
// /proc/PID/task/TID/schedstat) and the CPU it last ran on
// (/proc/PID/task/TID/stat). A stall with run delay is the scheduler's; a
// stall without it is a thread that did not ask to run (stopped, blocked,
// ours). With it, the machine's CPU pressure. The loop threads themselves pay
// nothing for it. Not real-time safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace hilnet {

struct SchedSample {
  int64_t t_ns = 0;         // CLOCK_MONOTONIC when read
  int64_t run_delay_ns = 0;  // cumulative
  int cpu = -1;              // -1: not read this time
  int64_t run_ns = 0;        // cumulative time on a CPU
};

struct WatchedThread {
  std::string role;  // "plant", "controller" ... as the run names it
  int pid = 0;
  int tid = 0;
  std::vector<SchedSample> samples;
  bool gone = false;  // its files stopped answering: it exited
};

class ThreadSchedSampler {
 public:
  // expected_s: how long the run is, to reserve the record for it (beyond
  // that it grows, outside the loops).
  ThreadSchedSampler(std::vector<WatchedThread> threads, int64_t period_ns, int fifo_priority, double expected_s);
  ~ThreadSchedSampler();
  ThreadSchedSampler(const ThreadSchedSampler&) = delete;
  ThreadSchedSampler& operator=(const ThreadSchedSampler&) = delete;
  // Stops and joins; the record is final after this.
  void stop();
  const std::vector<WatchedThread>& threads() const noexcept { return threads_; }
  // The machine's CPU pressure at each pass (/proc/pressure/cpu "some":
  // cumulative time at least one task waited runnable), in run_delay_ns:
  // the middleware's threads, which carry the loop's samples, wait there too.
  const std::vector<SchedSample>& cpu_pressure() const noexcept { return pressure_; }
  int64_t period_ns() const noexcept { return period_ns_; }
  bool realtime() const noexcept { return realtime_; }

 private:
  void run(int fifo_priority) noexcept;

  std::vector<WatchedThread> threads_;
  std::vector<SchedSample> pressure_;
  int64_t period_ns_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> realtime_{false};
  std::thread thread_;
  bool stopped_ = false;
};

// One reading of a thread's schedstat and stat files (false: gone). Exposed
// for the tests.
bool read_thread_sched(int pid, int tid, SchedSample& out);

}  // namespace hilnet
