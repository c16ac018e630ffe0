# Salvatore (1998) ch. 4: feedback linearisation (4.9) with the outer lead-lag (4.10),
#   Gc = 75 (z - 0.9601)/(z - 1) * (z - 0.965508)/(z - 0.481909),
# A/D volts of position error in, acceleration v [m/s^2] of the double integrator out.
type: feedback_linearization
name: feedback_linearization_4_10
source: "Salvatore 1998, (4.9)-(4.10)"
sample_rate_hz: 5000
gain: 75
lag_zero: 0.9601
lead_zero: 0.965508
lead_pole: 0.481909
output_limit_m_per_s2: 100   # anti-windup; about twice the centred bearing's full-current acceleration
model:                       # the controller's model of the plant (thesis values)
  mass_kg: 1.15
  actuator1_constant_n_m2_per_a2: 2.6e-6
  actuator2_constant_n_m2_per_a2: 2.79e-6
  permeability_offset_m: 20.0e-6
  nominal_gap_m: 260.0e-6
