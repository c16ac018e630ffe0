#include "controller_client/client_loop.h"

#include "common/realtime_thread.h"
#include "controller_client/role_machine.h"

#include <algorithm>
#include <cmath>

namespace hilnet {

namespace {

// Whether a measurement's seq may follow the last accepted one: the same (a
// lockstep re-send), or ahead by at most what the plant can have sampled since
// then, plus a second's worth for samples that were queued and came in a burst
// (seen here: 16 samples within 0.24 ms after a stalled receive thread). A
// forged sample with a huge seq would otherwise make every real one look old.
// After kResyncAfter refusals in a row the anchor itself was the forgery (it
// came first): the loop starts over from the newest sample.
class SeqCheck {
 public:
  enum class Verdict { kAccept, kRefuse, kResync };
  static constexpr uint64_t kResyncAfter = 100;
  explicit SeqCheck(double period_s)
      : period_ns_(std::max<int64_t>(1, static_cast<int64_t>(period_s * 1e9))),
        burst_(static_cast<uint64_t>(std::ceil(1.0 / std::max(period_s, 1e-9)))) {}
  // Real-time safe.
  Verdict judge(uint64_t seq, uint64_t last_seq, int64_t since_last_ns) noexcept {
    const uint64_t allowed = burst_ + 2 * static_cast<uint64_t>(std::max<int64_t>(0, since_last_ns) / period_ns_ + 1);
    if (seq >= last_seq && seq - last_seq <= allowed) {
      refused_in_a_row_ = 0;
      return Verdict::kAccept;
    }
    if (++refused_in_a_row_ <= kResyncAfter) return Verdict::kRefuse;
    refused_in_a_row_ = 0;
    return Verdict::kResync;
  }

 private:
  int64_t period_ns_;
  uint64_t burst_;
  uint64_t refused_in_a_row_ = 0;
};

// Blends the first commands after a takeover from what the plant applied into
// the controller's own: offset = applied - own, decaying by exp(-T/tau) a sample.
class OutputBlend {
 public:
  explicit OutputBlend(double decay) : decay_(decay) {}
  void start(const Measurement& m, const Command& own) noexcept {
    for (std::size_t j = 0; j < own.count && j < m.applied_count; ++j) offset_[j] = m.applied[j] - own.values[j];
    active_ = true;
  }
  void apply(Command& c) noexcept {
    if (!active_) return;
    double largest = 0.0;
    for (std::size_t j = 0; j < c.count; ++j) {
      c.values[j] += offset_[j];
      offset_[j] *= decay_;
      largest = std::max(largest, std::fabs(offset_[j]));
    }
    active_ = largest > 1e-12;
  }

 private:
  double decay_;
  std::array<double, kMaxChannels> offset_{};
  bool active_ = false;
};

}  // namespace

ClientStats run_client(ControllerCore* core, ControllerEndpoint& endpoint, const ClientSettings& settings,
                       ControlBoard& board, const std::atomic<bool>& stop) {
  ClientStats stats;
  stats.step_ns.reserve(settings.expected_steps + 16);
  const int64_t idle_ns = static_cast<int64_t>(settings.idle_exit_s * 1e9);
  OutputBlend blend(std::exp(-settings.period_s / settings.blend_time_constant_s));
  int64_t last_data_ns = monotonic_ns();
  // Before the first sample the plant may still be discovering; allow longer.
  int64_t allowance_ns = idle_ns + 20'000'000'000LL;
  Measurement m;
  Command c;
  PlantStatus status;
  bool started = false;  // a sample was stepped on: the next is checked against it
  uint64_t last_seq = 0;
  int64_t last_step_ns = 0;
  int64_t last_wake_ns = -1;
  RoleMachine roles(static_cast<ControllerRole>(board.role.load()), settings.bumpless);
  auto show_role = [&]() noexcept {
    const auto shown = static_cast<uint32_t>(roles.shown_role());
    if (board.role.load(std::memory_order_relaxed) != shown) board.role.store(shown);
  };
  SeqCheck seq_check(settings.period_s);
  int64_t last_accepted_ns = 0;
  int64_t finished_at_ns = -1;  // when a "finished" status came; -1: none pending
  const auto finished_grace_ns = static_cast<int64_t>(settings.finished_grace_s * 1e9);
  // A transport that delivers every measurement may hold more behind the one
  // taken last, and signals their arrival once: take before waiting again.
  bool took_last_pass = false;
  while (!stop.load(std::memory_order_relaxed)) {
    if (!took_last_pass) {
      const int64_t before_wait = monotonic_ns();
      if (last_wake_ns >= 0) stats.max_stall_ns = std::max(stats.max_stall_ns, before_wait - last_wake_ns);
      const int64_t wait_deadline = before_wait + 20'000'000LL;
      endpoint.wait_measurement(wait_deadline);
      stats.max_stall_ns = std::max(stats.max_stall_ns, monotonic_ns() - wait_deadline);
    }
    const int64_t now = monotonic_ns();
    last_wake_ns = now;  // a pass through a backlog is not a stall
    took_last_pass = endpoint.take_measurement(m);
    if (took_last_pass) {
      last_data_ns = now;
      allowance_ns = idle_ns;
      if (m.flags & kFlagWarmup) {
        if (roles.role() == ControllerRole::kShadow) continue;
        Command echo;
        echo.seq = kNoSeq;
        echo.controller_id = core->controller_id();
        endpoint.publish_command(echo);
        continue;
      }
      if (started) {
        // Timed after the take: a stall between wait and take would make a
        // real jump look faster than the clock allows.
        const SeqCheck::Verdict v = seq_check.judge(m.seq, last_seq, monotonic_ns() - last_accepted_ns);
        if (v == SeqCheck::Verdict::kRefuse) {
          ++stats.measurements_refused;
          continue;
        }
        if (v == SeqCheck::Verdict::kResync) started = false;
        if (v == SeqCheck::Verdict::kAccept && m.seq > last_seq + 1) stats.samples_missed += m.seq - last_seq - 1;
      }
      last_accepted_ns = now;
      if (finished_at_ns >= 0 && (!started || m.seq > last_seq)) {
        ++stats.finished_statuses_refused;  // the plant is still sampling
        finished_at_ns = -1;
      }
      const int64_t t0 = monotonic_ns();
      // Role changes and new parameters take effect here, at a sample boundary.
      // A lockstep re-send counts too: at a swap the plant may be waiting on it
      // for the new owner's answer.
      roles.new_sample();
      RoleChange change;
      while (board.take_due_role_change(m.seq, change)) {
        if (roles.change(change) && change.strength > 0) board.strength.store(change.strength, std::memory_order_relaxed);
      }
      show_role();
      if (started && m.seq == last_seq && !roles.changed_this_sample()) {
        if (roles.role() != ControllerRole::kShadow) {  // lockstep re-send: our answer was lost
          c.strength = board.strength.load(std::memory_order_relaxed);
          endpoint.publish_command(c);
        }
        ++stats.repeats;
        continue;
      }
      if (roles.role() == ControllerRole::kExiting) {
        stats.exited_on_request = true;
        break;
      }
      if (ControllerCore* next = board.take_posted(m.seq)) {
        // The new parameters continue the old ones' state; failing that, from
        // what the plant applies.
        if (!next->continue_from(*core)) next->initialize_bumpless(m);
        board.retire(core);
        core = next;
        board.core_switched_at_seq.store(m.seq);
      }
      const SamplePlan plan = roles.plan(m.applied_controller_id == core->controller_id(), m.applied_seq != kNoSeq,
                                         {core->conditions_on_applied(), core->initializes_from_applied()});
      show_role();
      if (!plan.compute) {
        board.last_seq.store(m.seq, std::memory_order_relaxed);
        continue;
      }
      if (plan.prepare == LawPreparation::kInitialize) core->initialize_bumpless(m);
      else if (plan.prepare == LawPreparation::kTrackApplied) core->track_applied(m);
      if (started) stats.max_gap_ns = std::max(stats.max_gap_ns, t0 - last_step_ns);
      last_step_ns = t0;
      core->step(m, c);
      if (const std::string& why = core->failure(); !why.empty()) {
        stats.law_failure = why;
        stats.law_failed_at_seq = m.seq;
        break;
      }
      c.strength = board.strength.load(std::memory_order_relaxed);
      if (plan.takeover) ++stats.takeovers;
      if (plan.blend_from_applied) blend.start(m, c);
      if (plan.drives) blend.apply(c);
      const int64_t dt = monotonic_ns() - t0;
      c.compute_ns = dt;
      if (plan.publish) {
        endpoint.publish_command(c);
        ++stats.published;
      }
      if (stats.step_ns.size() < stats.step_ns.capacity()) stats.step_ns.push_back(dt);
      board.note_step(dt);
      board.last_seq.store(m.seq, std::memory_order_relaxed);
      board.last_sample_wall_ns.store(now, std::memory_order_relaxed);
      ++stats.steps;
      started = true;
      last_seq = m.seq;
      continue;
    }
    if (endpoint.take_status(status) && status.state == PlantState::kFinished && finished_at_ns < 0) finished_at_ns = now;
    if (finished_at_ns >= 0 && now - finished_at_ns >= finished_grace_ns) {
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
