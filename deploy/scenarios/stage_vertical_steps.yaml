# Hu & Kim Fig. 7: 5 um z, 10 urad theta and 10 urad psi steps of the maglev
# stage, 2 s apart after 0.5 s at rest (the cable preload settles), with the
# reduced-order LQG; lockstep with d = 30 us.
#   ./hilnet run deploy/scenarios/stage_vertical_steps.yaml --out runs/stage_v
#   ... --set mode=realtime     (over DDS in real time)
scenario: stage_vertical_steps
description: "maglev stage: 5 um z, 10 urad theta, 10 urad psi steps"
plant: stage
mode: lockstep
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 6.5
sample_rate_hz: 5000
controller: stage_lqr_lqg
reference:
  type: axis_steps
  axis_steps: [[z, 0.5, 5.0e-6], [theta, 2.5, 10.0e-6], [psi, 4.5, 10.0e-6]]
lockstep:
  latency_s: 30.0e-6
watchdog:
  timeout_s: 0.02
