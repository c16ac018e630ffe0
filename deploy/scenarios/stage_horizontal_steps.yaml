# Hu & Kim Figs. 5-6: 10 um x, 10 um y and 10 urad phi steps of the maglev
# stage, 2 s apart after 0.5 s at rest (the cable preload settles), with the
# integrator-augmented LQR; lockstep with d = 30 us.
#   ./hilnet run deploy/scenarios/stage_horizontal_steps.yaml --out runs/stage_h
#   ... --set mode=realtime     (over DDS in real time)
scenario: stage_horizontal_steps
description: "maglev stage: 10 um x, 10 um y, 10 urad phi steps"
plant: stage
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 6.5
sample_rate_hz: 5000
controller: stage_lqr_lqg
reference:
  type: axis_steps
  axis_steps: [[x, 0.5, 10.0e-6], [y, 2.5, 10.0e-6], [phi, 4.5, 10.0e-6]]
lockstep:
  latency_s: 30.0e-6
watchdog:
  timeout_s: 0.02
