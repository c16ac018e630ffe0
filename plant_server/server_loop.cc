#include "plant_server/server_loop.h"

#include "common/realtime_thread.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace hilnet {

void EndpointLockstepPeer::send(const Measurement& m) noexcept {
  last_ = m;
  endpoint_.publish_measurement(m);
}

bool EndpointLockstepPeer::receive(uint64_t seq, double timeout_s, Command& c) noexcept {
  const int64_t start = monotonic_ns();
  const int64_t give_up = start + static_cast<int64_t>(timeout_s * 1e9);
  const int64_t spin_until = start + static_cast<int64_t>(answer_spin_s_ * 1e9);
  int64_t next_resend = start + static_cast<int64_t>(resend_interval_s_ * 1e9);
  while (true) {
    while (endpoint_.take_command(c)) {
      if (c.seq == seq) return true;  // older answers are duplicates of resends
    }
    const int64_t now = monotonic_ns();
    if (now < spin_until) continue;
    if (now >= give_up) return false;
    if (now >= next_resend && last_.seq == seq) {
      endpoint_.publish_measurement(last_);
      next_resend = now + static_cast<int64_t>(resend_interval_s_ * 1e9);
    }
    endpoint_.wait_command(std::min(give_up, next_resend));
  }
}

void run_lockstep(PlantSession& session, LockstepPeer& peer, const LockstepSettings& settings,
                  const LinkSettings& link, const std::atomic<bool>& stop) noexcept {
  const double T = session.period_s();
  const uint64_t n = session.settings().samples;
  LinkPath to_controller(link.measurement, link.seed);
  LinkPath to_plant(link.command, link.seed + 1);
  // Commands waiting for their application time t_j + d + link delays (which
  // may exceed T), in order of that time: with jitter a later answer can
  // overtake an earlier one, which the plant then drops as stale.
  struct Pending {
    double apply_s;
    Command command;
  };
  constexpr std::size_t kQueue = 256;
  std::array<Pending, kQueue> queue{};
  std::size_t head = 0, size = 0;
  auto enqueue = [&](double apply_s, const Command& c) {
    if (size == kQueue) return;
    std::size_t i = size++;
    while (i > 0 && queue[(head + i - 1) % kQueue].apply_s > apply_s) {
      queue[(head + i) % kQueue] = queue[(head + i - 1) % kQueue];
      --i;
    }
    queue[(head + i) % kQueue] = {apply_s, c};
  };
  bool peer_lost = false;
  Command c;
  for (uint64_t k = 0; k < n && !stop.load(std::memory_order_relaxed); ++k) {
    const double t_k = static_cast<double>(k) * T;
    session.advance_to(t_k);
    const Measurement& m = session.take_sample(k);
    const double t_next = t_k + T;
    if (to_controller.active() && to_controller.lose()) {
      session.note_link_loss(LinkLoss::kMeasurement);  // the controller never sees sample k
    } else {
      const double measurement_delay_s = to_controller.active() ? to_controller.delay_s() : 0.0;
      peer.send(m);
      // The controller answers every sample before it sees the next one, even
      // when the delays exceed T: simulated time decides when the answer takes
      // effect, so the controller is never handed two samples at once.
      const double timeout = peer_lost ? 0.0 : settings.reply_timeout_s;
      bool answered = peer.receive(k, timeout, c);
      // A standby answers too; the sample waits for the owner's answer.
      while (answered && !session.owner_accepts(c)) answered = peer.receive(k, timeout, c);
      peer_lost = !answered;  // the watchdog, in simulated time, decides what that means
      if (answered) {
        if (to_plant.active() && to_plant.lose()) {
          session.note_link_loss(LinkLoss::kCommand);
        } else {
          const double command_delay_s = to_plant.active() ? to_plant.delay_s() : 0.0;
          enqueue(t_k + measurement_delay_s + settings.latency_s + command_delay_s, c);
        }
      }
    }
    while (size > 0 && queue[head].apply_s < t_next) {
      session.advance_to(std::max(queue[head].apply_s, session.time_s()));
      session.offer(queue[head].command, session.time_s());
      head = (head + 1) % kQueue;
      --size;
    }
  }
  session.advance_to(static_cast<double>(session.samples_taken()) * T);
}

int warm_up_link(PlantEndpoint& endpoint, double duration_s, int answerers, double give_up_s) {
  Measurement m;
  m.flags = kFlagWarmup;
  Command c;
  std::vector<uint32_t> answered;
  const int64_t start = monotonic_ns();
  const int64_t end = start + static_cast<int64_t>(duration_s * 1e9);
  const int64_t give_up = start + static_cast<int64_t>(std::max(duration_s, give_up_s) * 1e9);
  for (int64_t next = start; next < give_up; next += 1'000'000) {
    if (next >= end && static_cast<int>(answered.size()) >= answerers) break;
    endpoint.publish_measurement(m);
    endpoint.wait_command(next + 1'000'000);
    while (endpoint.take_command(c)) {
      if (c.seq == kNoSeq && std::find(answered.begin(), answered.end(), c.controller_id) == answered.end()) {
        answered.push_back(c.controller_id);
      }
    }
    sleep_until_ns(next + 1'000'000);
  }
  return static_cast<int>(answered.size());
}

RealtimeLoopStats run_realtime(PlantSession& session, PlantEndpoint& endpoint,
                               const RealtimeLoopSettings& settings, const LinkSettings& link, int64_t t0_ns,
                               const std::atomic<bool>& stop) noexcept {
  RealtimeLoopStats stats;
  stats.t0_ns = t0_ns;
  stats.pauses.reserve(4096);
  const double T = session.period_s();
  const int64_t period_ns = static_cast<int64_t>(std::llround(T * 1e9));
  const int64_t spin_ns = static_cast<int64_t>(settings.spin_before_sample_s * 1e9);
  const uint64_t n = session.settings().samples;
  LinkPath to_controller(link.measurement, link.seed);
  LinkPath to_plant(link.command, link.seed + 1);
  // Packets the emulated link holds back, due at a CLOCK_MONOTONIC time.
  DelayLine<Measurement> held_measurements;
  DelayLine<Command> held_commands;
  Command c;
  bool have_next_sample_command = false;
  Command next_sample_command;
  // A command taken after the sample it precedes was due: it is applied after
  // that sample, at its real arrival time, and so counts as late.
  bool have_late_command = false;
  Command late_command;
  double late_arrival_s = 0.0;
  // A command arriving (from the transport, or out of the link's delay line):
  // on arrival means integrate up to the arrival time, then write the D/A, as
  // an interrupt service routine would.
  // The listener path stamps a command when the transport received it; the
  // plant thread, woken after, applies it at that moment all the same.
  auto arrived_ns = [](const Command& cmd) { return cmd.received_ns > 0 ? cmd.received_ns : monotonic_ns(); };
  auto arrive = [&](const Command& cmd, double t_hi) {
    const double t_now = static_cast<double>(arrived_ns(cmd) - t0_ns) * 1e-9;
    if (!settings.actuate_on_arrival) {
      if (have_next_sample_command) session.note_superseded();
      next_sample_command = cmd;
      have_next_sample_command = true;
    } else if (t_now > t_hi) {
      if (have_late_command) session.note_superseded();
      late_command = cmd;
      late_arrival_s = t_now;
      have_late_command = true;
    } else {
      session.advance_to(std::max(t_now, session.time_s()));
      session.offer(cmd, session.time_s());
    }
  };
  auto serve_commands = [&](double t_hi) {
    while (endpoint.take_command(c)) {
      if (c.seq == kNoSeq) continue;  // a late answer to warm-up traffic
      if (!to_plant.active()) {
        arrive(c, t_hi);
      } else if (to_plant.lose()) {
        session.note_link_loss(LinkLoss::kCommand);
      } else {
        const int64_t due = arrived_ns(c) + static_cast<int64_t>(to_plant.delay_s() * 1e9);
        c.received_ns = 0;  // held, it arrives when the line releases it
        if (!held_commands.push(due, c)) session.note_link_loss(LinkLoss::kCommand);  // more in flight than the line holds
      }
    }
    const int64_t now = monotonic_ns();
    while (held_commands.due(now)) arrive(held_commands.pop(), t_hi);
    while (held_measurements.due(now)) {
      const Measurement& m = held_measurements.pop();
      endpoint.publish_measurement(m);
      session.note_publish_lag(m.seq, monotonic_ns() - (t0_ns + static_cast<int64_t>(m.seq) * period_ns));
    }
  };
  auto next_due = [&] { return std::min(held_commands.next_due_ns(), held_measurements.next_due_ns()); };
  int64_t link_wake_lag_ns = 0;  // how late a timed wait on the transport returns (learnt)
  for (uint64_t k = 0; k < n && !stop.load(std::memory_order_relaxed); ++k) {
    int64_t t_k_ns = t0_ns + static_cast<int64_t>(k) * period_ns;
    const double t_k = static_cast<double>(k) * T;
    // Timed waits wake tens of microseconds late: block until t_k - spin, then
    // poll (still serving commands) so the sample is taken on time. Packets
    // the link releases before t_k are spun to the same way.
    while (true) {
      const int64_t due = next_due();
      if (due >= t_k_ns) {
        sleep_until_ns(t_k_ns - spin_ns);
        break;
      }
      sleep_until_ns(due - spin_ns);
      while (monotonic_ns() < due) {
      }
      serve_commands(t_k);
    }
    while (monotonic_ns() < t_k_ns) serve_commands(t_k);
    const int64_t now_ns = monotonic_ns();
    const int64_t lag = now_ns - t_k_ns;
    stats.max_wake_lag_ns = std::max(stats.max_wake_lag_ns, lag);
    if (lag > period_ns) {
      // The emulator itself lost the CPU for more than a period. Emulated
      // time holds still over the gap, as a real-time target's model time
      // does over an overrun: the plant neither drifts uncontrolled nor
      // publishes a burst of stale samples, and the controllers are not
      // blamed for samples never sent. Sample k is taken now, on a schedule
      // moved late by the gap (counted, and reported with its length).
      ++stats.overruns;
      stats.paused_ns += lag;
      if (stats.pauses.size() < stats.pauses.capacity()) stats.pauses.emplace_back(now_ns - stats.t0_ns, lag);
      t0_ns += lag;
      t_k_ns += lag;
    }
    session.advance_to(t_k);
    if (have_next_sample_command) {
      session.offer(next_sample_command, t_k);
      have_next_sample_command = false;
    }
    const Measurement& m = session.take_sample(k);
    if (!to_controller.active()) {
      endpoint.publish_measurement(m);
      session.note_publish_lag(k, monotonic_ns() - t_k_ns);
    } else if (to_controller.lose() ||
               !held_measurements.push(t_k_ns + static_cast<int64_t>(to_controller.delay_s() * 1e9), m)) {
      session.note_link_loss(LinkLoss::kMeasurement);
    } else {
      serve_commands(t_k + T);  // a zero delay goes out at once
    }
    if (have_late_command) {
      session.advance_to(std::min(late_arrival_s, t_k + T));
      session.offer(late_command, session.time_s());
      have_late_command = false;
    }
    const int64_t wait_until_ns = t_k_ns + period_ns - spin_ns;
    while (true) {
      serve_commands(t_k + T);
      const int64_t now = monotonic_ns();
      if (now >= wait_until_ns) break;
      const int64_t due = next_due();
      // A packet due soon: spin to it. Waiting on the transport wakes later
      // than a plain sleep (50-150 us here), so the loop learns by how much
      // and asks to be woken that much early.
      const int64_t early = spin_ns + link_wake_lag_ns;
      if (due - now <= early) continue;
      const int64_t wake = std::min(wait_until_ns, due - early);
      if (wake > now && !endpoint.wait_command(wake) && wake == due - early) {
        const int64_t lag = monotonic_ns() - wake;
        link_wake_lag_ns = std::clamp<int64_t>((7 * link_wake_lag_ns + lag) / 8, 0, 200'000);
      }
    }
  }
  session.advance_to(static_cast<double>(session.samples_taken()) * T);
  return stats;
}

}  // namespace hilnet
