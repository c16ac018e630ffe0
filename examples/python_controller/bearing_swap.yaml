# A live swap from the built-in lead-lag (3.12) to the Python law, in the
# middle of the 40 Hz, 50 um sine, then a live tuning of the Python law: the
# plant keeps running throughout. Lockstep over Fast DDS; real time:
# --set mode=realtime.
scenario: bearing_swap_python
description: "lead-lag (3.12) -> the Python PI with lead at 0.5 s, its gain tuned at 0.75 s"
plant: bearing
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 1.0
sample_rate_hz: 5000
controller: leadlag_3_12          # deploy/controllers/leadlag_3_12.yaml
controller_client:
  name: leadlag
  strength: 10
extra_controllers:
  - controller: lead_pi.yaml      # beside this scenario
    name: lead_pi
    role: shadow
    strength: 5
    bumpless: true
swaps:
  - at_s: 0.5
    to: lead_pi
    previous: standby
tunings:
  - at_s: 0.75
    controller: lead_pi
    set: {params.kp_a_per_m: 4500}
reference:
  type: sine
  amplitude_m: 50.0e-6
  frequency_hz: 40
  start_s: 0.1
safety:
  failover_after_samples: 10
watchdog:
  timeout_s: 0.02
