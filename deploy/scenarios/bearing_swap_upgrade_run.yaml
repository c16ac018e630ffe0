# One live swap to a new instance of the same lead-lag (3.12), in the middle of
# the 40 Hz, 50 um sine: a controller upgraded while the plant keeps running.
# Both track the sine alike, so any deviation from the run without the swap is
# the swap's own transient. Bumpless, the new instance runs as a shadow on the
# measurements and back-calculates its integral from the applied currents
# every sample; without, it starts from rest at the swap.
# bearing_swap_upgrade.yaml compares the two with the run without a swap.
scenario: bearing_swap_upgrade_run
description: "lead-lag (3.12) -> a new instance of (3.12) in the middle of the 40 Hz sine, lockstep"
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
  - controller: leadlag_3_12
    name: leadlag_new
    role: shadow
    strength: 5
    bumpless: true
swaps:
  - at_s: 0.5
    to: leadlag_new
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
