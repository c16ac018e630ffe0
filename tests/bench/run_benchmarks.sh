#!/usr/bin/env bash
# The figures of docs/performance.md, measured in one run on this machine:
# plant cost per 5 kHz sample, controller step cost, and the DDS loop latency
# next to a bare Fast DDS ping-pong of the same payload.
#   run_benchmarks.sh BIN_DIR OUT_DIR      (./hilnet bench runs it in a private netns)
set -euo pipefail
bin="$1"
out="$2"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$out"
echo "== 1/4 plant and controller cost (Google Benchmark)"
"$bin/plant_controller_bench" --benchmark_min_time=0.5 --benchmark_out="$out/plant_controller_bench.json" \
  --benchmark_out_format=json
echo "== 2/4 bare Fast DDS ping-pong, Measurement out / Command back, paced at 5 kHz, 15000 round trips"
"$bin/dds_pingpong" --samples 15000 --domain 231 | tee "$out/dds_pingpong.json"
echo "== 3/4 hilnet loop: bearing_step.yaml, real time over Fast DDS, 15000 samples"
"$bin/hilnet" run "$root/deploy/scenarios/bearing_step.yaml" --out "$out/bearing_step"
echo "== 4/4 the same loop under each DDS-Security level (docs/security.md), two rounds interleaved"
levels=(off access_control sign encrypt)
for round in 1 2; do
  for level in "${levels[@]}"; do
    case "$level" in
      off) sets=(--set security=off) ;;
      access_control) sets=(--set security=on --set security.protection.periodic=none) ;;
      *) sets=(--set security=on --set security.protection.periodic="$level") ;;
    esac
    echo "-- round $round: $level"
    "$bin/hilnet" run "$root/deploy/scenarios/bearing_step.yaml" "${sets[@]}" --out "$out/security/$level-$round" | grep -E "latency|misses"
  done
done
python3 - "$out" "${levels[@]}" <<'PY'
import json, statistics, sys
out, levels = sys.argv[1], sys.argv[2:]
table = {}
for level in levels:
    runs = [json.load(open(f"{out}/security/{level}-{r}/summary.json")) for r in (1, 2)]
    table[level] = {
        "loop_latency_us": {"p50": [r["latency_us"]["p50"] for r in runs], "p99": [r["latency_us"]["p99"] for r in runs]},
        "loop_miss_rate": [r["deadline_miss_rate"] for r in runs],
    }
json.dump(table, open(f"{out}/security_levels.json", "w"), indent=2)
print(f"{'level':16} {'p50 [us]':>16} {'p99 [us]':>16} {'miss rate':>16}")
for level, t in table.items():
    f = lambda v, k=1: " / ".join(f"{x * k:.1f}" for x in v)
    print(f"{level:16} {f(t['loop_latency_us']['p50']):>16} {f(t['loop_latency_us']['p99']):>16} {f(t['loop_miss_rate'], 100) + ' %':>16}")
PY
echo "results in $out (plant_controller_bench.json, dds_pingpong.json, bearing_step/summary.json, security_levels.json)"
