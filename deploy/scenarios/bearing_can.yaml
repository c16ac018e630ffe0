# The bearing step over a CAN bus instead of Fast DDS: classical CAN at
# 1 Mbit/s, one frame per measurement (4 bytes) and per command (7 bytes),
# the bus's timing emulated on receive (worst-case bit stuffing). Needs
# SocketCAN: run it with `./hilnet can-vm deploy/scenarios/bearing_can.yaml --out DIR`
# (a qemu VM with Debian's kernel and vcan0) where the host has none.
scenario: bearing_can
description: "25 um step of the magnetic bearing, lead-lag (3.12), over classical CAN at 1 Mbit/s (vcan0)"
plant: bearing
mode: lockstep
transport: socketcan
duration_s: 1.0
sample_rate_hz: 5000
controller: leadlag_3_12
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.3
lockstep:
  latency_s: 30.0e-6
can:
  interface: vcan0
  bitrate_bps: 1000000
  fd: false
  base_id: 0x100
  timing: worst_case
watchdog:
  timeout_s: 0.02
