#!/usr/bin/env bash
# Redundancy as the answer to a host that stalls (issue 27, item 4): N
# real-time runs of bearing_step.yaml without and with `redundancy:
# hot_standby`, interleaved, and their deadline misses, watchdog trips and
# hand-overs by cause (the stall detector's verdicts). Writes
#   runs.csv (one row a run), redundancy.json (the totals), redundancy.png.
#   redundancy_study.sh BIN_DIR OUT_DIR [N=20]   (run it in a private netns)
set -euo pipefail
bin="$1"
out="$2"
n="${3:-20}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$out/runs"
for i in $(seq 1 "$n"); do
  for redundancy in none hot_standby; do
    printf '\rredundancy study: run %d/%d, %-11s' "$i" "$n" "$redundancy" >&2
    "$bin/hilnet" run "$root/deploy/scenarios/bearing_step.yaml" --out "$out/runs/${redundancy}_$i" --outputs summary \
      --set "redundancy=$redundancy" >"$out/runs/${redundancy}_$i.log" 2>&1 || true
  done
done
echo >&2
python3 - "$out" "$n" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
causes = ["host", "scheduler", "product", "unattributed"]
rows, totals = [], {}
for redundancy in ["none", "hot_standby"]:
    t = {"runs": 0, "failed_runs": 0, "trips": dict.fromkeys(causes, 0), "misses": dict.fromkeys(causes, 0),
         "samples": 0, "handovers": {"failovers": 0, "spurious": 0, "to_stronger": 0}, "miss_rate": [], "p50_us": [], "p99_us": [],
         "host_trip_proofs": []}
    for i in range(1, n + 1):
        try:
            s = json.load(open(f"{out}/runs/{redundancy}_{i}/summary.json"))
        except (OSError, ValueError):
            t["failed_runs"] += 1
            continue
        t["runs"] += 1
        st = s["stalls"]
        for c in causes:
            t["trips"][c] += st["trips_by_cause"][c]
            t["misses"][c] += st["misses_by_cause"][c]
        for k in t["handovers"]:
            t["handovers"][k] += s["handovers"][k]
        t["samples"] += s["samples"]
        t["miss_rate"].append(s["deadline_miss_rate"])
        t["p50_us"].append(s["latency_us"]["p50"])
        t["p99_us"].append(s["latency_us"]["p99"])
        for e in st["episodes"]:
            if e["kind"] == "watchdog_trip" and e["cause"] == "host":
                t["host_trip_proofs"].append({"run": i, "canary_cpu": e["canary_cpu"], "canary_gap_us": e["canary_gap_us"],
                                              "stall_us": e["stall_us"]})
        rows.append([redundancy, i, s["deadline_miss_rate"], s["watchdog_trips"], s["latency_us"]["p50"], s["latency_us"]["p99"]]
                    + [st["misses_by_cause"][c] for c in causes] + [st["trips_by_cause"][c] for c in causes]
                    + [s["handovers"]["failovers"], s["handovers"]["spurious"]])
    for k in ["miss_rate", "p50_us", "p99_us"]:
        v = t.pop(k)
        t[k] = {"median": statistics.median(v), "min": min(v), "max": max(v)} if v else None
    totals[redundancy] = t
with open(f"{out}/runs.csv", "w") as f:
    f.write("redundancy,run,miss_rate,watchdog_trips,p50_us,p99_us," + ",".join(f"misses_{c}" for c in causes) + ","
            + ",".join(f"trips_{c}" for c in causes) + ",failovers,spurious_handovers\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + "\n")
json.dump(totals, open(f"{out}/redundancy.json", "w"), indent=2)
with open(f"{out}/misses.dat", "w") as f:
    for c in causes:
        f.write(f"{c} {totals['none']['misses'][c]} {totals['hot_standby']['misses'][c]}\n")
for r, t in totals.items():
    print(f"{r:11s}: {t['runs']} runs, trips {t['trips']}, misses {t['misses']}, miss rate median "
          f"{100 * t['miss_rate']['median']:.2f} %, p50 {t['p50_us']['median']:.1f} us, p99 {t['p99_us']['median']:.1f} us, "
          f"hand-overs {t['handovers']}")
PY
cat >"$out/redundancy.gp" <<'GP'
set terminal pngcairo size 800,450
set output 'redundancy.png'
set title 'bearing\_step.yaml in real time: deadline misses by cause, without and with a hot standby'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel 'deadline misses, all runs'
set grid ytics
plot 'misses.dat' using 2:xtic(1) title 'no standby', '' using 3 title 'hot standby'
GP
(cd "$out" && gnuplot redundancy.gp)
echo "redundancy study: $out/{runs.csv,redundancy.json,redundancy.png}"
