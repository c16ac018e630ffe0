# Twenty kills of the active controller (bearing_failover.yaml each time):
# the takeover time in samples, p50 and max, and whether the target ever
# touched a pole face.
#   ./hilnet run deploy/scenarios/bearing_failover_kills.yaml --out runs/kills
study: failover
scenario: bearing_failover_kills
description: "20 kills of the active lead-lag; the hot standby takes over"
base: bearing_failover.yaml
kills: 20
