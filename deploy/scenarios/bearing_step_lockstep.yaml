# The same 25 um step in lockstep: simulated time, the answer to sample k applied
# at t_k + 30 us (the thesis's ISR time, §5.4.1). Deterministic.
scenario: bearing_step_lockstep
description: "25 um step of the magnetic bearing, lead-lag (3.12), lockstep with d = 30 us"
plant: bearing
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 3.0
sample_rate_hz: 5000
controller: leadlag_3_12
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
lockstep:
  latency_s: 30.0e-6
watchdog:
  timeout_s: 0.02
