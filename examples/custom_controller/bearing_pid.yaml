# A controller file for a law compiled outside hilnet (docs/extending.md).
# PID gains from (3.12) in SI units (see bearing_pid.cc): its PI with the
# lead on the measurement, near the 91 Hz crossover, is about kp 8.9e3 A/m,
# ki 8.3e5 A/(m s), kd 23.7 A s/m, and the lead's pole gives tau 274 us;
# (3.12) applies only its own 4161 A/m to the reference: set-point weight 0.47.
type: plugin
name: bearing_pid
source: "examples/custom_controller/bearing_pid.cc"
sample_rate_hz: 5000
library: build/libbearing_pid.so   # relative to this file: where CMakeLists.txt's comment builds it
params:                            # read by the plugin, with hilnet's one-line errors
  kp_a_per_m: 8891
  ki_a_per_m_s: 8.3e5
  kd_a_s_per_m: 23.7
  tau_s: 274.0e-6
  setpoint_weight: 0.47
