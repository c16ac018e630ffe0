# Salvatore (1998) ch. 7: the decoupled classical design of the wafer stepper.
# Outputs by T0 (7.27): ya = y2, yb = y2 - y1; inputs by Ti (7.29), the inverse
# of the free-mass matrix (7.28); the same lead-lag (7.32) on both loops,
# pole-zero mapped at 2 kHz to (7.38)-(7.39):
#   lead (8.153 z - 7.775)/(z - 0.6223), lag (2.651e4 z - 2.459e4)/(z - 1).
# Loop units: metres in, m/s^2 out (the free masses' accelerations Fa, Fb).
type: mimo_lead_lag
name: stepper_classical_7_38
source: "Salvatore 1998, (7.27)-(7.29), (7.38)-(7.39)"
sample_rate_hz: 2000
reference_channel: y2          # both loops follow the y2 reference (ya_ref = yb_ref)
output_transform: [[0, 1], [-1, 1]]
# (7.28): [[-1/m1, -1/(m3+m4)], [-1/m1 - 1/m2, 1/m2]] with m1 = 500, m2 = 50, m3 + m4 = 15 kg
input_transform_inverse: [[-0.002, -0.0666666666666667], [-0.022, 0.02]]
loop:
  gain: 216138.03          # 8.153 * 2.651e4: K of K (z - lag_zero)(z - lead_zero) / ((z - 1)(z - lead_pole))
  lag_zero: 0.927574500    # 2.459e4 / 2.651e4
  lead_zero: 0.953636698   # 7.775 / 8.153
  lead_pole: 0.6223
  output_limit: 30         # m/s^2: anti-windup clamp of each loop (F1 = 200 N is about 15 m/s^2 of Fa)
