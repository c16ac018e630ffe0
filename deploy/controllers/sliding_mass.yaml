# Salvatore (1998) ch. 5: sliding control, variant 'mass'
# (mass: (5.27)-(5.52); mass_actuator_inside: (5.53)-(5.59); mass_actuator_outside: (5.60)-(5.65)).
# Uncertainty: 1.035 <= m <= 1.265 kg (5.31), 2.43e-6 <= C <= 2.97e-6 N m^2/A^2 (§5.5).
type: sliding
name: sliding_mass
source: "Salvatore 1998, ch. 5"
sample_rate_hz: 5000
variant: mass
lambda_rad_s: 750             # about the most the thesis reached with the two-sample mean
eta_m_per_s2: 10
velocity_estimate: two_sample_mean   # (5.47); backward_difference is (5.45)
mass_min_kg: 1.035
mass_max_kg: 1.265
actuator_constant_n_m2_per_a2: 2.69e-6        # mass variant: sqrt(C1 C2)
actuator_constant_min_n_m2_per_a2: 2.43e-6
actuator_constant_max_n_m2_per_a2: 2.97e-6
disturbance_bound_n: 0.2      # D: flexure and actuator mismatch forces over the 50 um sine
permeability_offset_m: 20.0e-6
nominal_gap_m: 260.0e-6
