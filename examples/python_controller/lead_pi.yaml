# A controller file for a law written in Python (docs/extending.md).
# The parameters are (3.12)'s in SI units. Its lag gain, 25 over the lead's DC
# gain (1 - 0.481909)/(1 - 0.965508), is 1.664 V/V on converter volts: with
# the probe and RC filter's 1.9685e4 V/m and the amplifier's 0.127 A/V that is
# kp = 4161 A/m, and ki = kp (1 - 0.9601) / 200 us. Zeros and pole as
# frequencies, z = exp(-2 pi f T).
type: python
name: lead_pi
source: "Salvatore 1998, (3.12), as a PI with a lead on the measurement"
sample_rate_hz: 5000
module: lead_pi.py        # beside this file
class: LeadPI
params:                   # handed to LeadPI(params, plant) as a dict
  kp_a_per_m: 4161
  ki_a_per_m_s: 8.301e5
  lead_zero_hz: 27.93
  lead_pole_hz: 580.9
