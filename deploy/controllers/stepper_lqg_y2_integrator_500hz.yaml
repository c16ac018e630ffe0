# stepper_lqg_y2_integrator designed for 1 kHz (the rate the stepper's loop
# closes at over CAN in hilnet can-vm's guest: stepper_can_realtime.yaml).
# The ZOH model, LQR and Kalman gains are computed at start for this rate; Q,
# R, Qe, Re and the disturbance input Lambda are the thesis's (8.31)-(8.33),
# Lambda as given for 2 kHz.
# The LQG of ch. 8 with one change: the integrator (8.6) takes the measured
# -y2 = q3 + q5 + q7 (interferometer) instead of the estimate of q3. With real
# stiction the coarse stage stops short and the estimator of (8.15)-(8.17),
# which has no friction state, stays biased (the thesis notes the bias); an
# integrator on the estimate then leaves that bias in y2, one on the
# measurement cannot. Same Q, R, Lambda, Qe, Re.
type: lqg
name: stepper_lqg_y2_integrator_500hz
source: "Salvatore 1998, (8.6)-(8.17), (8.31)-(8.33), integrator on the measured y2"
sample_rate_hz: 500
model: {}                      # the thesis's masses, springs and dampers (defaults)
q_diag: [0, 0, 1.0e12, 0, 1.0e14, 0, 1.0e18, 0, 1.0e20]
r_diag: [2, 1.2]
integrated_state: 2            # q3 (0-based), unused: the measured output is integrated
integrate_measured_output: true   # q_I integrates -y2 = q3 + q5 + q7 from the interferometer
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
