# (3.12) moved to 1 kHz for the scale benchmark (N loops on one host): each
# zero and pole mapped by pole-zero matching, z_1k = z_5k^5 (z = e^{sT}), and
# the gain set so that |C| at the 90 Hz crossover equals (3.12)'s at 5 kHz.
# The longer sample costs phase (the ZOH's half sample is 0.5 ms): this loop
# is for counting deadlines, not for the thesis's figures.
type: lead_lag
name: leadlag_3_12_1khz
source: "Salvatore 1998, (3.12), pole-zero matched to 1 kHz"
sample_rate_hz: 1000
gain: 10.97
lag_zero: 0.815797
lead_zero: 0.839034
lead_pole: 0.025991
output_limit_v: 10
