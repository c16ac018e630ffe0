# One live swap between two lead-lags, (3.12) -> (3.13), in the middle of the
# 40 Hz, 50 um sine. Unlike sliding control, a lead-lag has integrating state
# (the lag's integral part carries the bias currents): bumpless, it is matched
# to the applied currents at the swap; without, (3.13) starts from rest.
# bearing_swap_leadlag.yaml compares the two with the runs without a swap.
scenario: bearing_swap_leadlag_run
description: "lead-lag (3.12) -> lead-lag (3.13) in the middle of the 40 Hz sine, lockstep"
plant: bearing
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 1.0
sample_rate_hz: 5000
controller: leadlag_3_12
controller_client:
  name: leadlag
  strength: 10
extra_controllers:
  - controller: leadlag_3_13
    name: leadlag_3_13
    role: shadow
    strength: 5
    bumpless: true
swaps:
  - at_s: 0.5
    to: leadlag_3_13
    previous: standby
reference:
  type: sine
  amplitude_m: 50.0e-6
  frequency_hz: 40
  start_s: 0.1
lockstep:
  latency_s: 30.0e-6
safety:
  failover_after_samples: 10   # the strongest controller heard commands; another takes over after 2 ms of silence
watchdog:
  timeout_s: 0.02
