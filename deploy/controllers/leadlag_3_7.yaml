# Salvatore (1998) eq. (3.7): the first design, ZOH of (s+162.231)/(s+2433.467) * (s+62.831)/s.
type: lead_lag
name: leadlag_3_7
source: "Salvatore 1998, (3.7)"
sample_rate_hz: 5000
gain: 21.02
lag_zero: 0.9874
lead_zero: 0.9743
lead_pole: 0.6147
output_limit_v: 10
