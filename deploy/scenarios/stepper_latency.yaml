# The stepper's exposure spec against loop latency: the answer to sample k
# takes effect at t_k + d (lockstep, simulated time), d from 0 to 2 ms, for the
# classical design and both LQGs. metrics.controllers.NAME.spec_loss_delay_s
# is the smallest d in the sweep at which the worst window exceeds 10 nm RMS.
#   ./hilnet run deploy/scenarios/stepper_latency.yaml --out runs/latency
study: latency
scenario: stepper_latency
description: "wafer stepper exposure RMS against added loop latency"
base: stepper_lqg.yaml
controllers: [stepper_classical_7_38, stepper_lqg_ch8, stepper_lqg_y2_integrator]
latency_s: [0, 5.0e-5, 1.0e-4, 2.5e-4, 5.0e-4, 7.5e-4, 1.0e-3, 1.5e-3, 2.0e-3]
