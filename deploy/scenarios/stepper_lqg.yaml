# Thesis ch. 8: four cubic 20 mm steps (+20, -20, +20, -20 mm), each followed,
# after 100 ms of settling, by a 500 ms exposure window in which the mirror
# error must stay below 10 nm RMS,
# with the LQG of ch. 8, its integrator on the measured -y2 (interferometer):
# 1.01 nm, the spec met. The thesis integrates the estimate of q3 instead
# (stepper_lqg_thesis.yaml, controller stepper_lqg_ch8): with the coarse stage
# stuck short under the 10 N friction, that estimate stays biased and the
# worst window is 201 nm (docs/results.md). Lockstep, d = 0.
#   ./hilnet run deploy/scenarios/stepper_lqg.yaml --out runs/lqg
#   ... --set mode=realtime          (over DDS in real time at 2 kHz)
#   ... --set lockstep.latency_s=5e-4 (added loop latency)
scenario: stepper_lqg
description: "wafer stepper, 4 x 20 mm cubic steps, LQG of ch. 8 with its integrator on the measured y2"
plant: stepper
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 4.6
sample_rate_hz: 2000
controller: stepper_lqg_y2_integrator
reference:
  type: cubic_steps
  offset_m: 0.0
  step_m: 0.02
  rise_time_s: 0.5
  step_interval_s: 1.1
  steps: 4
  exposure_delay_s: 0.1   # settling allowance before the exposure (the thesis names none; see docs/results.md)
  exposure_s: 0.5
  start_s: 0.1
lockstep:
  latency_s: 0.0
watchdog:
  timeout_s: 0.02
