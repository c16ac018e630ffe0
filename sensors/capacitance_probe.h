// Capacitance gauge with its conditioning electronics (Lion Precision PX405HC in the thesis).
#pragma once

namespace hilnet::sensors {

// Linear gain_v_per_m up to rolloff_start_m; beyond it the sensitivity rolls off
// smoothly (tanh) so the output approaches gain * range_m and never exceeds it.
struct CapacitanceProbe {
  double gain_v_per_m = 3.937e4;
  double range_m = 305e-6;
  double rolloff_start_m = 280e-6;

  // Real-time safe.
  double volts(double displacement_m) const noexcept;
};

}  // namespace hilnet::sensors
