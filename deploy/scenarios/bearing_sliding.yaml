# Thesis Figs. 5-6 to 5-11: sliding control (mass uncertainty) tracking the 40 Hz,
# 50 um sine with lambda = 600 and 1000 rad/s, eta = 10. Each run leaves
# runs/<label>/sliding.png: trajectory, tracking error, and the sliding
# variable s inside the boundary layer +-Phi.
#   ./hilnet run deploy/scenarios/bearing_sliding.yaml --out runs/sliding
study: sliding
scenario: bearing_sliding
description: "sliding control of the 40 Hz sine, lambda 600 and 1000 rad/s"
base: bearing_step_lockstep.yaml
controllers: [sliding_mass]
lambda_rad_s: [600, 1000]
amplitude_m: 50e-6
frequency_hz: 40
settle_s: 0.5
set:
  duration_s: 1.0
  controller_params.eta_m_per_s2: 10
