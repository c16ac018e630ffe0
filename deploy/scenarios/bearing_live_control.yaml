# A plant to operate by hand: the lead-lag (3.12) holds the bearing after a
# 25 um step, the sliding controller (5.27) runs as a shadow. While it runs:
#   ./hilnet control list bearing --domain N          (hilnet run prints N)
#   ./hilnet control set bearing leadlag gain=30 --domain N
#   ./hilnet control activate bearing sliding --domain N
scenario: bearing_live_control
description: "lead-lag active, sliding shadow, real time, for hilnet control"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 30.0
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
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02
