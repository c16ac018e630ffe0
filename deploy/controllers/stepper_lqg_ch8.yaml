# Salvatore (1998) ch. 8: LQG of the wafer stepper, designed at configure time.
# ZOH model at 2 kHz; integrator on q3 (8.6)-(8.11); Q (8.13) weights q3, q5,
# q7 and the integrator by 1/(1e-6)^2, 1/(1e-7)^2, 1/(1e-9)^2, 1/(1e-10)^2;
# R (8.14); current estimator (8.15)-(8.17) with the steady-state Kalman gain
# for Lambda (8.31), Qe (8.32), Re (8.33); references on q3 and q4 (§8.7):
# y2 = -q3 - q5 - q7 with q5 = q7 = 0 commanded, so q3_ref = -y2_ref.
type: lqg
name: stepper_lqg_ch8
source: "Salvatore 1998, (8.6)-(8.17), (8.31)-(8.33)"
sample_rate_hz: 2000
model: {}                      # the thesis's masses, springs and dampers (defaults)
q_diag: [0, 0, 1.0e12, 0, 1.0e14, 0, 1.0e18, 0, 1.0e20]
r_diag: [2, 1.2]
integrated_state: 2            # q3 (0-based)
lambda:                        # (8.31): friction (as -F1) and floor vibration
  - [2.5e-10, -1.25e-7]
  - [1.0e-6, -5.0e-4]
  - [-2.75e-9, 3.3e-11]
  - [-1.1e-5, -2.0e-7]
  - [2.5e-9, 0]
  - [1.0e-5, 0]
  - [6.0e-13, 0]
  - [3.6e-9, 0]
qe_diag: [100, 1]
re_diag: [5.2e-13, 5.2e-15]
reference_channel: y2
position_state: 2
reference_gain: -1
velocity_reference: true
