#include "plant_server/bearing_plant.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hilnet {

BearingPlant::BearingPlant(const BearingParams& p)
    : p_(p), dac_(p.dac_bits, p.dac_range_v), adc_(p.adc_bits, p.adc_range_v) {
  if (!(p.mass_kg > 0)) throw std::invalid_argument("bearing.mass_kg must be > 0");
  if (!(p.nominal_gap_m > 0)) throw std::invalid_argument("bearing.nominal_gap_m must be > 0");
  if (std::fabs(p.initial_position_m) >= p.nominal_gap_m) {
    throw std::invalid_argument("bearing.initial_position_m must lie between the pole faces");
  }
  if (p.substeps < 1) throw std::invalid_argument("bearing.substeps must be >= 1");
}

std::vector<std::string> BearingPlant::state_names() const {
  return {"position_m", "velocity_m_per_s", "mode_displacement_m", "mode_velocity_m_per_s",
          "coil1_current_a", "coil2_current_a", "filter_output_v"};
}

std::vector<bool> BearingPlant::active_states() const {
  const bool amp = p_.amplifier.bandwidth_hz > 0.0;
  return {true, true, p_.mode.enabled, p_.mode.enabled, amp, amp, p_.rc_filter.has_dynamics()};
}

std::vector<std::string> BearingPlant::truth_names() const {
  if (p_.junction.enabled) {
    return {"true_position_m", "coil1_current_a", "coil2_current_a", "probe_output_v", "junction_output_v"};
  }
  return {"true_position_m", "coil1_current_a", "coil2_current_a"};
}

double BearingPlant::current_limit_a() const noexcept {
  return std::min(p_.amplifier.limit_a, p_.amplifier.gain_a_per_v * dac_.to_value(dac_.max_code()));
}

PlantDescriptor BearingPlant::descriptor(const std::string& instance, double sample_rate_hz) const {
  PlantDescriptor d;
  d.plant = kind();
  d.instance = instance;
  d.sample_rate_hz = sample_rate_hz;
  const double v_per_m = p_.probe.gain_v_per_m * p_.rc_filter.gain;
  d.measurements.push_back({"position", "m", adc_.quantum() / v_per_m, adc_.quantum(), 0.0,
                            adc_.to_value(adc_.min_code()) / v_per_m,
                            adc_.to_value(adc_.max_code()) / v_per_m, 0.0});
  const double a_per_count = p_.amplifier.gain_a_per_v * dac_.quantum();
  for (const char* name : {"coil1_current", "coil2_current"}) {
    d.commands.push_back({name, "A", a_per_count, dac_.quantum(), 0.0,
                          std::max(-current_limit_a(), p_.amplifier.gain_a_per_v * dac_.to_value(dac_.min_code())),
                          current_limit_a(), p_.bias_current_a});
  }
  return d;
}

void BearingPlant::initial_state(StateVector& x) const noexcept {
  x.fill(0.0);
  x[kPosition] = p_.initial_position_m;
  x[kCoil1] = p_.bias_current_a;
  x[kCoil2] = p_.bias_current_a;
  x[kFilter] = p_.rc_filter.gain * filter_input_v(0.0, x);
}

double BearingPlant::net_force_n(double x, double i1, double i2) const noexcept {
  // (2.26): actuator 2 pulls towards +x, actuator 1 towards -x. A gap never goes
  // below zero (the target stops at the face), so the force stays finite.
  const double g1 = p_.permeability_offset_m + std::max(0.0, p_.nominal_gap_m + x);
  const double g2 = p_.permeability_offset_m + std::max(0.0, p_.nominal_gap_m - x);
  const double f2 = p_.actuator2_constant_n_m2_per_a2 * (i2 / g2) * (i2 / g2);
  const double f1 = p_.actuator1_constant_n_m2_per_a2 * (i1 / g1) * (i1 / g1);
  return f2 - f1;
}

double BearingPlant::coil_current(const StateVector& x, const ChannelValues& held, int coil) const noexcept {
  if (p_.amplifier.bandwidth_hz > 0.0) return x[coil == 0 ? kCoil1 : kCoil2];
  return p_.amplifier.target_a(held[coil]);
}

double BearingPlant::sensed_position_m(const StateVector& x) const noexcept {
  return x[kPosition] + (p_.mode.enabled ? x[kModeDisp] : 0.0);
}

double BearingPlant::filter_input_v(double t_s, const StateVector& x) const noexcept {
  const double v_i = p_.probe.volts(sensed_position_m(x));
  if (!p_.junction.enabled) return v_i;
  return p_.junction.input_gain * v_i + p_.junction.source_gain * p_.junction.source.value(t_s);
}

void BearingPlant::derivatives(double t, const StateVector& x, const ChannelValues& held,
                               StateVector& xdot) const noexcept {
  const double i1 = coil_current(x, held, 0);
  const double i2 = coil_current(x, held, 1);
  const double f_mag = net_force_n(x[kPosition], i1, i2);
  const double f_flex = p_.flexure_enabled ? -p_.flexure_stiffness_n_per_m * x[kPosition] : 0.0;
  const double f = f_mag + f_flex - p_.damping_n_s_per_m * x[kVelocity] + p_.disturbance_force_n;
  xdot[kPosition] = x[kVelocity];
  xdot[kVelocity] = f / (p_.mass_kg + p_.added_mass_kg);
  if (p_.mode.enabled) {
    const double w = 2.0 * std::numbers::pi * p_.mode.frequency_hz;
    xdot[kModeDisp] = x[kModeVel];
    xdot[kModeVel] = -2.0 * p_.mode.damping_ratio * w * x[kModeVel] - w * w * x[kModeDisp] +
                     p_.mode.participation * f_mag / (p_.mass_kg + p_.added_mass_kg);
  } else {
    xdot[kModeDisp] = 0.0;
    xdot[kModeVel] = 0.0;
  }
  if (p_.amplifier.bandwidth_hz > 0.0) {
    xdot[kCoil1] = p_.amplifier.derivative(x[kCoil1], held[0]);
    xdot[kCoil2] = p_.amplifier.derivative(x[kCoil2], held[1]);
  } else {
    xdot[kCoil1] = 0.0;  // unused: an ideal amplifier has no current state
    xdot[kCoil2] = 0.0;
  }
  xdot[kFilter] = p_.rc_filter.has_dynamics() ? p_.rc_filter.derivative(x[kFilter], filter_input_v(t, x)) : 0.0;
}

bool BearingPlant::constrain(StateVector& x) const noexcept {
  const double lo = -p_.nominal_gap_m;  // face of actuator 1
  const double hi = p_.nominal_gap_m;   // face of actuator 2
  if (x[kPosition] <= lo) {
    x[kPosition] = lo;
    x[kVelocity] = std::max(0.0, x[kVelocity]);
    return true;
  }
  if (x[kPosition] >= hi) {
    x[kPosition] = hi;
    x[kVelocity] = std::min(0.0, x[kVelocity]);
    return true;
  }
  return false;
}

double BearingPlant::adc_input_v(double t_s, const StateVector& x) const noexcept {
  if (p_.rc_filter.has_dynamics()) return x[kFilter];
  return p_.rc_filter.gain * filter_input_v(t_s, x);
}

void BearingPlant::sense(double t_s, const StateVector& x, std::array<int32_t, kMaxChannels>& counts) const noexcept {
  counts[0] = adc_.to_code(adc_input_v(t_s, x));
}

ActuationResult BearingPlant::actuate(const ChannelValues& command, ChannelValues& held,
                                      ChannelValues& applied) const noexcept {
  ActuationResult r;
  const double limit = current_limit_a();
  const double gain = p_.amplifier.gain_a_per_v;
  for (int j = 0; j < 2; ++j) {
    double i = command[j];
    if (i > limit || i < -limit) {
      i = std::clamp(i, -limit, limit);
      r.clamped = true;
    }
    held[j] = dac_.quantize(i / gain);
    applied[j] = gain * held[j];
  }
  return r;
}

void BearingPlant::safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept {
  held[0] = held[1] = 0.0;
  applied[0] = applied[1] = 0.0;
}

void BearingPlant::truth(double t_s, const StateVector& x, double* out) const noexcept {
  out[0] = x[kPosition];
  out[1] = x[kCoil1];
  out[2] = x[kCoil2];
  if (p_.junction.enabled) {  // what the analyser measures (Fig. 3-6): V_i and V_o
    out[3] = p_.probe.volts(sensed_position_m(x));
    out[4] = filter_input_v(t_s, x);
  }
}

void BearingPlant::hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept {
  held[0] = command[0] / p_.amplifier.gain_a_per_v;
  held[1] = command[1] / p_.amplifier.gain_a_per_v;
}

void BearingPlant::sensed_si(const StateVector& x, double* y) const noexcept {
  y[0] = adc_input_v(0.0, x) / (p_.probe.gain_v_per_m * p_.rc_filter.gain);
}

}  // namespace hilnet
