# A lead-lag of the form of (3.12) designed for 1 kHz, for the scale
# benchmark (N loops on one host). (3.12) itself cannot move to 1 kHz: its
# lead pole (3650 rad/s, 581 Hz) lies above the 500 Hz Nyquist frequency.
# Designed on the linearised plant 23.913/(s^2 - 17080.745) [m/A] with the
# probe and RC filter (1.9685e4 V/m, 670 Hz), the amplifier (0.127 A/V), ZOH
# at 1 kHz and 150 us of loop latency: lag zero 10 Hz, lead zero 15 Hz,
# lead pole 400 Hz (z = e^{-2 pi f T}), gain 6. The same model gives (3.12)
# at 5 kHz a 91.3 Hz crossover and 32.1 deg of phase margin (measured:
# 91.1 Hz, 31.5 deg); for this one, 51.6 Hz and 35.7 deg.
type: lead_lag
name: leadlag_1khz
source: "designed here for 1 kHz, the form of Salvatore 1998 (3.12)"
sample_rate_hz: 1000
gain: 6
lag_zero: 0.939101
lead_zero: 0.910106
lead_pole: 0.081059
output_limit_v: 10
