#include "plant_server/bearing_plant.h"

#include "plant_server/integrator.h"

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

BearingPlant::ActuatorGains BearingPlant::actuator_gains(double x) const noexcept {
  // A gap never goes below zero (the target stops at the face), so the force stays finite.
  const double g1 = p_.permeability_offset_m + std::max(0.0, p_.nominal_gap_m + x);
  const double g2 = p_.permeability_offset_m + std::max(0.0, p_.nominal_gap_m - x);
  return {p_.actuator2_constant_n_m2_per_a2 / (g2 * g2), p_.actuator1_constant_n_m2_per_a2 / (g1 * g1)};
}

double BearingPlant::net_force_n(double x, double i1, double i2) const noexcept {
  // (2.26): actuator 2 pulls towards +x, actuator 1 towards -x.
  const ActuatorGains k = actuator_gains(x);
  return k.pull_plus * i2 * i2 - k.pull_minus * i1 * i1;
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

// The amplifier's target is held over the step, so each coil current is
// i(s) = target + d exp(-w s), d = i(0) - target: exact in closed form. Its fast
// part would still reach RK4 through the force (k i^2 / g^2 has d exp(-w s) and
// d^2 exp(-2 w s) terms, w h = 3.8 at 4 substeps of 50 us), which Simpson-like
// stage weights integrate badly. So RK4 runs the slow motion with the currents
// at their targets, and the force's transient, taken at the step's starting
// gaps (the target moves far less than a micrometre in a step), is integrated
// exactly into velocity and position.
void BearingPlant::integrate(double t, double h, const ChannelValues& held, StateVector& x) const noexcept {
  if (p_.integrator == BearingParams::Integrator::kRk4 || p_.amplifier.bandwidth_hz <= 0.0) {
    rk4_step(*this, t, h, held, x);
    return;
  }
  const double w = 2.0 * std::numbers::pi * p_.amplifier.bandwidth_hz;
  const double target1 = p_.amplifier.target_a(held[0]), target2 = p_.amplifier.target_a(held[1]);
  const double d1 = x[kCoil1] - target1, d2 = x[kCoil2] - target2;
  const ActuatorGains k = actuator_gains(x[kPosition]);
  // Transient force c_once exp(-w s) + c_twice exp(-2 w s), in newtons.
  const double c_once = 2.0 * (k.pull_plus * target2 * d2 - k.pull_minus * target1 * d1);
  const double c_twice = k.pull_plus * d2 * d2 - k.pull_minus * d1 * d1;
  // Over [0, h]: integral of exp(-l s) is (1 - exp(-l h)) / l, and of (h - s) exp(-l s)
  // is h / l - (1 - exp(-l h)) / l^2 (the second integral of the acceleration).
  const double decay = std::exp(-w * h), decay_twice = decay * decay;
  const double once_v = (1.0 - decay) / w, twice_v = (1.0 - decay_twice) / (2.0 * w);
  // h / l - (1 - exp(-l h)) / l^2 cancels when l h is small: then its series.
  auto second_integral = [h](double l, double first) {
    const double lh = l * h;
    return lh < 1e-3 ? h * h * (0.5 - lh / 6.0 + lh * lh / 24.0) : (h - first) / l;
  };
  const double once_x = second_integral(w, once_v), twice_x = second_integral(2.0 * w, twice_v);
  const double mass = p_.mass_kg + p_.added_mass_kg;
  const double dv = (c_once * once_v + c_twice * twice_v) / mass;
  const double dx = (c_once * once_x + c_twice * twice_x) / mass;
  x[kCoil1] = target1;
  x[kCoil2] = target2;
  rk4_step(*this, t, h, held, x);  // the currents' derivatives are zero at their targets
  x[kCoil1] = target1 + d1 * decay;
  x[kCoil2] = target2 + d2 * decay;
  x[kPosition] += dx;
  x[kVelocity] += dv;
  if (p_.mode.enabled) {  // the mode feels the same magnetic force, scaled by its participation
    x[kModeDisp] += p_.mode.participation * dx;
    x[kModeVel] += p_.mode.participation * dv;
  }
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
