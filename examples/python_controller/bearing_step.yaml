# The 25 um step of the magnetic bearing with a controller written in Python
# (lead_pi.py), real time over Fast DDS at 5 kHz. Lockstep: --set mode=lockstep.
scenario: bearing_step_python
description: "25 um step of the magnetic bearing, a Python PI with lead, real time over DDS"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 3.0
sample_rate_hz: 5000
controller: lead_pi.yaml  # beside this scenario
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02
  startup_grace_s: 0.5
