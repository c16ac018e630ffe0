# Live tuning at a sample: the lead-lag (3.12) holds the 40 Hz, 50 um sine
# and its gain goes from 25 to 30 at 0.5 s, as `hilnet control set bearing
# leadlag gain=30` does by hand. The agent re-designs off the loop ahead of
# time; the loop swaps the new law in at the sample, keeping the lead's state
# and the integral. bearing_tune.yaml compares this with both gains throughout.
scenario: bearing_tune_run
description: "(3.12) gain 25 -> 30 at 0.5 s in the middle of the 40 Hz sine, lockstep"
plant: bearing
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 1.0
sample_rate_hz: 5000
controller: leadlag_3_12
controller_client:
  name: leadlag
tunings:
  - at_s: 0.5
    controller: leadlag
    set: {gain: 30}
reference:
  type: sine
  amplitude_m: 50.0e-6
  frequency_hz: 40
  start_s: 0.1
lockstep:
  latency_s: 30.0e-6
