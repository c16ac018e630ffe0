# Two controller nodes on one bus as in bearing_can_swap.yaml, but no swap:
# the active node's process is killed (SIGKILL) at 1.2 s. Its commands stop;
# after safety.failover_after_samples samples the plant takes the standby's,
# and the standby, told by the plant's status frame, steers. summary.json:
# failover_takeover_samples; can_bus.nodes: each node's heartbeats and their
# longest gap, as the plant heard them.
#   ./hilnet can-vm deploy/scenarios/bearing_can_failover.yaml --out runs/can_failover
scenario: bearing_can_failover
description: "two lead-lag nodes on vcan0, the active one killed at 1.2 s, the standby takes over, real time at 1 kHz"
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
faults:
  kill_controller_at_s: 1.2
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
