# A 25 um step from the centre with the lead-lag (3.12), real time over Fast DDS.
# Thesis Fig. 3-8. Override any key with --set, e.g. --set duration_s=1.
scenario: bearing_step
description: "25 um step of the magnetic bearing, lead-lag (3.12), real time over DDS"
plant: bearing
mode: realtime            # realtime | lockstep | inprocess
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 3.0
sample_rate_hz: 5000
controller: leadlag_3_12  # deploy/controllers/leadlag_3_12.yaml
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02         # 100 samples without a valid command: coils off
  startup_grace_s: 0.5
realtime:
  actuation: on_arrival   # an ISR writing the D/A as soon as the answer arrives
  start_delay_s: 0.2
bearing:                  # every key optional; the thesis's values are the defaults
  structural_mode:
    enabled: false
