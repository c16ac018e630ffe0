# The Python law at 1 kHz, where its step (about 25 us median, 100 us p99
# here, docs/extending.md) leaves the real-time loop most of its period.
scenario: bearing_step_python_1khz
description: "25 um step of the magnetic bearing, a Python PI with lead at 1 kHz, real time over DDS"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 3.0
sample_rate_hz: 1000
controller: lead_pi_1khz.yaml
bearing:
  substeps: 100   # 10 us steps, what plain RK4 needs for the 12 kHz amplifier; fewer not yet checked at 1 kHz
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02
  startup_grace_s: 0.5
