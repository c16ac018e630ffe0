# The wafer stepper in real time over SocketCAN: plant and controller as two
# processes on vcan0 in hilnet can-vm's guest, each frame's time on a
# classical 1 Mbit/s bus emulated. At the thesis's 2 kHz the loop does not
# close in that guest (52 % misses: the guest's loop latency is 400-500 us at
# the median, the whole period); at 1 kHz it does. The LQG is the same design
# (y2 integrator; Q, R, Lambda, Qe, Re of ch. 8) computed for 1 kHz: in
# lockstep it gives 1.11 nm at d = 0 and 2.57 nm with 0.5 ms of added latency
# (docs/results.md). Two steps.
#   ./hilnet can-vm deploy/scenarios/stepper_can_realtime.yaml --out runs/stepper_can_rt
scenario: stepper_can_realtime
description: "Wafer stepper in real time over classical CAN at 1 Mbit/s (vcan0), 1 kHz, LQG with y2 integrator"
plant: stepper
mode: realtime
transport: socketcan
duration_s: 2.4
sample_rate_hz: 1000
controller: stepper_lqg_y2_integrator_1khz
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
can:
  interface: vcan0
  bitrate_bps: 1000000
  base_id: 0x140
  timing: worst_case
watchdog:
  timeout_s: 0.05   # 50 samples
  startup_grace_s: 0.5
realtime:
  actuation: on_arrival
  start_delay_s: 0.2
  spin_before_sample_s: 0.0005   # as bearing_can_realtime.yaml
  plant_thread:
    fifo_priority: 50
  controller_thread:
    fifo_priority: 40
