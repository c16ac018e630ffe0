# The thesis's loop-transmission measurement (Fig. 3-6, 3-7): a stepped sine
# injected at the summing junction in front of the RC filter and A/D,
# V_o = V_i/11 + 10 V_s/11, with the bearing held by the lead-lag (3.12).
# `hilnet bode RUN_DIR --out bode.json` turns the run into the negative loop
# transmission -V_i/V_o and the plant with the controller divided out.
# Lockstep with d = 30 us (the thesis's ISR time): deterministic.
scenario: bearing_bode
description: "Loop transmission of the bearing with lead-lag (3.12), stepped sine 10-300 Hz at the A/D junction"
plant: bearing
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 11.5
sample_rate_hz: 5000
controller: leadlag_3_12_junction
reference:
  type: step
  initial_m: 0.0
  final_m: 0.0
injection:
  # V_s at 10 Hz, falling log-linearly to end_amplitude_v at 300 Hz. Larger
  # bends the magnitude (the force law is quadratic, and above crossover the
  # lead's gain drives the differential current past the 0.2 A bias); smaller
  # leaves the low frequencies to the A/D's noise.
  amplitude_v: 0.03
  end_amplitude_v: 0.01
  from_hz: 10
  to_hz: 300
  points: 25
  settle_cycles: 5
  measure_cycles: 10
  start_s: 0.3
lockstep:
  latency_s: 30.0e-6
watchdog:
  timeout_s: 0.02
