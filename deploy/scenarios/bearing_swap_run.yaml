# One live swap: the lead-lag (3.12) hands the bearing to the sliding
# controller in the middle of the 40 Hz, 50 um sine (Figs. 3-12, 5-8). The
# sliding controller runs as a shadow from the start, tracking what the plant
# applies, and takes over at swap time with a higher ownership strength; the
# lead-lag becomes a hot standby. bearing_swap.yaml compares this with the
# run without the swap, and with the swap without bumpless initialisation.
scenario: bearing_swap_run
description: "lead-lag (3.12) -> sliding (5.27) in the middle of the 40 Hz sine, lockstep"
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
  - controller: sliding_mass
    name: sliding
    role: shadow
    strength: 5
    bumpless: true
swaps:
  - at_s: 0.5
    to: sliding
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
