#!/usr/bin/env bash
# The 10-minute soak of issue 6 (not in CI): bearing_soak.yaml in real time at
# 5 kHz, two lead-lags handing the plant over every 10 s. Samples the resident
# memory of every hilnet process every 10 s and writes, next to the run:
#   rss.csv (t_s, process, rss_mb), rss.png, soak.json (swaps, memory growth).
#   soak.sh BIN_DIR OUT_DIR [--set k=v ...]   (./hilnet soak runs it in a private netns)
set -euo pipefail
bin="$1"
out="$2"
shift 2
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$out"
"$bin/hilnet" run "$root/deploy/scenarios/bearing_soak.yaml" --out "$out/run" "$@" &
run_pid=$!
echo "t_s,process,rss_mb" >"$out/rss.csv"
start=$(date +%s)
while kill -0 "$run_pid" 2>/dev/null; do
  now=$(( $(date +%s) - start ))
  for p in plant_server controller_client; do
    i=0
    for pid in $(pgrep -f "$bin/$p " || true); do  # -f: comm is cut to 15 characters
      rss_kb=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo "")
      [ -n "$rss_kb" ] && echo "$now,${p}_$i,$(awk -v k="$rss_kb" 'BEGIN {printf "%.1f", k / 1024}')" >>"$out/rss.csv"
      i=$((i + 1))
    done
  done
  printf '\rsoak: %4d s' "$now" >&2
  sleep 10
done
echo >&2
status=0
wait "$run_pid" || status=$?
python3 - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
rss = {}
for row in csv.DictReader(open(f"{out}/rss.csv")):
    rss.setdefault(row["process"], []).append((int(row["t_s"]), float(row["rss_mb"])))
summary = json.load(open(f"{out}/run/summary.json"))
memory = {}
for p, v in rss.items():
    settled = [m for t, m in v if t >= 30] or [m for _, m in v]  # after start-up
    memory[p] = {"first_mb": v[0][1], "max_mb": max(m for _, m in v), "last_mb": v[-1][1],
                 "growth_after_30s_mb": max(settled) - settled[0]}
soak = {"swaps": summary.get("swaps"), "memory": memory,
        "watchdog_trips": summary["watchdog_trips"], "contact": summary["contact"],
        "skipped_samples": summary.get("skipped_samples"), "deadline_miss_rate": summary["deadline_miss_rate"],
        "latency_us": summary["latency_us"]}
json.dump(soak, open(f"{out}/soak.json", "w"), indent=2)
print(json.dumps(soak, indent=2))
PY
# In $out, with relative names: a quote in its name would end the strings.
(cd -- "$out" && gnuplot -e "set terminal pngcairo size 900,500; set output 'rss.png'; set datafile separator ',';
  set termoption noenhanced; set title 'Soak: resident memory of each process'; set xlabel 't (s)'; set ylabel 'RSS (MB)'; set key outside;
  procs = system(\"tail -n +2 rss.csv | cut -d, -f2 | sort -u | tr '\\n' ' '\");
  plot for [p in procs] '< grep ,'.p.', rss.csv' using 1:3 with linespoints title p") 2>/dev/null || true
exit "$status"
