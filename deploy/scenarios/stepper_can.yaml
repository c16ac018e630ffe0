# The wafer stepper's LQG over classical CAN at 1 Mbit/s: one 8-byte frame
# per measurement (y1 16-bit, y2 32-bit) and a 7-byte command (F1, F2 in
# 16 bits over their ranges: 6.1 mN and 1.5 mN steps), 2 kHz. 260 us of bus
# per 500 us sample: 52 % load, worst-case stuffing. Lockstep; run it with
# `./hilnet can-vm deploy/scenarios/stepper_can.yaml --out DIR`.
scenario: stepper_can
description: "Wafer stepper, LQG with y2 integrator, two cubic steps over classical CAN at 1 Mbit/s (vcan0)"
plant: stepper
mode: lockstep
transport: socketcan
duration_s: 2.4
sample_rate_hz: 2000
controller: stepper_lqg_y2_integrator
reference:
  type: cubic_steps
  offset_m: 0.0
  step_m: 0.02
  rise_time_s: 0.5
  step_interval_s: 1.1
  steps: 2
  exposure_delay_s: 0.1
  exposure_s: 0.5
  start_s: 0.1
lockstep:
  latency_s: 0.0
can:
  interface: vcan0
  bitrate_bps: 1000000
  base_id: 0x140
  timing: worst_case
watchdog:
  timeout_s: 0.02
