# One of the N bearing loops of the scale benchmark (hilnet scale): a 25 um
# step at 1 kHz in real time over Fast DDS, one plant and one controller
# process. hilnet scale runs N of these at once, each its own plant instance
# and DDS domain.
#   ./hilnet scale deploy/scenarios/bearing_scale.yaml --max-loops 8 --out runs/scale
scenario: bearing_scale
description: "bearing step at 1 kHz, one of N loops on one host"
plant: bearing
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 5.0
sample_rate_hz: 1000
controller: leadlag_1khz
bearing:
  substeps: 100   # 10 us steps, what plain RK4 (bearing.integrator: rk4) needs for the 12 kHz amplifier; the default exact-current step is not yet checked at 1 kHz with fewer
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
watchdog:
  timeout_s: 0.02
