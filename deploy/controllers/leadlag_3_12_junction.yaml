# (3.12) for the loop-transmission setup of Fig. 3-6: the summing junction
# passes only 1/11 of the probe's signal back to the A/D, so the DSP's gain is
# 11 x 25 = 275 while measuring. The loop the junction closes is then (3.12)'s,
# and -V_i/11 / V_o is (3.12)'s negative loop transmission. (With gain 25 the
# loop gain is 1/11 of the design and the target falls onto a pole face: the
# flexure's 2218 N/m does not hold the magnets' negative stiffness.)
type: lead_lag
name: leadlag_3_12_junction
source: "Salvatore 1998, (3.12), gain x 11 behind the (3.11) junction"
sample_rate_hz: 5000
gain: 275
lag_zero: 0.9601
lead_zero: 0.965508
lead_pole: 0.481909
output_limit_v: 10      # D/A range: anti-windup clamp
