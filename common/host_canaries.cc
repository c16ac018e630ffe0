#include "common/host_canaries.h"

#include "common/realtime_thread.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>

namespace hilnet {

namespace {
// Per CPU: 64 Ki gaps is a gap every 2.7 ms for 3 minutes; a soak that has
// more counts what it dropped.
constexpr std::size_t kGapCapacity = 1 << 16;
}  // namespace

HostCanaries::HostCanaries(int64_t period_ns, int64_t threshold_ns)
    : period_ns_(std::max<int64_t>(period_ns, 10'000)), threshold_ns_(std::max<int64_t>(threshold_ns, 1'000)) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof(allowed), &allowed) != 0) return;
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) cpus.push_back(cpu);
  }
  canaries_ = std::vector<Canary>(cpus.size());  // never resized again: the threads hold references
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    Canary& c = canaries_[i];
    c.info.cpu = cpus[i];
    c.gaps.reserve(kGapCapacity);
    c.thread = std::thread([this, &c] { run(c); });
  }
}

HostCanaries::~HostCanaries() { stop(); }

void HostCanaries::stop() {
  if (stopped_) return;
  stopped_ = true;
  stop_.store(true, std::memory_order_relaxed);
  for (Canary& c : canaries_) {
    if (c.thread.joinable()) c.thread.join();
  }
}

void HostCanaries::run(Canary& c) noexcept {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(c.info.cpu, &one);
  c.info.pinned = pthread_setaffinity_np(pthread_self(), sizeof(one), &one) == 0;
  sched_param p{};
  p.sched_priority = sched_get_priority_max(SCHED_FIFO);
  c.info.realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  c.info.priority = c.info.realtime ? p.sched_priority : 0;
  int64_t due = monotonic_ns() + period_ns_;
  while (!stop_.load(std::memory_order_relaxed)) {
    sleep_until_ns(due);
    const int64_t now = monotonic_ns();
    ++c.info.wakes;
    const int64_t late = now - due;
    c.info.max_gap_ns = std::max(c.info.max_gap_ns, late);
    if (late > threshold_ns_) {
      if (c.gaps.size() < c.gaps.capacity()) c.gaps.push_back({c.info.cpu, due, late});
      else ++c.info.gaps_dropped;
    }
    // After a gap the schedule starts again from now: no burst of catch-up wakes.
    due = std::max(due, now) + period_ns_;
  }
}

std::vector<CanaryGap> HostCanaries::gaps() const {
  std::vector<CanaryGap> all;
  for (const Canary& c : canaries_) all.insert(all.end(), c.gaps.begin(), c.gaps.end());
  std::sort(all.begin(), all.end(), [](const CanaryGap& a, const CanaryGap& b) { return a.start_ns < b.start_ns; });
  return all;
}

std::vector<CanaryCpu> HostCanaries::cpus() const {
  std::vector<CanaryCpu> out;
  for (const Canary& c : canaries_) out.push_back(c.info);
  return out;
}

bool HostCanaries::all_realtime() const {
  return !canaries_.empty() &&
         std::all_of(canaries_.begin(), canaries_.end(), [](const Canary& c) { return c.info.realtime && c.info.pinned; });
}

}  // namespace hilnet
