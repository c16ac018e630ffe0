#include "plant_server/plant_session.h"

#include <algorithm>
#include <cmath>

namespace hilnet {

namespace {
constexpr std::size_t kMaxTransitions = 64;
constexpr std::size_t kMaxTakeovers = 4096;  // a swap every 10 s for a 10-minute soak is 60
}  // namespace

PlantSession::PlantSession(const PlantModel& model, const SessionSettings& settings)
    : model_(model),
      settings_(settings),
      period_s_(1.0 / settings.sample_rate_hz),
      layout_(model.measurement_size(), model.command_size(), model.truth_names().size()),
      log_rows_(settings.log_samples > 0 ? std::min(settings.log_samples, settings.samples) : settings.samples),
      log_(log_rows_ * layout_.width) {
  model_.initial_state(x_);
  // Before any command the actuators hold the operating point (bias currents).
  ChannelValues bias{};
  const PlantDescriptor d = model_.descriptor("", settings.sample_rate_hz);
  for (std::size_t j = 0; j < d.commands.size(); ++j) bias[j] = d.commands[j].operating_value;
  model_.actuate(bias, held_, applied_);
  transitions_.reserve(kMaxTransitions);
  takeovers_.reserve(kMaxTakeovers);
  measurement_.count = static_cast<uint32_t>(model_.measurement_size());
  measurement_.applied_count = static_cast<uint32_t>(model_.command_size());
}

void PlantSession::advance_to(double t_end) noexcept {
  const double h = period_s_ / model_.substeps();
  // Steps of h; the last one shortened so the plant lands exactly on t_end.
  while (t_end - t_s_ > 1e-12 * period_s_) {
    const double step = std::min(h, t_end - t_s_);
    model_.integrate(t_s_, step, held_, x_);
    in_contact_ = model_.constrain(x_) || in_contact_;
    t_s_ += step;
  }
  t_s_ = std::max(t_s_, t_end);
}

const Measurement& PlantSession::take_sample(uint64_t k) noexcept {
  const double t_k = static_cast<double>(k) * period_s_;
  // Watchdog: the last resort when the controller is dead or stalled.
  if (!safe_) {
    const bool commanded = counters_.last_valid_command_s >= 0.0;
    const double since = commanded ? t_k - counters_.last_valid_command_s : t_k;
    const double limit = commanded ? settings_.watchdog_timeout_s
                                   : settings_.watchdog_startup_grace_s + settings_.watchdog_timeout_s;
    const double hold_s = static_cast<double>(settings_.hold_last_command_samples) * period_s_;
    if (commanded && settings_.hold_last_command_samples > 0 && since >= hold_s - 1e-9 * period_s_ && hold_s < limit) {
      enter_safe_state(t_k, StateTransition::Why::kHoldExpired);
    } else if (since >= limit) {
      enter_safe_state(t_k, StateTransition::Why::kWatchdog);
    }
  }
  model_.sense(t_k, x_, measurement_.counts);
  measurement_.seq = k;
  measurement_.t_sample_ns = static_cast<int64_t>(std::llround(t_k * 1e9));
  measurement_.applied = applied_;
  measurement_.applied_seq = applied_seq_;
  measurement_.applied_controller_id = applied_controller_id_;
  measurement_.flags = (safe_ ? kFlagSafeState : 0u) | (in_contact_ ? kFlagContact : 0u);
  if (in_contact_) {
    ++counters_.contact_samples;
    if (counters_.first_contact_s < 0.0) counters_.first_contact_s = t_k;
  }
  if (log_rows_ > 0) {
    double* row = next_row(k);
    row[SampleLayout::t_s] = t_k;
    std::copy_n(measurement_.counts.begin(), layout_.measurements, row + layout_.counts);
    std::copy_n(applied_.begin(), layout_.commands, row + layout_.applied_at_sample);
    row[layout_.flags] = measurement_.flags;
    row[layout_.controller] = measurement_.applied_controller_id;
    std::array<double, kMaxTruths> truth{};  // a plugin may write fewer than it names
    model_.truth(t_s_, x_, truth.data());
    std::copy_n(truth.begin(), layout_.truths, row + layout_.truth);
  }
  in_contact_ = model_.constrain(x_);
  last_sample_seq_ = k;
  samples_taken_ = k + 1;
  published_.store(samples_taken_, std::memory_order_release);
  return measurement_;
}

CommandOutcome PlantSession::offer(const Command& c, double t_s) noexcept {
  if (c.count != model_.command_size() || last_sample_seq_ == kNoSeq || c.seq > last_sample_seq_) {
    ++counters_.rejected_commands;  // wrong channel count, or answers no sample we took
    return CommandOutcome::kRejected;
  }
  for (std::size_t j = 0; j < c.count; ++j) {
    if (!std::isfinite(c.values[j])) {
      ++counters_.rejected_commands;
      return CommandOutcome::kRejected;
    }
  }
  const auto& declared = settings_.declared_controller_ids;
  if (!declared.empty() && std::find(declared.begin(), declared.end(), c.controller_id) == declared.end()) {
    ++counters_.foreign_commands;
    return CommandOutcome::kForeign;
  }
  if (!owner_accepts(c)) {
    ++counters_.not_owner_commands;
    return CommandOutcome::kNotOwner;
  }
  // Older than what is applied: stale. An answer to the same sample from a
  // stronger controller still takes over (a swap in real time: the standby's
  // answer may arrive first at every sample).
  const bool stronger = c.controller_id != applied_controller_id_ && c.strength > owner_strength_;
  if (applied_seq_ != kNoSeq && (c.seq < applied_seq_ || (c.seq == applied_seq_ && !stronger))) {
    ++counters_.stale_commands;
    return CommandOutcome::kStale;
  }
  if (safe_) {
    ++counters_.commands_in_safe_state;
    return CommandOutcome::kIgnoredInSafeState;
  }
  ChannelValues command{};
  for (std::size_t j = 0; j < c.count; ++j) command[j] = c.values[j];
  if (model_.actuate(command, held_, applied_).clamped) ++counters_.clamped_commands;
  if (applied_seq_ == kNoSeq) note_transition({StateTransition::To::kRunning, StateTransition::Why::kFirstCommand, t_s});
  if (applied_seq_ != kNoSeq && c.controller_id != applied_controller_id_ && takeovers_.size() < takeovers_.capacity()) {
    // Samples taken since the old owner's last applied command, not counting
    // the one it answered: 0 for a swap at a sample boundary.
    const uint64_t quiet = last_sample_seq_ > applied_seq_ ? last_sample_seq_ - applied_seq_ - 1 : 0;
    takeovers_.push_back({t_s, applied_controller_id_, c.controller_id, quiet, owner_strength_, c.strength});
  }
  for (auto& [id, count] : counters_.applied_by_controller) {
    if (count == 0 || id == c.controller_id) {
      id = c.controller_id;
      ++count;
      break;
    }
  }
  applied_seq_ = c.seq;
  applied_controller_id_ = c.controller_id;
  owner_strength_ = c.strength;
  counters_.last_valid_command_s = t_s;
  if (double* row = kept_row(c.seq)) {
    std::copy_n(command.begin(), layout_.commands, row + layout_.commanded);
    std::copy_n(applied_.begin(), layout_.commands, row + layout_.applied);
    std::copy_n(c.reference.begin(), layout_.references, row + layout_.reference);
    std::copy_n(c.signals.begin(), kMaxSignals, row + layout_.signals);
    row[layout_.latency_ns] = static_cast<double>(std::llround((t_s - static_cast<double>(c.seq) * period_s_) * 1e9));
  }
  return CommandOutcome::kApplied;
}

bool PlantSession::owner_accepts(const Command& c) const noexcept {
  if (applied_seq_ == kNoSeq || c.controller_id == applied_controller_id_ || c.strength > owner_strength_) return true;
  return last_sample_seq_ != kNoSeq && last_sample_seq_ >= applied_seq_ + settings_.failover_after_samples;
}

double* PlantSession::next_row(uint64_t k) noexcept {
  double* row = &log_[(k % log_rows_) * layout_.width];
  // A full ring: the sample in this row leaves the log, its outcome is kept.
  if (k >= log_rows_) evicted_.add(static_cast<int64_t>(row[layout_.latency_ns]), period_ns());
  // An unanswered sample keeps zeros for its answer, as a fresh row has.
  std::fill_n(row, layout_.width, 0.0);
  row[layout_.latency_ns] = -1.0;
  return row;
}

int64_t PlantSession::period_ns() const noexcept { return static_cast<int64_t>(std::llround(period_s_ * 1e9)); }

LatencyTally PlantSession::whole_run_latency() const {
  LatencyTally t;
  t.merge(evicted_);
  const int64_t period = period_ns();
  for (uint64_t k = first_logged_sample(); k < samples_taken_; ++k) t.add(logged(k).latency_ns(), period);
  return t;
}

void PlantSession::enter_safe_state(double t_s, StateTransition::Why why) noexcept {
  safe_ = true;
  if (why == StateTransition::Why::kWatchdog) {
    ++counters_.watchdog_trips;
    counters_.watchdog_trip_s = t_s;
  } else {
    ++counters_.hold_expiries;
  }
  model_.safe_actuation(held_, applied_);
  note_transition({StateTransition::To::kSafe, why, t_s});
}

void PlantSession::note_transition(StateTransition t) noexcept {
  if (transitions_.size() < transitions_.capacity()) transitions_.push_back(t);
}

uint64_t PlantSession::deadline_misses() const noexcept {
  uint64_t misses = evicted_.misses();
  const int64_t period = period_ns();
  for (uint64_t k = first_logged_sample(); k < samples_taken_; ++k) {
    misses += LatencyTally::missed(logged(k).latency_ns(), period) ? 1 : 0;
  }
  return misses;
}

}  // namespace hilnet
