# Thesis ch. 8: four cubic 20 mm steps (+20, -20, +20, -20 mm), each followed,
# after 100 ms of settling, by a 500 ms exposure window in which the mirror
# error must stay below 10 nm RMS,
# with the LQG of ch. 8 as the thesis has it (integrator on the estimate of q3,
# current estimator). Lockstep, d = 0. It misses the spec here (201 nm): the
# coarse stage sticks short under the 10 N friction and the estimate, with no
# friction state, stays biased (docs/results.md; stepper_fidelity.yaml shows it
# under the friction models a fixed-step simulation would use).
# stepper_lqg.yaml runs the variant that meets the spec.
#   ./hilnet run deploy/scenarios/stepper_lqg_thesis.yaml --out runs/lqg_thesis
#   ... --set mode=realtime          (over DDS in real time at 2 kHz)
#   ... --set lockstep.latency_s=5e-4 (added loop latency)
scenario: stepper_lqg_thesis
description: "wafer stepper, 4 x 20 mm cubic steps, LQG of ch. 8 as the thesis has it (integrator on the estimate of q3)"
plant: stepper
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 4.6
sample_rate_hz: 2000
controller: stepper_lqg_ch8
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
