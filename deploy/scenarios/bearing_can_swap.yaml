# Two controller nodes on one bus, real time at 1 kHz (bearing_can_realtime.yaml):
# node 1 (leadlag_a) active, node 2 (leadlag_b) a hot standby tracking what the
# plant applies from node 1's command frames and the plant's status frame.
# At 1.2 s node 2 takes over, bumpless; summary.json's swaps.list[0] gives the
# hand-over and its bump. Each node's commands go under its own ID with its
# ownership strength; the plant applies the strongest live node's.
#   ./hilnet can-vm deploy/scenarios/bearing_can_swap.yaml --out runs/can_swap
scenario: bearing_can_swap
description: "two lead-lag nodes on vcan0, node 2 takes over at 1.2 s, real time at 1 kHz"
plant: bearing
mode: realtime
transport: socketcan
duration_s: 2.0
sample_rate_hz: 1000
controller: leadlag_1khz
controller_client:
  name: leadlag_a
  strength: 10
extra_controllers:
  - controller: leadlag_1khz
    name: leadlag_b
    role: standby
    strength: 5
swaps:
  - at_s: 1.2
    to: leadlag_b
    previous: standby
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
can:
  interface: vcan0
  bitrate_bps: 1000000
  base_id: 0x100
  timing: worst_case
safety:
  failover_after_samples: 20   # 20 ms without a command from the owner: the standby's are taken (the guest's latency reaches 2-3 ms)
watchdog:
  timeout_s: 0.05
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
