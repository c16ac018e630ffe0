# Thesis ch. 7: four cubic 20 mm steps (+20, -20, +20, -20 mm), each followed,
# after 100 ms of settling, by a 500 ms exposure window in which the mirror
# error must stay below 10 nm RMS,
# with the decoupled classical controller (7.38)-(7.39). Lockstep, d = 0.
#   ./hilnet run deploy/scenarios/stepper_classical.yaml --out runs/classical
#   ... --set mode=realtime          (over DDS in real time at 2 kHz)
#   ... --set lockstep.latency_s=5e-4 (added loop latency)
scenario: stepper_classical
description: "wafer stepper, 4 x 20 mm cubic steps, classical decoupled lead-lag (7.38)-(7.39)"
plant: stepper
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 4.6
sample_rate_hz: 2000
controller: stepper_classical_7_38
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
