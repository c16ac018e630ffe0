# Soak (not in CI): 10 minutes at 5 kHz in real time, two lead-lags handing
# the bearing to each other every 10 s (59 scheduled swaps). Checks that no
# swap is missed and that memory stays bounded (docs/performance.md).
#   ./hilnet run deploy/scenarios/bearing_soak.yaml --out runs/soak
#   ./hilnet soak runs/soak   (the same, sampling every process's memory)
scenario: bearing_soak
description: "10 min real time, a swap every 10 s between two lead-lags"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 600.0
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
watchdog:
  # Not the 20 ms of the other scenarios: on this VM both controller processes
  # lose the CPU together for 20-100 ms every minute or so, and a 20 ms
  # watchdog then ends the soak (docs/performance.md, "Soak"). The soak is of
  # the hand-over machinery and of memory; contacts and trips are reported.
  timeout_s: 0.5
log:
  keep_last_s: 20   # bounded memory: the plant logs the last 20 s; latency and misses cover the whole run
swaps:
  - {at_s: 10, to: leadlag_b, previous: standby}
  - {at_s: 20, to: leadlag_a, previous: standby}
  - {at_s: 30, to: leadlag_b, previous: standby}
  - {at_s: 40, to: leadlag_a, previous: standby}
  - {at_s: 50, to: leadlag_b, previous: standby}
  - {at_s: 60, to: leadlag_a, previous: standby}
  - {at_s: 70, to: leadlag_b, previous: standby}
  - {at_s: 80, to: leadlag_a, previous: standby}
  - {at_s: 90, to: leadlag_b, previous: standby}
  - {at_s: 100, to: leadlag_a, previous: standby}
  - {at_s: 110, to: leadlag_b, previous: standby}
  - {at_s: 120, to: leadlag_a, previous: standby}
  - {at_s: 130, to: leadlag_b, previous: standby}
  - {at_s: 140, to: leadlag_a, previous: standby}
  - {at_s: 150, to: leadlag_b, previous: standby}
  - {at_s: 160, to: leadlag_a, previous: standby}
  - {at_s: 170, to: leadlag_b, previous: standby}
  - {at_s: 180, to: leadlag_a, previous: standby}
  - {at_s: 190, to: leadlag_b, previous: standby}
  - {at_s: 200, to: leadlag_a, previous: standby}
  - {at_s: 210, to: leadlag_b, previous: standby}
  - {at_s: 220, to: leadlag_a, previous: standby}
  - {at_s: 230, to: leadlag_b, previous: standby}
  - {at_s: 240, to: leadlag_a, previous: standby}
  - {at_s: 250, to: leadlag_b, previous: standby}
  - {at_s: 260, to: leadlag_a, previous: standby}
  - {at_s: 270, to: leadlag_b, previous: standby}
  - {at_s: 280, to: leadlag_a, previous: standby}
  - {at_s: 290, to: leadlag_b, previous: standby}
  - {at_s: 300, to: leadlag_a, previous: standby}
  - {at_s: 310, to: leadlag_b, previous: standby}
  - {at_s: 320, to: leadlag_a, previous: standby}
  - {at_s: 330, to: leadlag_b, previous: standby}
  - {at_s: 340, to: leadlag_a, previous: standby}
  - {at_s: 350, to: leadlag_b, previous: standby}
  - {at_s: 360, to: leadlag_a, previous: standby}
  - {at_s: 370, to: leadlag_b, previous: standby}
  - {at_s: 380, to: leadlag_a, previous: standby}
  - {at_s: 390, to: leadlag_b, previous: standby}
  - {at_s: 400, to: leadlag_a, previous: standby}
  - {at_s: 410, to: leadlag_b, previous: standby}
  - {at_s: 420, to: leadlag_a, previous: standby}
  - {at_s: 430, to: leadlag_b, previous: standby}
  - {at_s: 440, to: leadlag_a, previous: standby}
  - {at_s: 450, to: leadlag_b, previous: standby}
  - {at_s: 460, to: leadlag_a, previous: standby}
  - {at_s: 470, to: leadlag_b, previous: standby}
  - {at_s: 480, to: leadlag_a, previous: standby}
  - {at_s: 490, to: leadlag_b, previous: standby}
  - {at_s: 500, to: leadlag_a, previous: standby}
  - {at_s: 510, to: leadlag_b, previous: standby}
  - {at_s: 520, to: leadlag_a, previous: standby}
  - {at_s: 530, to: leadlag_b, previous: standby}
  - {at_s: 540, to: leadlag_a, previous: standby}
  - {at_s: 550, to: leadlag_b, previous: standby}
  - {at_s: 560, to: leadlag_a, previous: standby}
  - {at_s: 570, to: leadlag_b, previous: standby}
  - {at_s: 580, to: leadlag_a, previous: standby}
  - {at_s: 590, to: leadlag_b, previous: standby}
