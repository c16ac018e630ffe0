# To watch and steer: the bearing in real time on a 10 Hz, 10 um sine, the
# lead-lag (3.12) in control and the sliding controller (5.27) as a shadow,
# ready to take over. No swap is scheduled: hand over from the scope's page.
#   ./hilnet run deploy/scenarios/bearing_scope.yaml --scope 8080 --out runs/scope
#   then open http://127.0.0.1:8080/ and press "activate" on the sliding row.
scenario: bearing_scope
description: "lead-lag (3.12) in control, sliding (5.27) as a shadow, 10 Hz sine, real time, for hilnet scope"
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
    bumpless: true
reference:
  type: sine
  # Gentler than bearing_swap_run's 40 Hz, 50 um: two controllers at 5 kHz in
  # real time on two cores miss a few percent of their deadlines, and that
  # sine then drives the rotor into a pole face (measured here).
  amplitude_m: 10.0e-6
  frequency_hz: 10
  start_s: 0.1
dds:
  wake: listener   # the fastest design (docs/performance.md)
