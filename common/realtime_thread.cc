#include "common/realtime_thread.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace hilnet {

std::string apply_realtime_settings(const RealtimeSettings& s) {
  std::string warnings;
  // Timer slack of 1 ns: absolute-deadline sleeps wake when asked, not 50 us later.
  if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) != 0) {
    warnings += std::string("PR_SET_TIMERSLACK failed: ") + std::strerror(errno) + "\n";
  }
  if (s.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings += std::string("mlockall failed: ") + std::strerror(errno) + "\n";
  }
  if (s.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = s.fifo_priority;
    int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (rc != 0) warnings += std::string("SCHED_FIFO not permitted: ") + std::strerror(rc) + "\n";
  }
  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0) warnings += std::string("CPU affinity failed: ") + std::strerror(rc) + "\n";
  }
  return warnings;
}

int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void sleep_until_ns(int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = t_ns / 1000000000LL;
  ts.tv_nsec = t_ns % 1000000000LL;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace hilnet
