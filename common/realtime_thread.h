// Settings for the calling loop thread. Not real-time safe (call before the loop).
#pragma once

#include <cstdint>
#include <string>

namespace hilnet {

struct RealtimeSettings {
  bool lock_memory = true;      // mlockall, so page faults do not stall the loop
  int fifo_priority = 0;        // SCHED_FIFO priority; 0 keeps the default scheduler
  int cpu = -1;                 // pin to this CPU; -1 leaves affinity alone
};

// Applies what it can; returns one line per setting it could not apply (warn and go on).
std::string apply_realtime_settings(const RealtimeSettings& settings);

// CLOCK_MONOTONIC in nanoseconds. Real-time safe.
int64_t monotonic_ns() noexcept;
// Sleeps until an absolute CLOCK_MONOTONIC time. Real-time safe.
void sleep_until_ns(int64_t t_ns) noexcept;

}  // namespace hilnet
