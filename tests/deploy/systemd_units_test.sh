#!/usr/bin/env bash
# The systemd units (deploy/systemd), checked offline: this machine's PID 1 is
# not systemd. Each unit, its binaries pointed at this build, must pass
# `systemd-analyze verify` with no word said, and `systemd-analyze security
# --offline` must find its exposure at most 5.0 (a unit as root with no
# sandbox scores 9.6). The counterpart: the same unit with its sandbox
# lines removed fails that threshold.
#   systemd_units_test.sh SOURCE_DIR BIN_DIR
set -euo pipefail
src="$1"
bin="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for unit in "$src"/deploy/systemd/*.service; do
  sed "s|/usr/local/lib/hilnet/|$bin/|; s|/usr/bin/fast-discovery-server|/bin/true|" "$unit" > "$work/$(basename "$unit")"
done
cd "$work"
status=0
for instance in hilnet-plant@bearing.service hilnet-controller@bearing-leadlag_a.service hilnet-discovery.service; do
  said="$(systemd-analyze verify "$instance" 2>&1 || echo "exit $?")"
  if [ -n "$said" ]; then
    echo "FAILED: systemd-analyze verify $instance: $said"
    status=1
  fi
  if ! systemd-analyze security --offline=true --threshold=50 "$instance" > "$instance.security" 2>&1; then
    echo "FAILED: $instance: $(tail -1 "$instance.security")"
    status=1
  else
    echo "ok: $instance: $(tail -1 "$instance.security")"
  fi
done
# The counterpart: without its sandbox the plant's unit is exposed.
sed -i '/^User=hilnet$/,/^RestrictAddressFamilies=/d' hilnet-plant@.service
if systemd-analyze security --offline=true --threshold=50 hilnet-plant@bearing.service > bare.security 2>&1; then
  echo "FAILED: the plant's unit without its sandbox passed the threshold: $(tail -1 bare.security)"
  status=1
else
  echo "ok (counterpart): without its sandbox: $(tail -1 bare.security)"
fi
exit "$status"
