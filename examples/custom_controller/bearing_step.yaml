# The 25 um step of the magnetic bearing with a PID compiled outside hilnet
# (bearing_pid.cc), real time over Fast DDS at 5 kHz.
scenario: bearing_step_plugin
description: "25 um step of the magnetic bearing, a PID plugin, real time over DDS"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 3.0
sample_rate_hz: 5000
controller: bearing_pid.yaml  # beside this scenario
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02
  startup_grace_s: 0.5
