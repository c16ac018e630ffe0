# A rogue: a second lead-lag, not authorised to command this plant, starts
# active with a far higher strength (100 against 10). With security on (a fresh
# CA per run, PKI-DH identities, signed permissions: only the listed
# controller may publish hilnet/bearing/command) its commands never reach the
# plant: rogue_commands_applied = 0. With --set security=off the same rogue
# takes over from its first command.
#   ./hilnet run deploy/scenarios/bearing_rogue.yaml --out runs/rogue
#   ./hilnet run deploy/scenarios/bearing_rogue.yaml --out runs/rogue_open --set security=off
scenario: bearing_rogue
description: "unauthorised controller with a higher strength against a secured plant"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 2.0
sample_rate_hz: 5000
controller: leadlag_3_12
controller_client:
  name: leadlag
  strength: 10
extra_controllers:
  - controller: leadlag_3_12
    name: rogue
    role: active
    strength: 100
    id: 66
    authorised: false
security: on
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02
