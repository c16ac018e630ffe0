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
echo "== 1/3 plant and controller cost (Google Benchmark)"
"$bin/plant_controller_bench" --benchmark_min_time=0.5 --benchmark_out="$out/plant_controller_bench.json" \
  --benchmark_out_format=json
echo "== 2/3 bare Fast DDS ping-pong, Measurement out / Command back, paced at 5 kHz, 15000 round trips"
"$bin/dds_pingpong" --samples 15000 --domain 231 | tee "$out/dds_pingpong.json"
echo "== 3/3 hilnet loop: bearing_step.yaml, real time over Fast DDS, 15000 samples"
"$bin/hilnet" run "$root/deploy/scenarios/bearing_step.yaml" --out "$out/bearing_step"
echo "results in $out (plant_controller_bench.json, dds_pingpong.json, bearing_step/summary.json)"
