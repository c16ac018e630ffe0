# Plant, controller and standby on three hosts (network namespaces joined by
# veth through a switch, deploy/netns/hosts.sh), secured (DDS-Security: on
# Cyclone DDS, measurements and commands signed with origin authentication),
# each host with the others' addresses as initial peers. (Through the Fast
# DDS 2.9 Discovery Server secured participants match but exchange no data:
# see docs/security.md; --set transport=fastdds --set
# dds.discovery=discovery_server --set security=off runs that path open.) The lead-lags hand the bearing to each
# other twice, then the active controller's host loses its link and the
# standby takes over. ./hilnet netns-test runs it, and the same loop on one
# host over loopback, and writes both side by side.
#   ./hilnet netns-test --out runs/netns
scenario: bearing_netns
description: "bearing across three hosts: two swaps, then the active controller's link is cut"
plant: bearing
mode: realtime
duration_s: 5.0
sample_rate_hz: 5000
controller: leadlag_3_12
controller_client:
  name: leadlag_a
  strength: 10
extra_controllers:
  - controller: leadlag_3_12
    name: leadlag_b
    role: standby
    strength: 5
reference:
  type: step
  initial_m: 0.0
  final_m: 25.0e-6
  step_time_s: 0.5
swaps:
  - {at_s: 1.5, to: leadlag_b, previous: standby}
  - {at_s: 2.5, to: leadlag_a, previous: standby}
safety:
  failover_after_samples: 10
faults:
  isolate_controller_at_s: 3.5   # leadlag_a's host loses its link; leadlag_b takes over
watchdog:
  timeout_s: 0.02
security: on                      # a deployment across hosts runs secured (docs/security.md)
dds:
  discovery: initial_peers
hosts:                            # netns-test sets each netns to its own namespaces
  plant: {netns: hn_plant, address: 10.77.0.1}
  leadlag_a: {netns: hn_ctrl, address: 10.77.0.2}
  leadlag_b: {netns: hn_standby, address: 10.77.0.3}
