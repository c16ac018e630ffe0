#include "controller_client/client_loop.h"

#include "common/realtime_thread.h"
#include "controller_client/role_machine.h"

#include "transport/data_signal.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace hilnet {

namespace {

// Whether a measurement's seq may follow the last accepted one: the same (a
// lockstep re-send), or ahead by at most what the plant can have sampled since
// then, plus a second's worth for samples that were queued and came in a burst
// (seen here: 16 samples within 0.24 ms after a stalled receive thread). A
// forged sample with a huge seq would otherwise make every real one look old.
// A forged seq inside that window is accepted once, and the plant's own
// samples behind it are then refused. Those come behind the anchor and follow
// one another: after kRefusalsBeforeResync of them in a row the anchor was the
// forgery, and the loop starts over from the third, so such a forgery costs
// two samples (0.4 ms at 5 kHz), well inside any watchdog. Refused samples
// ahead of the anchor never resync early (a forger's own stream would be
// ahead), and a re-send of the anchor does not break the count (a forger
// repeating its seq cannot hold the loop). Any refusals, kResyncAfter in a
// row, still resync: a forgery that came first, behind the plant's stream.
class SeqCheck {
 public:
  enum class Verdict { kAccept, kRefuse, kResync };
  static constexpr uint64_t kRefusalsBeforeResync = 2;
  static constexpr uint64_t kResyncAfter = 100;
  explicit SeqCheck(double period_s)
      : period_ns_(std::max<int64_t>(1, static_cast<int64_t>(period_s * 1e9))),
        burst_(static_cast<uint64_t>(std::ceil(1.0 / std::max(period_s, 1e-9)))) {}
  // Real-time safe. since_last_ns: since the last accepted sample;
  // since_refused_ns: since the last refused one (ignored when none).
  Verdict judge(uint64_t seq, uint64_t last_seq, int64_t since_last_ns, int64_t since_refused_ns) noexcept {
    if (seq == last_seq) return Verdict::kAccept;  // a re-send: the count of refusals stands
    if (follows(seq, last_seq, since_last_ns)) {
      refused_in_a_row_ = 0;
      behind_in_a_row_ = 0;
      return Verdict::kAccept;
    }
    // The same seq again chains too: in lockstep the plant re-sends a sample
    // until it is answered.
    const bool behind = seq < last_seq;
    const bool chained = behind && behind_in_a_row_ > 0 && follows(seq, last_refused_seq_, since_refused_ns);
    behind_in_a_row_ = behind ? (chained ? behind_in_a_row_ + 1 : 1) : 0;
    last_refused_seq_ = seq;
    ++refused_in_a_row_;
    if (behind_in_a_row_ <= kRefusalsBeforeResync && refused_in_a_row_ <= kResyncAfter) return Verdict::kRefuse;
    refused_in_a_row_ = 0;
    behind_in_a_row_ = 0;
    return Verdict::kResync;
  }

 private:
  bool follows(uint64_t seq, uint64_t previous, int64_t since_ns) const noexcept {
    const uint64_t allowed = burst_ + 2 * static_cast<uint64_t>(std::max<int64_t>(0, since_ns) / period_ns_ + 1);
    return seq >= previous && seq - previous <= allowed;
  }

  int64_t period_ns_;
  uint64_t burst_;
  uint64_t refused_in_a_row_ = 0;
  uint64_t behind_in_a_row_ = 0;  // refused, behind the anchor, each following the one before
  uint64_t last_refused_seq_ = 0;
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

// The loop's state and its work for one measurement or one pass without
// one. The wait path calls it from the loop thread; the listener path calls
// on_measurement from the transport's receive thread and idle_pass from the
// loop thread, under one lock.
class ClientLoop final : public MeasurementHandler {
 public:
  ClientLoop(ControllerCore* core, ControllerEndpoint& endpoint, const ClientSettings& settings, ControlBoard& board)
      : core_(core),
        endpoint_(endpoint),
        board_(board),
        idle_ns_(static_cast<int64_t>(settings.idle_exit_s * 1e9)),
        blend_(std::exp(-settings.period_s / settings.blend_time_constant_s)),
        last_data_ns_(monotonic_ns()),
        allowance_ns_(idle_ns_ + 20'000'000'000LL),  // before the first sample the plant may still be discovering
        roles_(static_cast<ControllerRole>(board.role.load()), settings.bumpless),
        seq_check_(settings.period_s),
        finished_grace_ns_(static_cast<int64_t>(settings.finished_grace_s * 1e9)) {
    stats.step_ns.reserve(settings.expected_steps + 16);
  }

  // A measurement taken at `now`; false: the loop ends. Real-time safe.
  bool take(const Measurement& m, int64_t now) noexcept;
  // A pass that took no measurement; false: the loop ends. Real-time safe.
  bool idle_pass(int64_t now) noexcept;

  // The listener path.
  void on_measurement(const Measurement& m) noexcept override {
    std::lock_guard lock(mutex_);
    if (ended_.load(std::memory_order_relaxed)) return;
    if (!take(m, monotonic_ns())) end();
  }
  std::mutex& mutex() noexcept { return mutex_; }
  bool ended() const noexcept { return ended_.load(std::memory_order_acquire); }
  void end() noexcept {
    ended_.store(true, std::memory_order_release);
    ended_signal_.notify();
  }
  // The loop thread: until the receive thread ended the loop or the deadline.
  void wait_for_end(int64_t deadline_ns) noexcept { ended_signal_.wait(deadline_ns); }

  ClientStats stats;

 private:
  void show_role() noexcept {
    const auto shown = static_cast<uint32_t>(roles_.shown_role());
    if (board_.role.load(std::memory_order_relaxed) != shown) board_.role.store(shown);
  }

  ControllerCore* core_;
  ControllerEndpoint& endpoint_;
  ControlBoard& board_;
  const int64_t idle_ns_;
  OutputBlend blend_;
  int64_t last_data_ns_;
  int64_t allowance_ns_;
  Command c_;
  PlantStatus status_;
  bool started_ = false;  // a sample was stepped on: the next is checked against it
  uint64_t last_seq_ = 0;
  int64_t last_step_ns_ = 0;
  RoleMachine roles_;
  SeqCheck seq_check_;
  int64_t last_accepted_ns_ = 0;
  int64_t last_refused_ns_ = 0;
  int64_t finished_at_ns_ = -1;  // when a "finished" status came; -1: none pending
  const int64_t finished_grace_ns_;
  std::mutex mutex_;
  std::atomic<bool> ended_{false};
  DataSignal ended_signal_;
};

bool ClientLoop::take(const Measurement& m, int64_t now) noexcept {
  last_data_ns_ = now;
  allowance_ns_ = idle_ns_;
  if (m.flags & kFlagWarmup) {
    // Every controller answers, shadows too: the plant starts once each has,
    // proof that both paths are matched both ways (discovery is one-sided at
    // first, across vendors for up to seconds). The plant applies no echo.
    Command echo;
    echo.seq = kNoSeq;
    echo.controller_id = core_->controller_id();
    endpoint_.publish_command(echo);
    return true;
  }
  if (started_) {
    // Timed after the take: a stall between wait and take would make a
    // real jump look faster than the clock allows.
    const int64_t judged_ns = monotonic_ns();
    const SeqCheck::Verdict v =
        seq_check_.judge(m.seq, last_seq_, judged_ns - last_accepted_ns_, judged_ns - last_refused_ns_);
    if (v == SeqCheck::Verdict::kRefuse) {
      ++stats.measurements_refused;
      last_refused_ns_ = judged_ns;
      return true;
    }
    if (v == SeqCheck::Verdict::kResync) ++stats.seq_resyncs;
    if (v == SeqCheck::Verdict::kResync) started_ = false;
    if (v == SeqCheck::Verdict::kAccept && m.seq > last_seq_ + 1) stats.samples_missed += m.seq - last_seq_ - 1;
  }
  last_accepted_ns_ = now;
  if (finished_at_ns_ >= 0 && (!started_ || m.seq > last_seq_)) {
    ++stats.finished_statuses_refused;  // the plant is still sampling
    finished_at_ns_ = -1;
  }
  const int64_t t0 = monotonic_ns();
  // Role changes and new parameters take effect here, at a sample boundary.
  // A lockstep re-send counts too: at a swap the plant may be waiting on it
  // for the new owner's answer.
  roles_.new_sample();
  RoleChange change;
  while (board_.take_due_role_change(m.seq, change)) {
    const bool changed = roles_.change(change);
    if (changed && change.strength > 0) board_.strength.store(change.strength, std::memory_order_relaxed);
    if (change.fresh != nullptr) {
      // A cold activation: the fresh law takes over as constructed; one that
      // changed nothing (active already) goes back unused.
      if (changed) {
        board_.retire(core_);
        core_ = change.fresh;
        board_.core_switched_at_seq.store(m.seq);
      } else {
        board_.retire(change.fresh);
      }
    }
  }
  show_role();
  if (started_ && m.seq == last_seq_ && !roles_.changed_this_sample()) {
    if (roles_.role() != ControllerRole::kShadow) {  // lockstep re-send: our answer was lost
      c_.strength = board_.strength.load(std::memory_order_relaxed);
      endpoint_.publish_command(c_);
    }
    ++stats.repeats;
    return true;
  }
  if (roles_.role() == ControllerRole::kExiting) {
    stats.exited_on_request = true;
    return false;
  }
  if (ControllerCore* next = board_.take_posted(m.seq)) {
    // The new parameters continue the old ones' state; failing that, from
    // what the plant applies.
    if (!next->continue_from(*core_)) next->initialize_bumpless(m);
    board_.retire(core_);
    core_ = next;
    board_.core_switched_at_seq.store(m.seq);
  }
  const SamplePlan plan = roles_.plan(m.applied_controller_id == core_->controller_id(), m.applied_seq != kNoSeq,
                                      {core_->conditions_on_applied(), core_->initializes_from_applied()});
  show_role();
  if (!plan.compute) {
    board_.last_seq.store(m.seq, std::memory_order_relaxed);
    return true;
  }
  if (plan.prepare == LawPreparation::kInitialize) core_->initialize_bumpless(m);
  else if (plan.prepare == LawPreparation::kTrackApplied) core_->track_applied(m);
  if (started_) stats.max_gap_ns = std::max(stats.max_gap_ns, t0 - last_step_ns_);
  last_step_ns_ = t0;
  core_->step(m, c_);
  if (const std::string& why = core_->failure(); !why.empty()) {
    stats.law_failure = why;
    stats.law_failed_at_seq = m.seq;
    return false;
  }
  c_.strength = board_.strength.load(std::memory_order_relaxed);
  if (plan.takeover) ++stats.takeovers;
  if (plan.blend_from_applied) blend_.start(m, c_);
  if (plan.drives) blend_.apply(c_);
  const int64_t dt = monotonic_ns() - t0;
  c_.compute_ns = dt;
  if (plan.publish) {
    endpoint_.publish_command(c_);
    ++stats.published;
  }
  if (stats.step_ns.size() < stats.step_ns.capacity()) stats.step_ns.push_back(dt);
  board_.note_step(dt);
  board_.last_seq.store(m.seq, std::memory_order_relaxed);
  board_.last_sample_wall_ns.store(now, std::memory_order_relaxed);
  ++stats.steps;
  started_ = true;
  last_seq_ = m.seq;
  return true;
}

bool ClientLoop::idle_pass(int64_t now) noexcept {
  if (endpoint_.take_status(status_) && status_.state == PlantState::kFinished && finished_at_ns_ < 0) {
    finished_at_ns_ = now;
  }
  if (finished_at_ns_ >= 0 && now - finished_at_ns_ >= finished_grace_ns_) {
    stats.plant_finished = true;
    return false;
  }
  if (now - last_data_ns_ > allowance_ns_) {
    stats.idle_exit = true;
    return false;
  }
  return true;
}

}  // namespace

ClientStats run_client(ControllerCore* core, ControllerEndpoint& endpoint, const ClientSettings& settings,
                       ControlBoard& board, const std::atomic<bool>& stop) {
  ClientLoop loop(core, endpoint, settings, board);
  if (endpoint.deliver_measurements_to(&loop)) {
    // The listener path: the receive thread steps the law and answers; this
    // thread watches for the plant's end, silence and the stop flag.
    while (!stop.load(std::memory_order_relaxed) && !loop.ended()) {
      loop.wait_for_end(monotonic_ns() + 1'000'000);
      // Never makes a measurement wait: a pass the receive thread holds up is skipped.
      std::unique_lock lock(loop.mutex(), std::try_to_lock);
      if (lock.owns_lock() && !loop.ended() && !loop.idle_pass(monotonic_ns())) loop.end();
    }
    endpoint.deliver_measurements_to(nullptr);  // no step is under way after this
    return std::move(loop.stats);
  }
  Measurement m;
  int64_t last_wake_ns = -1;
  // A transport that delivers every measurement may hold more behind the one
  // taken last, and signals their arrival once: take before waiting again.
  bool took_last_pass = false;
  while (!stop.load(std::memory_order_relaxed)) {
    if (!took_last_pass) {
      const int64_t before_wait = monotonic_ns();
      if (last_wake_ns >= 0) loop.stats.max_stall_ns = std::max(loop.stats.max_stall_ns, before_wait - last_wake_ns);
      const int64_t wait_deadline = before_wait + 20'000'000LL;
      endpoint.wait_measurement(wait_deadline);
      loop.stats.max_stall_ns = std::max(loop.stats.max_stall_ns, monotonic_ns() - wait_deadline);
    }
    const int64_t now = monotonic_ns();
    last_wake_ns = now;  // a pass through a backlog is not a stall
    took_last_pass = endpoint.take_measurement(m);
    if (took_last_pass ? !loop.take(m, now) : !loop.idle_pass(now)) break;
  }
  return std::move(loop.stats);
}

}  // namespace hilnet
