# The same Python law with the lead-lag designed for 1 kHz
# (deploy/controllers/leadlag_1khz.yaml: gain 6, lag zero 10 Hz, lead zero
# 15 Hz, lead pole 400 Hz) in SI units: kp = 6 / 10.222 * 1.9685e4 V/m *
# 0.127 A/V = 1467 A/m, ki = kp (1 - 0.939101) / 1 ms.
type: python
name: lead_pi_1khz
source: "deploy/controllers/leadlag_1khz.yaml, as a PI with a lead on the measurement"
sample_rate_hz: 1000
module: lead_pi.py
class: LeadPI
params:
  kp_a_per_m: 1467.4
  ki_a_per_m_s: 8.936e4
  lead_zero_hz: 15
  lead_pole_hz: 400
