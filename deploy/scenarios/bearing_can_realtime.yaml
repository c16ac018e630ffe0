# The bearing's step in real time over SocketCAN: plant and controller as two
# processes on vcan0, each frame's time on a classical 1 Mbit/s bus emulated.
# 1 kHz is the fastest rate of 1000, 1250, 1500 and 2000 Hz at which the loop
# stays under 5 % deadline misses run after run in hilnet can-vm's guest under
# software emulation (docs/performance.md, "The loop over vcan"): the guest's
# loop latency is about 350-400 us at the median, so at 5 kHz most answers
# miss their sample. The lead-lag is the one designed for 1 kHz (leadlag_1khz).
#   ./hilnet can-vm deploy/scenarios/bearing_can_realtime.yaml --out runs/can_rt
scenario: bearing_can_realtime
description: "25 um step of the magnetic bearing in real time over classical CAN at 1 Mbit/s (vcan0), 1 kHz"
plant: bearing
mode: realtime
transport: socketcan
duration_s: 2.0
sample_rate_hz: 1000
controller: leadlag_1khz
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
can:
  interface: vcan0
  bitrate_bps: 1000000
  fd: false
  base_id: 0x100
  timing: worst_case
watchdog:
  timeout_s: 0.05   # 50 samples
  startup_grace_s: 0.5
realtime:
  actuation: on_arrival
  start_delay_s: 0.2
  # Wake half a period early and spin to the sample: a timed wake in the
  # guest under software emulation comes about 400 us late.
  spin_before_sample_s: 0.0005
  # The guest runs as root: the plant's loop above the controllers' above
  # everything else (candump, the controllers' agents), as on a real-time target.
  plant_thread:
    fifo_priority: 50
  controller_thread:
    fifo_priority: 40
