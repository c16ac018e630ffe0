#include "controller_client/client_loop.h"

#include "common/realtime_thread.h"

#include <algorithm>

namespace hilnet {

ClientStats run_client(ControllerCore& core, ControllerEndpoint& endpoint, double idle_exit_s,
                       std::size_t expected_steps, const std::atomic<bool>& stop) {
  ClientStats stats;
  stats.step_ns.reserve(expected_steps + 16);
  const int64_t idle_ns = static_cast<int64_t>(idle_exit_s * 1e9);
  int64_t last_data_ns = monotonic_ns();
  // Before the first sample the plant may still be discovering; allow longer.
  int64_t allowance_ns = idle_ns + 20'000'000'000LL;
  Measurement m;
  Command c;
  PlantStatus status;
  bool started = false;
  uint64_t last_seq = 0;
  int64_t last_step_ns = 0;
  int64_t last_wake_ns = -1;
  while (!stop.load(std::memory_order_relaxed)) {
    const int64_t before_wait = monotonic_ns();
    if (last_wake_ns >= 0) stats.max_stall_ns = std::max(stats.max_stall_ns, before_wait - last_wake_ns);
    const int64_t wait_deadline = before_wait + 20'000'000LL;
    endpoint.wait_measurement(wait_deadline);
    const int64_t now = monotonic_ns();
    stats.max_stall_ns = std::max(stats.max_stall_ns, now - wait_deadline);
    last_wake_ns = now;
    if (endpoint.take_latest_measurement(m)) {
      last_data_ns = now;
      allowance_ns = idle_ns;
      if (m.flags & kFlagWarmup) {
        Command echo;
        echo.seq = kNoSeq;
        echo.controller_id = c.controller_id;
        endpoint.publish_command(echo);
        continue;
      }
      if (started && m.seq == last_seq) {
        endpoint.publish_command(c);  // lockstep re-send: our answer was lost
        ++stats.repeats;
        continue;
      }
      if (started && m.seq < last_seq) continue;
      if (!started) core.initialize_bumpless(m);
      const int64_t t0 = monotonic_ns();
      if (started) stats.max_gap_ns = std::max(stats.max_gap_ns, t0 - last_step_ns);
      last_step_ns = t0;
      core.step(m, c);
      const int64_t dt = monotonic_ns() - t0;
      c.compute_ns = dt;
      endpoint.publish_command(c);
      if (stats.step_ns.size() < stats.step_ns.capacity()) stats.step_ns.push_back(dt);
      ++stats.steps;
      started = true;
      last_seq = m.seq;
      continue;
    }
    if (endpoint.take_status(status) && status.state == PlantState::kFinished) {
      stats.plant_finished = true;
      break;
    }
    if (now - last_data_ns > allowance_ns) {
      stats.idle_exit = true;
      break;
    }
  }
  return stats;
}

}  // namespace hilnet
