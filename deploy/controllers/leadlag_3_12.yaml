# Salvatore (1998) eq. (3.12): the re-designed, faster lead-lag.
#   C(z) = 25 (z - 0.9601)/(z - 1) * (z - 0.965508)/(z - 0.481909)
# (the printed lead denominator "0.481909" is the pole; SPEC.md §1).
# Converter volts in and out, as on the DSP: A/D volts in, D/A volts out.
type: lead_lag
name: leadlag_3_12
source: "Salvatore 1998, (3.12)"
sample_rate_hz: 5000
gain: 25
lag_zero: 0.9601
lead_zero: 0.965508
lead_pole: 0.481909
output_limit_v: 10      # D/A range: anti-windup clamp
