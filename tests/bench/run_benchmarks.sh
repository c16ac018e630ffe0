#!/usr/bin/env bash
# The figures of docs/performance.md, measured in one run on this machine and
# written to OUT_DIR/bench.json (and bench_latency.png):
#   - plant and controller cost per sample (Google Benchmark);
#   - per DDS vendor (Fast DDS, Cyclone DDS) and design (wake: wait, listener;
#     Cyclone also listener over iceoryx shared memory): the bare exchange
#     through hilnet's endpoints, and the real-time loop (bearing_step.yaml)
#     beside it;
#   - lockstep throughput per vendor and design, and in-process throughput;
#   - the loop under each DDS-Security level, per vendor;
#   - the loop with the live scope attached and its page open in Chromium,
#     beside the loop without it (Fast DDS).
#   run_benchmarks.sh BIN_DIR OUT_DIR      (./hilnet bench runs it in a private netns)
set -euo pipefail
bin="$1"
out="$2"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
scenarios="$root/deploy/scenarios"
mkdir -p "$out"
transports=(fastdds cyclonedds)
# A design is a wake (transport/dds_options.h), with _iceoryx: dds.data_sharing.
designs_of() {
  case "$1" in
    cyclonedds) echo wait listener listener_iceoryx ;;
    *) echo wait listener ;;
  esac
}
wake_of() { echo "${1%%_*}"; }
sharing_of() { [[ "$1" == *_iceoryx ]] && echo true || echo false; }

echo "== 1/6 plant and controller cost (Google Benchmark)"
"$bin/plant_controller_bench" --benchmark_min_time=0.3 --benchmark_out="$out/plant_controller_bench.json" \
  --benchmark_out_format=json | { grep -E "^BM_(Bearing|LeadLag)" || true; }

echo "== 2/6 bare exchange and real-time loop, 5 kHz, 15000 samples each, per vendor and design, 3 rounds interleaved"
mkdir -p "$out/bare" "$out/loop"
domain=180
for round in 1 2 3; do
  for t in "${transports[@]}"; do
    for w in $(designs_of "$t"); do
      domain=$((domain + 1))
      sharing=()
      [[ "$(sharing_of "$w")" == true ]] && sharing=(--data-sharing)
      "$bin/transport_pingpong" --transport "$t" --wake "$(wake_of "$w")" "${sharing[@]}" --samples 15000 \
        --domain "$domain" --rtt-out "$out/bare/$t-$w-$round.rtt_us" > "$out/bare/$t-$w-$round.json"
      echo "-- round $round $t $w bare: $(cat "$out/bare/$t-$w-$round.json")"
      "$bin/hilnet" run "$scenarios/bearing_step.yaml" --set transport="$t" --set dds.wake="$(wake_of "$w")" \
        --set dds.data_sharing="$(sharing_of "$w")" --outputs csv --out "$out/loop/$t-$w-$round" \
        | { grep -E "latency|misses" || true; } | sed "s/^/-- round $round $t $w loop: /"
    done
  done
done

echo "== 3/6 lockstep throughput, bearing_step_lockstep.yaml for 10 s, per vendor and design"
for t in "${transports[@]}"; do
  for w in $(designs_of "$t"); do
    "$bin/hilnet" run "$scenarios/bearing_step_lockstep.yaml" --set transport="$t" --set dds.wake="$(wake_of "$w")" \
      --set dds.data_sharing="$(sharing_of "$w")" --set duration_s=10 --outputs summary --out "$out/lockstep/$t-$w" \
      --quiet > /dev/null
    echo "-- $t $w: $(grep -E '"loop_realtime_factor"' "$out/lockstep/$t-$w/summary.json")"
  done
done

echo "== 4/6 in-process throughput, --outputs summary, end to end (3 runs each): 100 s of the bearing, and 10 s"
# 100 s is the throughput a sweep sees; a 10 s run also pays the fixed cost of
# starting the binary and reading the scenario (about 0.1 s), reported beside it.
mkdir -p "$out/inprocess"
for duration_s in 100 10; do
  : > "$out/inprocess/wall_times_$duration_s"
  for r in 1 2 3; do
    start=$(date +%s.%N)
    "$bin/hilnet" run "$scenarios/bearing_step_lockstep.yaml" --set mode=inprocess --set duration_s="$duration_s" \
      --outputs summary --out "$out/inprocess/$duration_s" --quiet > /dev/null
    end=$(date +%s.%N)
    echo "$start $end" >> "$out/inprocess/wall_times_$duration_s"
  done
  awk -v d="$duration_s" '{printf "-- %s s simulated: %.3f s\n", d, $2 - $1}' "$out/inprocess/wall_times_$duration_s"
done
start=$(date +%s.%N)
"$bin/hilnet" --help > /dev/null
end=$(date +%s.%N)
echo "$start $end" > "$out/inprocess/process_start"

echo "== 5/6 the loop under each DDS-Security level (docs/security.md), per vendor, three rounds interleaved"
# off, access control only (none), and each protection of the periodic topics.
levels=(off none origin rtps_origin sign encrypt)
for round in 1 2 3; do
  for transport in "${transports[@]}"; do
    for level in "${levels[@]}"; do
      case "$level" in
        off) sets=(--set security=off) ;;
        *) sets=(--set security=on --set security.protection.periodic="$level") ;;
      esac
      "$bin/hilnet" run "$scenarios/bearing_step.yaml" "${sets[@]}" --set transport="$transport" --outputs summary \
        --out "$out/security/$transport-$level-$round" \
        | { grep -E "latency|misses" || true; } | sed "s/^/-- round $round $transport $level: /"
    done
  done
done

echo "== 6/6 the loop with the scope attached and its page open in headless Chromium, and without, three rounds interleaved"
for round in 1 2 3; do
  "$bin/hilnet" run "$scenarios/bearing_step.yaml" --outputs summary --out "$out/scope/without-$round" \
    | { grep -E "latency|misses" || true; } | sed "s/^/-- round $round without the scope: /"
  port=$((18500 + round))
  python3 "$root/tests/bench/with_scope_page.py" "$port" "$bin/hilnet" run "$scenarios/bearing_step.yaml" \
    --scope "$port" --outputs summary --out "$out/scope/with-$round" \
    | { grep -E "latency|misses" || true; } | sed "s/^/-- round $round with the scope and its page: /"
done

# The report exits non-zero when a check failed; the results stay either way.
status=0
python3 "$root/tests/bench/bench_report.py" "$out" "${levels[@]}" || status=$?
echo "results in $out (bench.json, bench_latency.png, plant_controller_bench.json, bare/, loop/, lockstep/, security/, scope/)"
exit "$status"
