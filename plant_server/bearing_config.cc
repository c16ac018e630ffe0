#include "plant_server/bearing_config.h"

namespace hilnet {

BearingParams parse_bearing_params(ConfigNode n) {
  BearingParams p;
  p.mass_kg = n.number("mass_kg", p.mass_kg, 1e-3, 1e3);
  p.added_mass_kg = n.number("added_mass_kg", p.added_mass_kg, 0, 1e3);
  p.flexure_enabled = n.boolean("flexure_enabled", p.flexure_enabled);
  p.flexure_stiffness_n_per_m = n.number("flexure_stiffness_n_per_m", p.flexure_stiffness_n_per_m, 0, 1e9);
  p.damping_n_s_per_m = n.number("damping_n_s_per_m", p.damping_n_s_per_m, 0, 1e6);
  p.actuator1_constant_n_m2_per_a2 = n.number("actuator1_constant_n_m2_per_a2", p.actuator1_constant_n_m2_per_a2, 1e-9, 1e-3);
  p.actuator2_constant_n_m2_per_a2 = n.number("actuator2_constant_n_m2_per_a2", p.actuator2_constant_n_m2_per_a2, 1e-9, 1e-3);
  p.permeability_offset_m = n.number("permeability_offset_m", p.permeability_offset_m, 0, 1e-2);
  p.nominal_gap_m = n.number("nominal_gap_m", p.nominal_gap_m, 1e-6, 1e-2);
  p.bias_current_a = n.number("bias_current_a", p.bias_current_a, 0, 100);
  p.disturbance_force_n = n.number("disturbance_force_n", p.disturbance_force_n, -1e4, 1e4);
  p.initial_position_m = n.number("initial_position_m", p.initial_position_m, -1e-2, 1e-2);
  if (std::abs(p.initial_position_m) >= p.nominal_gap_m) {
    n.fail("initial_position_m", "must lie between the pole faces (|x| < nominal_gap_m)");
  }
  ConfigNode mode = n.child("structural_mode");
  p.mode.enabled = mode.boolean("enabled", p.mode.enabled);
  p.mode.frequency_hz = mode.number("frequency_hz", p.mode.frequency_hz, 1, 1e5);
  p.mode.damping_ratio = mode.number("damping_ratio", p.mode.damping_ratio, 0, 10);
  p.mode.participation = mode.number("participation", p.mode.participation, -10, 10);
  mode.finish();
  ConfigNode dac = n.child("dac");
  p.dac_bits = static_cast<int>(dac.integer("bits", p.dac_bits, 2, 24));
  p.dac_range_v = dac.number("range_v", p.dac_range_v, 1e-3, 1e3);
  dac.finish();
  ConfigNode amp = n.child("amplifier");
  p.amplifier.gain_a_per_v = amp.number("gain_a_per_v", p.amplifier.gain_a_per_v, 1e-6, 1e3);
  p.amplifier.limit_a = amp.number("limit_a", p.amplifier.limit_a, 1e-6, 1e3);
  p.amplifier.bandwidth_hz = amp.number("bandwidth_hz", p.amplifier.bandwidth_hz, 0, 1e6);
  amp.finish();
  ConfigNode probe = n.child("probe");
  p.probe.gain_v_per_m = probe.number("gain_v_per_m", p.probe.gain_v_per_m, 1, 1e9);
  p.probe.range_m = probe.number("range_m", p.probe.range_m, 1e-6, 1);
  p.probe.rolloff_start_m = probe.number("rolloff_start_m", p.probe.rolloff_start_m, 0, 1);
  if (p.probe.rolloff_start_m >= p.probe.range_m) probe.fail("rolloff_start_m", "must be below range_m");
  probe.finish();
  ConfigNode rc = n.child("rc_filter");
  p.rc_filter.gain = rc.number("gain", p.rc_filter.gain, 1e-6, 1e3);
  p.rc_filter.bandwidth_hz = rc.number("bandwidth_hz", p.rc_filter.bandwidth_hz, 0, 1e7);
  rc.finish();
  ConfigNode adc = n.child("adc");
  p.adc_bits = static_cast<int>(adc.integer("bits", p.adc_bits, 2, 24));
  p.adc_range_v = adc.number("range_v", p.adc_range_v, 1e-3, 1e3);
  adc.finish();
  const std::string integrator = n.text("integrator", "exact_current", {"exact_current", "rk4"});
  p.integrator = integrator == "rk4" ? BearingParams::Integrator::kRk4 : BearingParams::Integrator::kExactCurrent;
  p.substeps = static_cast<int>(n.integer("substeps", p.substeps, 1, 1000));
  n.finish();
  return p;
}

}  // namespace hilnet
