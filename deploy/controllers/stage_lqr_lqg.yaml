# Hu & Kim: the maglev stage's controller, one process for all nine phase
# currents (the horizontal and vertical designs share the commutation, which
# needs every DOF: the in-plane positions and the gaps).
# Horizontal: integrator-augmented LQR, Q and R of (21)-(22) (SPEC.md §3:
# reproduces the paper's closed-loop poles). Vertical: reduced-order LQG with
# integrators (25)-(29); (30) is garbled in the text, so Q is our choice:
# displacements 1e10, 1e9, 1e9 (z, theta, psi), velocities 100, integrators
# 1e12, 1e11, 1e11. Weights of the horizontal design's size (1e4 on z) leave
# the 345 rad/s bearing mode almost undamped (100 % overshoot, 0.8 s to settle);
# these settle a 5 um z step in 7 ms. The velocity estimator's gain comes from
# (37)-(38) with the noise intensities below.
type: stage_lqr_lqg
name: stage_lqr_lqg
source: "Hu & Kim, (21)-(22), (25)-(29), (37)-(38)"
sample_rate_hz: 5000
q_horizontal: [1.0e4, 1.0e4, 1.0e5, 1, 1, 1, 1.0e8, 1.0e8, 1.0e10]
r_horizontal: [1, 1, 1]
q_vertical: [1.0e10, 1.0e9, 1.0e9, 100, 100, 100, 1.0e12, 1.0e11, 1.0e11]
r_vertical: [1, 1, 1]
# Psi: the plant's acoustic force and torques as accelerations' intensities,
# (2 mN / m)^2 * 1 ms, (0.1 mN m / Ixx)^2 * 1 ms, (0.1 mN m / Iyy)^2 * 1 ms.
process_noise_vertical: [1.15e-10, 9.2e-9, 1.6e-8]
# Theta: displacement noise intensities, above the 15 nm quantisation's so
# the estimator's poles sit near -1000 rad/s, a fifth of the 5 kHz rate.
measurement_noise_vertical: [1.0e-16, 1.0e-14, 1.0e-14]
gap_compensation: true
