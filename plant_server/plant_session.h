// The mutable side of an emulated plant: state, held actuator values, the
// command checks, the watchdog and the per-sample log. One object serves the
// real-time, lockstep and in-process loops alike.
#pragma once

#include "common/huge_page_allocator.h"
#include "plant_server/latency_tally.h"
#include "plant_server/plant_model.h"
#include "plant_server/sample_row.h"

#include <atomic>
#include <cstdint>
#include <vector>

namespace hilnet {

struct SessionSettings {
  double sample_rate_hz = 5000.0;
  uint64_t samples = 15000;
  double watchdog_timeout_s = 0.02;       // no valid command applied for this long: safe state
  double watchdog_startup_grace_s = 0.5;  // allowance before the first command
  // Safety policy: after this many samples without a valid command the last
  // one is no longer held and the plant goes to its safe state (0: only the
  // watchdog). The watchdog stays the last resort.
  uint64_t hold_last_command_samples = 0;
  // Ownership: the plant applies the commands of one controller, the owner.
  // A controller with a higher strength takes over at once (a swap); any
  // other takes over when the owner has sent nothing for this many samples
  // (failover). Commands from the others are counted and dropped.
  uint64_t failover_after_samples = 10;
  // Log size: 0 keeps every sample; N keeps only the last N (a ring), for a
  // run too long to log whole (a soak). Latency and deadline misses are
  // counted over the whole run either way.
  uint64_t log_samples = 0;
  // The controller ids the run declares: a command from any other id is
  // foreign, counted and never applied, as on the CAN bus. Empty: any id (the
  // counterpart of the check, safety.accept_undeclared_controllers).
  std::vector<uint32_t> declared_controller_ids;
};

// A change of the plant's state, logged with its time (plant clock).
struct StateTransition {
  enum class To { kRunning, kSafe } to = To::kRunning;
  enum class Why { kFirstCommand, kHoldExpired, kWatchdog } why = Why::kFirstCommand;
  double t_s = 0.0;
};

// Control passing from one controller to another (a swap or a failover):
// `samples` is how many samples went without a fresh command in between.
struct Takeover {
  double t_s = 0.0;
  uint32_t from_id = 0, to_id = 0;
  uint64_t samples = 0;
  uint32_t from_strength = 0, to_strength = 0;  // the ownership strengths then (swaps and tunings change them)
};

enum class LinkLoss { kMeasurement, kCommand };

enum class CommandOutcome { kApplied, kRejected, kForeign, kNotOwner, kStale, kIgnoredInSafeState };

// Every sample of a run (or the last N), rows of SampleLayout::width doubles:
// allocated once, before the loop.
using SampleLog = HugePageVector<double>;

struct SessionCounters {
  uint64_t rejected_commands = 0;
  uint64_t clamped_commands = 0;
  uint64_t stale_commands = 0;
  uint64_t not_owner_commands = 0;      // from a controller that does not own the plant (a standby)
  uint64_t foreign_commands = 0;        // from a controller id the run does not declare: never applied
  uint64_t commands_in_safe_state = 0;
  uint64_t watchdog_trips = 0;
  uint64_t contact_samples = 0;
  double first_contact_s = -1.0;
  double watchdog_trip_s = -1.0;
  double last_valid_command_s = -1.0;
  uint64_t hold_expiries = 0;
  uint64_t link_lost_measurements = 0;  // dropped by the emulated link (link.measurement.loss)
  uint64_t link_lost_commands = 0;      // likewise (link.loss)
  // Applied commands per controller id (the first 8 ids seen).
  std::array<std::pair<uint32_t, uint64_t>, 8> applied_by_controller{};
};

class PlantSession {
 public:
  // Not real-time safe: allocates the log.
  PlantSession(const PlantModel& model, const SessionSettings& settings);

  // Real-time safe from here on.
  // Integrates the plant from its current time to t_s, actuators held.
  void advance_to(double t_s) noexcept;
  // Samples the sensors at t_k = k T (the plant must have been advanced there),
  // runs the watchdog and logs the sample.
  const Measurement& take_sample(uint64_t k) noexcept;
  // Records how late the sample's measurement was published (real-time mode).
  void note_publish_lag(uint64_t k, int64_t lag_ns) noexcept {
    if (double* row = kept_row(k)) row[layout_.publish_lag_ns] = static_cast<double>(lag_ns);
  }
  // Counts a command the loop dropped unapplied because a newer one came first.
  void note_superseded() noexcept { ++counters_.stale_commands; }
  // Counts a packet the emulated link dropped.
  void note_link_loss(LinkLoss what) noexcept {
    ++(what == LinkLoss::kMeasurement ? counters_.link_lost_measurements : counters_.link_lost_commands);
  }
  // Checks and applies a command at time t_s (now, on the plant's clock).
  CommandOutcome offer(const Command& c, double t_s) noexcept;
  // Whether the sender may command the plant now (see failover_after_samples).
  bool owner_accepts(const Command& c) const noexcept;

  double period_s() const noexcept { return period_s_; }
  double time_s() const noexcept { return t_s_; }
  bool safe() const noexcept { return safe_; }
  // What the actuators realise now (SI), after the checks and clamping.
  const ChannelValues& applied() const noexcept { return applied_; }
  uint64_t samples_taken() const noexcept { return samples_taken_; }
  // For a reader on another thread (plant_server/telemetry.h): samples whose
  // row was written. Their answer (latency, commanded, applied, reference) is
  // written when it arrives, so such a reader keeps clear of the newest rows.
  uint64_t samples_published() const noexcept { return published_.load(std::memory_order_acquire); }
  const SessionCounters& counters() const noexcept { return counters_; }
  // The log: every sample, or with SessionSettings::log_samples the last N,
  // sample k in slot k % log_rows().
  uint64_t log_rows() const noexcept { return log_rows_; }
  const SampleLayout& log_layout() const noexcept { return layout_; }
  // The first sample still in the log.
  uint64_t first_logged_sample() const noexcept { return samples_taken_ > log_rows_ ? samples_taken_ - log_rows_ : 0; }
  // Sample k, which must lie in [first_logged_sample(), samples_taken()).
  SampleView logged(uint64_t k) const noexcept { return {&log_[(k % log_rows_) * layout_.width], layout_}; }
  // Latency and deadline misses over every sample taken (in the log or not).
  LatencyTally whole_run_latency() const;
  const std::vector<StateTransition>& transitions() const noexcept { return transitions_; }
  const std::vector<Takeover>& takeovers() const noexcept { return takeovers_; }
  const PlantModel& model() const noexcept { return model_; }
  const SessionSettings& settings() const noexcept { return settings_; }
  // Samples whose command was not applied by the next sample t_{k+1}.
  uint64_t deadline_misses() const noexcept;

 private:
  void enter_safe_state(double t_s, StateTransition::Why why) noexcept;
  void note_transition(StateTransition t) noexcept;
  // The log's row for sample k, about to be taken.
  double* next_row(uint64_t k) noexcept;
  int64_t period_ns() const noexcept;
  // The log's row for sample k, if it is still kept.
  double* kept_row(uint64_t k) noexcept {
    if (log_rows_ == 0 || k >= samples_taken_ || samples_taken_ - k > log_rows_) return nullptr;
    return &log_[(k % log_rows_) * layout_.width];
  }

  const PlantModel& model_;
  SessionSettings settings_;
  double period_s_;
  double t_s_ = 0.0;
  StateVector x_{};
  ChannelValues held_{};
  ChannelValues applied_{};
  uint64_t applied_seq_ = kNoSeq;
  uint32_t applied_controller_id_ = 0;   // the owner
  uint32_t owner_strength_ = 0;
  uint64_t last_sample_seq_ = kNoSeq;
  uint64_t samples_taken_ = 0;
  std::atomic<uint64_t> published_{0};
  bool safe_ = false;
  bool in_contact_ = false;
  SessionCounters counters_;
  Measurement measurement_;
  SampleLayout layout_;
  uint64_t log_rows_;
  SampleLog log_;
  LatencyTally evicted_;  // samples the ring log no longer holds
  std::vector<StateTransition> transitions_;  // reserved: never grows in the loop
  std::vector<Takeover> takeovers_;           // likewise
};

}  // namespace hilnet
