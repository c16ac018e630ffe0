#!/usr/bin/env bash
# Three hosts as network namespaces on one switch (a bridge in a fourth):
#   PREFIX_plant 10.77.0.1, PREFIX_ctrl 10.77.0.2, PREFIX_standby 10.77.0.3 (/24, eth0 each)
#   hosts.sh up PREFIX      create them (deletes a half-made set on failure)
#   hosts.sh down PREFIX    delete them; safe to call for a set that is not there
# Needs CAP_NET_ADMIN; hilnet netns-test runs it inside its own private network
# namespace, so nothing here touches the machine's real network.
set -euo pipefail
action="${1:?up or down}"
prefix="${2:?a name prefix}"
hosts=(plant ctrl standby)
down() {
  for h in "${hosts[@]}" sw; do ip netns del "${prefix}_$h" 2>/dev/null || true; done
}
case "$action" in
  down)
    down ;;
  up)
    trap 'down' ERR
    sw="${prefix}_sw"
    ip netns add "$sw"
    ip -n "$sw" link add br0 type bridge
    ip -n "$sw" link set br0 up
    i=1
    for h in "${hosts[@]}"; do
      ns="${prefix}_$h"
      ip netns add "$ns"
      ip -n "$ns" link set lo up
      ip link add eth0 netns "$ns" type veth peer name "p_$h" netns "$sw"
      ip -n "$sw" link set "p_$h" master br0 up
      ip -n "$ns" addr add "10.77.0.$i/24" dev eth0
      ip -n "$ns" link set eth0 up
      i=$((i + 1))
    done
    trap - ERR ;;
  *)
    echo "hosts.sh: '$action' is not up or down" >&2
    exit 2 ;;
esac
