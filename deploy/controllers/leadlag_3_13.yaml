# Salvatore (1998) eq. (3.13): same 100 Hz bandwidth, lag zero well below the lead pole.
#   C(z) = 34.8557 (z - 0.9513307)/(z - 1) * (z - 0.9811504)/(z - 0.26996)
type: lead_lag
name: leadlag_3_13
source: "Salvatore 1998, (3.13)"
sample_rate_hz: 5000
gain: 34.8557
lag_zero: 0.9513307
lead_zero: 0.9811504
lead_pole: 0.26996
output_limit_v: 10
