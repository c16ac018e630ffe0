#include "controller_client/bearing_control.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hilnet {

void require_fit(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("controller does not fit the plant: " + what);
}

BearingControl::BearingControl(const BearingControlSettings& s, const ReferenceSettings& reference,
                               const PlantDescriptor& plant)
    : reference_(reference) {
  require_fit(plant.plant == "bearing", "a bearing controller, plant is '" + plant.plant + "'");
  require_fit(plant.measurements.size() == 1,
      "expected 1 measurement channel, plant has " + std::to_string(plant.measurements.size()));
  require_fit(plant.commands.size() == 2, "expected 2 command channels, plant has " + std::to_string(plant.commands.size()));
  require_fit(plant.measurements[0].unit == "m", "measurement unit is '" + plant.measurements[0].unit + "', expected 'm'");
  for (const auto& c : plant.commands) require_fit(c.unit == "A", "command '" + c.name + "' unit is '" + c.unit + "', expected 'A'");
  const ChannelDescriptor& y = plant.measurements[0];
  const ChannelDescriptor& u = plant.commands[0];
  adc_volts_per_count_ = y.volts_per_count;
  adc_volts_per_m_ = y.volts_per_count / y.si_per_count;
  dac_a_per_v_ = u.si_per_count / u.volts_per_count;
  bias_a_ = u.operating_value;
  current_min_a_ = u.min_value;
  current_max_a_ = u.max_value;
  if (s.type == "sliding") {
    SlidingParams sp = s.sliding;
    sp.sample_period_s = 1.0 / plant.sample_rate_hz;
    sliding_ = std::make_unique<SlidingController>(sp);
    return;
  }
  controller_ = std::make_unique<LeadLag>(s.lead_lag);
  if (s.type == "feedback_linearization") linearization_ = std::make_unique<FeedbackLinearization>(s.model);
}

void BearingControl::step(const Measurement& m, Command& out) noexcept {
  const double t = static_cast<double>(m.t_sample_ns) * 1e-9;
  const double r_m = reference_at(reference_, t);
  const double y_v = m.counts[0] * adc_volts_per_count_;
  double i1 = 0, i2 = 0;
  if (sliding_) {
    const SlidingOutput o = sliding_->step(y_v / adc_volts_per_m_, reference_state_at(reference_, t));
    i1 = o.i1_a;
    i2 = o.i2_a;
    out.signal_count = 4;
    out.signals = {o.s, o.phi, o.k_bar, o.u};
  } else {
    const double u = controller_->step(r_m * adc_volts_per_m_, y_v);
    produced_[m.seq % kProduced] = {m.seq, u};
    if (linearization_) {
      linearization_->currents(u, y_v / adc_volts_per_m_, i1, i2);
    } else {
      const double di = u * dac_a_per_v_;
      i1 = bias_a_ - di;
      i2 = bias_a_ + di;
    }
  }
  out.count = 2;
  out.values[0] = std::clamp(i1, current_min_a_, current_max_a_);
  out.values[1] = std::clamp(i2, current_min_a_, current_max_a_);
  out.reference_count = 1;
  out.reference[0] = r_m;
}

void BearingControl::initialize_bumpless(const Measurement& m) noexcept {
  const double t = static_cast<double>(m.t_sample_ns) * 1e-9;
  const double y_v = m.counts[0] * adc_volts_per_count_;
  if (sliding_) {  // its state is the position history and the boundary layer
    sliding_->reset(y_v / adc_volts_per_m_, reference_state_at(reference_, t));
    return;
  }
  // Before any controller acted, the plant holds its power-on values, which
  // need not be an equilibrium: start from rest then.
  controller_->initialize_bumpless(reference_at(reference_, t) * adc_volts_per_m_, y_v, output_of_applied(m));
  last_tracked_seq_ = m.applied_seq;
}

bool BearingControl::continue_from(const ControlLaw& previous) noexcept {
  const auto* old = dynamic_cast<const BearingControl*>(&previous);
  if (old == nullptr || (sliding_ == nullptr) != (old->sliding_ == nullptr) ||
      (linearization_ == nullptr) != (old->linearization_ == nullptr)) {
    return false;
  }
  if (sliding_) {
    sliding_->continue_from(*old->sliding_);
    return true;
  }
  if (!controller_->continue_from(*old->controller_)) return false;
  produced_ = old->produced_;
  last_tracked_seq_ = old->last_tracked_seq_;
  return true;
}

double BearingControl::output_of_applied(const Measurement& m) const noexcept {
  if (m.applied_count < 2 || m.applied_seq == kNoSeq) return 0.0;
  const double x_m = m.counts[0] * adc_volts_per_count_ / adc_volts_per_m_;
  return linearization_ ? linearization_->acceleration(x_m, m.applied[0], m.applied[1])
                        : 0.5 * (m.applied[1] - m.applied[0]) / dac_a_per_v_;
}

void BearingControl::track_applied(const Measurement& m) noexcept {
  if (sliding_ || m.applied_count < 2 || m.applied_seq == kNoSeq || m.applied_seq == last_tracked_seq_) return;
  // A shadow may have missed the applied sample (it answers nobody, so a busy
  // host can make it skip one): compare at the next one it has. The shift is
  // cumulative, so that one corrects the integral as well.
  const Produced& p = produced_[m.applied_seq % kProduced];
  if (p.seq != m.applied_seq) return;
  // Shift the integral, and what was produced since, by the difference: as
  // if this law's outputs had been the applied ones all along.
  const double delta = output_of_applied(m) - p.output;
  controller_->shift_output(delta);
  for (auto& q : produced_) {
    if (q.seq != kNoSeq && q.seq > m.applied_seq) q.output += delta;
  }
  last_tracked_seq_ = m.applied_seq;
}

}  // namespace hilnet
