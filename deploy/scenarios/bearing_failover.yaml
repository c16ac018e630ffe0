# Failover: the active lead-lag (3.12) is killed at 1 s; a hot standby (the
# same law, a lower ownership strength) has published all along, tracking the
# applied currents, and the plant takes its commands once the dead owner has
# been silent for safety.failover_after_samples. The plant reports the
# takeover in samples (summary.json: takeovers).
#   ./hilnet run deploy/scenarios/bearing_failover.yaml --out runs/failover
scenario: bearing_failover
description: "active lead-lag killed at 1 s, hot standby takes over, real time"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 2.0
sample_rate_hz: 5000
controller: leadlag_3_12
controller_client:
  name: leadlag_a
  strength: 10
extra_controllers:
  - controller: leadlag_3_12
    name: leadlag_b
    role: standby
    strength: 5
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
safety:
  failover_after_samples: 10   # 2 ms of silence from the owner and the standby takes over
faults:
  kill_controller_at_s: 1.0
watchdog:
  timeout_s: 0.02
