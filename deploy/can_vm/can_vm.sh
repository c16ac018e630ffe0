#!/usr/bin/env bash
# ./hilnet can-vm SCENARIO [--set key=value ...] [--control AT_S "ACTION PLANT CONTROLLER [ARG]"] --out DIR
#
# --control runs `hilnet control ACTION PLANT CONTROLLER [ARG] --scenario
# SCENARIO` in the guest AT_S seconds after the plant's first sample (its
# management frame on the bus), with its output in DIR/control.log.
# --flood "ID GAP_MS [BURST]" adds a foreign node: from the plant's first
# sample to the run's end, cangen sends BURST (default 1) 8-byte frames of
# the 11-bit ID (hex) every GAP_MS milliseconds (0: as fast as it can), its
# output in DIR/flood.log.
# Runs a scenario over a real SocketCAN bus: boots Debian's kernel under qemu
# with a small busybox initramfs, loads can, can-raw, can-dev and vcan,
# creates vcan0 (CAN FD capable), and runs `hilnet run` there. The guest sees
# this machine's root read-only over 9p (the build, its libraries, can-utils)
# and writes DIR back over a second 9p share. candump (-L) and canbusload
# record the bus beside the run: DIR/candump.log, DIR/canbusload.log,
# DIR/run/ (summary.json ..., with vm_accelerator: kvm or tcg), DIR/guest.log,
# DIR/exit_code. KVM is used where a probe guest reaches its init, else TCG.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
HILNET_BIN="${HILNET_BIN_DIR:-$ROOT/build/bin}"

scenario="" out="" sets=() control_at="" control_words=() flood_id="" flood_gap_ms="" flood_burst=1
while [ $# -gt 0 ]; do
  case "$1" in
    --set) sets+=("--set" "$2"); shift 2 ;;
    --control)
      [ $# -ge 3 ] || { echo "hilnet can-vm: --control AT_S \"ACTION PLANT CONTROLLER [ARG]\"" >&2; exit 2; }
      control_at="$2"
      read -r -a control_words <<< "$3"
      [[ "$control_at" =~ ^[0-9]+(\.[0-9]+)?$ ]] && [ "${#control_words[@]}" -ge 3 ] || {
        echo "hilnet can-vm: --control AT_S \"ACTION PLANT CONTROLLER [ARG]\" (AT_S in seconds)" >&2; exit 2; }
      shift 3 ;;
    --flood)
      [ $# -ge 2 ] && read -r flood_id flood_gap_ms flood_burst <<< "$2" && flood_burst="${flood_burst:-1}" &&
        [[ "$flood_id" =~ ^[0-9A-Fa-f]{1,3}$ ]] && [ $((16#$flood_id)) -le 2047 ] &&
        [[ "$flood_gap_ms" =~ ^[0-9]+(\.[0-9]+)?$ ]] && [[ "$flood_burst" =~ ^[1-9][0-9]{0,2}$ ]] || {
        echo "hilnet can-vm: --flood \"ID GAP_MS [BURST]\" (an 11-bit ID in hex, a gap in milliseconds, 1-999 frames a gap)" >&2; exit 2; }
      shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -*) echo "hilnet can-vm: unknown option $1" >&2; exit 2 ;;
    *) scenario="$1"; shift ;;
  esac
done
[ -n "$scenario" ] && [ -n "$out" ] || { echo "usage: hilnet can-vm SCENARIO [--set key=value ...] [--control AT_S \"ACTION PLANT CONTROLLER [ARG]\"] [--flood \"ID GAP_MS [BURST]\"] --out DIR" >&2; exit 2; }
scenario="$(realpath "$scenario")"
mkdir -p "$out"
out="$(realpath "$out")"
rm -rf "$out/run" "$out/candump.log" "$out/candump.err" "$out/control.log" "$out/flood.log" "$out/canbusload.log" "$out/canbusload_exact.log" "$out/exit_code" "$out/guest.log"

kernel="$(ls /boot/vmlinuz-* 2>/dev/null | sort -V | tail -n 1 || true)"
[ -n "$kernel" ] || { echo "hilnet can-vm: no kernel in /boot (install linux-image-amd64)" >&2; exit 3; }
kver="${kernel#/boot/vmlinuz-}"
mods="/lib/modules/$kver/kernel"
command -v qemu-system-x86_64 >/dev/null || { echo "hilnet can-vm: qemu-system-x86_64 missing (install qemu-system-x86)" >&2; exit 3; }
[ -x /bin/busybox ] || { echo "hilnet can-vm: /bin/busybox missing (install busybox-static)" >&2; exit 3; }

# Validate on the host first: a broken scenario fails before the VM boots.
"$HILNET_BIN/hilnet" check "$scenario" "${sets[@]}" >/dev/null || exit 2

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/root/bin" "$work/root/mods" "$work/root/proc" "$work/root/sys" "$work/root/dev" "$work/root/mnt"
cp /bin/busybox "$work/root/bin/busybox"
order="drivers/virtio/virtio_ring drivers/virtio/virtio drivers/virtio/virtio_pci_legacy_dev drivers/virtio/virtio_pci_modern_dev
       drivers/virtio/virtio_pci fs/netfs/netfs fs/fscache/fscache net/9p/9pnet net/9p/9pnet_virtio fs/9p/9p
       net/can/can net/can/can-raw drivers/net/can/dev/can-dev drivers/net/can/vcan"
names=""
for m in $order; do
  if [ -f "$mods/$m.ko" ]; then cp "$mods/$m.ko" "$work/root/mods/"; names="$names $(basename "$m")"; fi
done

# What the guest runs, inside the host's root.
# Every path and --set value goes into the guest's scripts single-quoted,
# its own quotes escaped: none of it can end the quoting.
sq() { local v=${1//\'/\'\\\'\'}; printf "'%s'" "$v"; }
sq_all() { local w; for w in "$@"; do printf ' %s' "$(sq "$w")"; done; }
quoted_sets="$(sq_all "${sets[@]}")"
quoted_control="$(sq_all "${control_words[@]}")"
# canbusload needs the bit rate and runs beside lockstep only: the resolved scenario's.
check="$("$HILNET_BIN/hilnet" check "$scenario" "${sets[@]}")"
bitrate="$(echo "$check" | grep -Eo 'at [0-9]+ bit/s' | grep -Eo '[0-9]+' || echo 1000000)"
mode="$(echo "$check" | grep -Eo '\((lockstep|realtime|inprocess),' | tr -d '(,' || echo realtime)"
cat > "$out/guest_run.sh" <<EOG
#!/bin/sh
# Written by hilnet can-vm; runs in the guest.
mkdir -p /dev/shm/tmp
export HOME=/dev/shm/tmp TMPDIR=/dev/shm/tmp PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
OUT=$(sq "$out") SCENARIO=$(sq "$scenario") BIN=$(sq "$HILNET_BIN")
set -- $quoted_sets
ip link set lo up  # a scenario run over DDS in the same guest, to compare with the bus
ip link add dev vcan0 type vcan && ip link set vcan0 mtu 72 && ip link set vcan0 up || exit 10
# candump writes to the guest's tmpfs and is copied out after: writing each
# frame through 9p under software emulation cost the loop a fifth of a vCPU.
# A 16 MiB socket buffer holds a lockstep run's burst while candump lags
# (84 of 5000 measurements were once lost with the default); -d writes a
# DROPCOUNT line into the log when frames were dropped all the same.
candump -L -d -r 16777216 vcan0 > /dev/shm/tmp/candump.log 2>/dev/shm/tmp/candump.err &
dump=\$!
load= load_exact=
if [ '$mode' = lockstep ]; then
  # Both of canbusload's models, as hilnet's bus timing has both (worst_case,
  # exact). Lockstep only: in real time each copy takes a tenth of a vCPU
  # from the loop under software emulation; candump.log holds the same traffic.
  canbusload vcan0@$bitrate > "\$OUT/canbusload.log" 2>&1 &
  load=\$!
  canbusload -e vcan0@$bitrate > "\$OUT/canbusload_exact.log" 2>&1 &
  load_exact=\$!
fi
sleep 0.3
if [ -n '$control_at' ]; then
  # The operator's request, timed from the plant's first sample.
  (while [ ! -f "\$OUT/run/plant_started.json" ]; do sleep 0.1; done; sleep $control_at
   "\$BIN/hilnet" control $quoted_control --scenario "\$SCENARIO" $quoted_sets > "\$OUT/control.log" 2>&1) &
fi
flood=
if [ -n '$flood_id' ]; then
  # The foreign node, from the plant's first sample on.
  (while [ ! -f "\$OUT/run/plant_started.json" ]; do sleep 0.05; done
   exec cangen vcan0 -I '$flood_id' -L 8 -D r -g '$flood_gap_ms' -c '$flood_burst' > "\$OUT/flood.log" 2>&1) &
  flood=\$!
fi
"\$BIN/hilnet" run "\$SCENARIO" "\$@" --out "\$OUT/run" > "\$OUT/hilnet_run.log" 2>&1
echo \$? > "\$OUT/exit_code"
[ -z "\$flood" ] || kill \$flood 2>/dev/null  # the waiting subshell, or cangen it became
sleep 0.3
kill \$dump \$load \$load_exact 2>/dev/null
wait
cp /dev/shm/tmp/candump.log "\$OUT/candump.log"
cp /dev/shm/tmp/candump.err "\$OUT/candump.err"
sync
EOG
chmod +x "$out/guest_run.sh"

cat > "$work/root/init" <<EOI
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
for m in $names; do insmod /mods/\$m.ko || echo "hilnet-vm: insmod \$m failed"; done
mount -t 9p -o trans=virtio,version=9p2000.L,ro hostroot /mnt || echo "hilnet-vm: no host root"
mount -t proc proc /mnt/proc; mount -t sysfs sys /mnt/sys; mount -t devtmpfs dev /mnt/dev
mkdir -p /mnt/dev/shm; mount -t tmpfs tmpfs /mnt/dev/shm
# The host's /tmp stays visible (the build may live there, as in CI); the
# guest's scratch space is TMPDIR in the /dev/shm tmpfs. DIR exists on the
# host, so its mount point exists in the read-only view.
mount -t 9p -o trans=virtio,version=9p2000.L,rw out $(sq "/mnt$out") || echo "hilnet-vm: no output share"
echo "hilnet-vm: running the scenario"
chroot /mnt /bin/sh $(sq "$out/guest_run.sh")
echo "hilnet-vm: done"
sync
poweroff -f
EOI
chmod +x "$work/root/init"
(cd "$work/root" && find . | cpio -o -H newc 2>/dev/null | gzip -1 > "$work/initrd.gz")

# The accelerator: KVM where it boots a guest to its init within a few
# seconds (a Debian 6.1 guest has hung at "Probing EDD" under KVM on this
# machine kind), else software emulation. Said here and in summary.json.
probe_kvm() {
  [ -r /dev/kvm ] && [ -w /dev/kvm ] || { accel_reason="no usable /dev/kvm"; return 1; }
  mkdir -p "$work/probe/bin"
  cp /bin/busybox "$work/probe/bin/busybox"
  printf '#!/bin/busybox sh\n/bin/busybox echo hilnet-vm: probe reached init\n/bin/busybox poweroff -f\n' > "$work/probe/init"
  chmod +x "$work/probe/init"
  (cd "$work/probe" && find . | cpio -o -H newc 2>/dev/null | gzip -1 > "$work/probe.gz")
  timeout "$KVM_PROBE_S" qemu-system-x86_64 -m 256 -smp 1 -accel kvm -cpu host -nographic -no-reboot \
    -kernel "$kernel" -initrd "$work/probe.gz" -append "console=ttyS0 quiet panic=-1" -nic none > "$work/probe.log" 2>&1 || true
  grep -q "hilnet-vm: probe reached init" "$work/probe.log" && return 0
  accel_reason="a KVM guest did not reach its init within ${KVM_PROBE_S} s"
  return 1
}
KVM_PROBE_S=15
accel_reason=""
if probe_kvm; then
  accel_name=kvm accel=(-accel kvm -cpu host)
else
  accel_name=tcg accel=(-accel tcg,thread=multi)
fi
echo "hilnet can-vm: booting $kernel under qemu, accelerator $accel_name${accel_reason:+ ($accel_reason)} ..." >&2
timeout 1800 qemu-system-x86_64 -m 2048 -smp 2 "${accel[@]}" -nographic -no-reboot \
  -kernel "$kernel" -initrd "$work/initrd.gz" -append "console=ttyS0 quiet panic=-1 tsc=reliable" -nic none \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="${out//,/,,}",mount_tag=out,security_model=none,multidevs=remap \
  > "$out/guest.log" 2>&1 || true

if [ ! -f "$out/exit_code" ]; then
  echo "hilnet can-vm: the guest did not finish the run; last lines of $out/guest.log:" >&2
  tail -n 15 "$out/guest.log" >&2
  exit 1
fi
code="$(cat "$out/exit_code")"
# summary.json says which accelerator the guest ran under.
if [ -f "$out/run/summary.json" ]; then
  python3 - "$out/run/summary.json" "$accel_name" "$accel_reason" <<'EOP'
import json, os, sys
path, name, reason = sys.argv[1:4]
with open(path) as f:
    summary = json.load(f)
summary["vm_accelerator"] = name
if reason:
    summary["vm_accelerator_reason"] = reason
with open(path + ".tmp", "w") as f:
    json.dump(summary, f, indent=2)
    f.write("\n")
os.replace(path + ".tmp", path)
EOP
fi
tail -n 12 "$out/hilnet_run.log"
echo "hilnet can-vm: frames on vcan0: $(grep -c '#' "$out/candump.log") (candump.log)$(grep -h DROPCOUNT "$out/candump.log" | tail -n 1 | sed 's/^/; candump: /'), bus load: canbusload.log"
exit "$code"
