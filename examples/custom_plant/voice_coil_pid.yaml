# The PID of voice_coil_pid.py for the voice-coil stage, closed loop near
# 40 Hz with damping 0.7 on a 0.25 kg carriage and 8 N/A: kp = m wn^2 / Kf,
# kd = 2 zeta m wn / Kf, ki = kp wn / 8.
type: python
name: voice_coil_pid
source: "examples/custom_plant: a PID with a filtered derivative on the measurement"
sample_rate_hz: 1000
module: voice_coil_pid.py   # beside this file
class: VoiceCoilPid
params:
  kp_a_per_m: 1974
  ki_a_per_m_s: 6.2e4
  kd_a_s_per_m: 11.0
  derivative_filter_hz: 200
