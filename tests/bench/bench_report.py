"""bench.json and bench_latency.png from one ./hilnet bench run (run_benchmarks.sh).

    bench_report.py OUT_DIR SECURITY_LEVEL...   (off, then each security.protection.periodic)

Per DDS vendor: the bare exchange and the loop of each design (each
figure the median over three interleaved rounds, the rounds beside it), the
fastest design's figures at the section's top (the issue's keys), and whether
the loop stays within 1.3x the bare round trip, 1.5x its over-period rate,
and lockstep within 0.8 / (bare RTT x rate). No numpy: json, csv and sorting.
"""
import csv
import json
import math
import os
import subprocess
import sys

out, levels = sys.argv[1], sys.argv[2:]
TRANSPORTS = ("fastdds", "cyclonedds")
# As run_benchmarks.sh's designs_of: a wake, with _iceoryx over shared memory.
DESIGNS = {"fastdds": ("wait", "listener"), "cyclonedds": ("wait", "listener", "listener_iceoryx")}
RATE_HZ = 5000.0


def load(path):
    with open(path) as f:
        return json.load(f)


def percentile(sorted_values, q):
    """Nearest rank, as common/percentile.h."""
    if not sorted_values:
        return None
    i = max(0, min(len(sorted_values) - 1, math.ceil(q * len(sorted_values)) - 1))
    return sorted_values[i]


def loop_latencies(run_dir):
    with open(os.path.join(run_dir, "samples.csv")) as f:
        return sorted(float(r["latency_us"]) for r in csv.DictReader(f) if r["latency_us"])


ROUNDS = (1, 2, 3)


def median(values):
    v = sorted(values)
    return v[len(v) // 2]


bench = {"rate_hz": RATE_HZ, "rounds": len(ROUNDS)}
curves = []  # (title, file of sorted values): the middle round's
for t in TRANSPORTS:
    designs = {}
    for w in DESIGNS[t]:
        bare = [load(f"{out}/bare/{t}-{w}-{r}.json") for r in ROUNDS]
        loop = [load(f"{out}/loop/{t}-{w}-{r}/summary.json") for r in ROUNDS]
        lockstep = load(f"{out}/lockstep/{t}-{w}/summary.json")
        lat = loop_latencies(f"{out}/loop/{t}-{w}-2")
        with open(f"{out}/loop/{t}-{w}-2.latency_us", "w") as f:
            f.write("\n".join(f"{v:.3f}" for v in lat) + "\n")
        curves.append((f"{t} {w}, bare", f"{out}/bare/{t}-{w}-2.rtt_us"))
        curves.append((f"{t} {w}, loop", f"{out}/loop/{t}-{w}-2.latency_us"))
        # Each figure is the median over the rounds; the rounds themselves beside it.
        designs[w] = {
            "bare_rtt_us": {"p50": median(b["rtt_us"]["p50"] for b in bare), "p99": median(b["rtt_us"]["p99"] for b in bare)},
            "bare_over_period_rate": median(b["over_period_rate"] for b in bare),
            "bare_lost": [b["lost"] for b in bare],
            "loop_latency_us": {"p50": median(l["latency_us"]["p50"] for l in loop),
                                "p99": median(l["latency_us"]["p99"] for l in loop)},
            "loop_miss_rate": median(l["deadline_miss_rate"] for l in loop),
            "rounds": [{"bare_rtt_p50_us": b["rtt_us"]["p50"], "loop_latency_p50_us": l["latency_us"]["p50"],
                        "bare_over_period_rate": b["over_period_rate"], "loop_miss_rate": l["deadline_miss_rate"]}
                       for b, l in zip(bare, loop)],
            "lockstep_realtime_factor": lockstep["loop_realtime_factor"],
        }
        designs[w]["loop_overhead_us"] = designs[w]["loop_latency_us"]["p50"] - designs[w]["bare_rtt_us"]["p50"]
    fastest = min(DESIGNS[t], key=lambda w: designs[w]["bare_rtt_us"]["p50"])
    d = designs[fastest]
    floor = 0.8 / (d["bare_rtt_us"]["p50"] * 1e-6 * RATE_HZ)
    bench[t] = {
        "design": fastest,
        "bare_rtt_us": d["bare_rtt_us"],
        "loop_latency_us": d["loop_latency_us"],
        "loop_miss_rate": d["loop_miss_rate"],
        "bare_over_period_rate": d["bare_over_period_rate"],
        "lockstep_realtime_factor": d["lockstep_realtime_factor"],
        "checks": {
            "loop_p50_over_bare_p50": d["loop_latency_us"]["p50"] / d["bare_rtt_us"]["p50"],
            "loop_p50_within_1_3x_bare": d["loop_latency_us"]["p50"] <= 1.3 * d["bare_rtt_us"]["p50"],
            "loop_miss_rate_within_1_5x_bare": d["loop_miss_rate"] <= 1.5 * d["bare_over_period_rate"],
            "lockstep_floor": floor,
            "lockstep_at_least_floor": (d["lockstep_realtime_factor"] or 0.0) >= floor,
        },
        "designs": designs,
    }

def wall_times(path):
    with open(path) as f:
        return sorted(end - start for start, end in (map(float, line.split()) for line in f if line.strip()))


# Throughput: 100 s of the bearing, end to end, median of 3; the 10 s run and
# the bare start of the binary show the fixed cost a short run carries.
walls_100 = wall_times(f"{out}/inprocess/wall_times_100")
walls_10 = wall_times(f"{out}/inprocess/wall_times_10")
bench["inprocess_wall_s"] = {"100": walls_100, "10": walls_10}
bench["inprocess_realtime_factor"] = 100.0 / walls_100[len(walls_100) // 2]
bench["inprocess_10s_realtime_factor"] = 10.0 / walls_10[len(walls_10) // 2]
bench["inprocess_loop_realtime_factor"] = load(f"{out}/inprocess/100/summary.json")["loop_realtime_factor"]
bench["process_start_s"] = wall_times(f"{out}/inprocess/process_start")[0]
bench["inprocess_at_least_200"] = bench["inprocess_realtime_factor"] >= 200.0
bench["cyclonedds_loop_p50_below_fastdds"] = (
    bench["cyclonedds"]["loop_latency_us"]["p50"] < bench["fastdds"]["loop_latency_us"]["p50"])

# The loop under each DDS-Security level, per vendor, three interleaved
# rounds. The secured default (run/scenario.h: Cyclone DDS, rtps_origin) must
# miss no more than 1.5 x the open loop on the same vendor, medians of the
# rounds; each round's ratio beside it.
SECURED_DEFAULT = ("cyclonedds", "rtps_origin")
security = {}
for transport in TRANSPORTS:
    security[transport] = {}
    for level in levels:
        runs = [load(f"{out}/security/{transport}-{level}-{r}/summary.json") for r in ROUNDS]
        security[transport][level] = {
            "loop_latency_us": {"p50": [r["latency_us"]["p50"] for r in runs], "p99": [r["latency_us"]["p99"] for r in runs]},
            "loop_miss_rate": [r["deadline_miss_rate"] for r in runs],
            "loop_miss_rate_median": median(r["deadline_miss_rate"] for r in runs),
        }
vendor, level = SECURED_DEFAULT
default_rate = security[vendor][level]["loop_miss_rate_median"]
open_rate = security[vendor]["off"]["loop_miss_rate_median"]
security["secured_default"] = {
    "transport": vendor,
    "periodic": level,
    "miss_rate_over_open": default_rate / open_rate if open_rate > 0 else None,
    "round_ratios": [d / o if o > 0 else None for d, o in zip(security[vendor][level]["loop_miss_rate"],
                                                              security[vendor]["off"]["loop_miss_rate"])],
    "within_1_5x_open": default_rate <= 1.5 * open_rate,
}
bench["security_levels"] = security
# The loop with the scope attached and its page open, beside the loop without
# it (Fast DDS, bearing_step.yaml, three interleaved rounds): the medians.
without = [load(f"{out}/scope/without-{r}/summary.json") for r in ROUNDS]
with_scope = [load(f"{out}/scope/with-{r}/summary.json") for r in ROUNDS]
p50_without = median(r["latency_us"]["p50"] for r in without)
p50_with = median(r["latency_us"]["p50"] for r in with_scope)
bench["scope"] = {
    "loop_latency_p50_us": {"without": p50_without, "with_page_open": p50_with},
    "loop_miss_rate": {"without": median(r["deadline_miss_rate"] for r in without),
                       "with_page_open": median(r["deadline_miss_rate"] for r in with_scope)},
    "rounds_p50_us": {"without": [r["latency_us"]["p50"] for r in without],
                      "with_page_open": [r["latency_us"]["p50"] for r in with_scope]},
    "p50_with_over_without": p50_with / p50_without,
    "p50_within_10_percent": abs(p50_with / p50_without - 1.0) <= 0.10,
}
plant = load(f"{out}/plant_controller_bench.json")
bench["plant_controller_ns"] = {b["name"]: b["real_time"] for b in plant["benchmarks"]}

with open(f"{out}/bench.json", "w") as f:
    json.dump(bench, f, indent=2)

print(f"{'vendor':11} {'design':16} {'bare p50/p99 [us]':>18} {'loop p50/p99 [us]':>18} {'overhead':>9} "
      f"{'bare over':>10} {'loop miss':>10} {'lockstep x':>10}")
for t in TRANSPORTS:
    for w in DESIGNS[t]:
        d = bench[t]["designs"][w]
        print(f"{t:11} {w:16} {d['bare_rtt_us']['p50']:8.1f}/{d['bare_rtt_us']['p99']:<9.1f} "
              f"{d['loop_latency_us']['p50']:8.1f}/{d['loop_latency_us']['p99']:<9.1f} {d['loop_overhead_us']:8.1f} "
              f"{100 * d['bare_over_period_rate']:9.2f}% {100 * d['loop_miss_rate']:9.2f}% {d['lockstep_realtime_factor'] or 0.0:10.2f}")
for t in TRANSPORTS:
    c = bench[t]["checks"]
    print(f"{t}: fastest design {bench[t]['design']}; loop p50 = {c['loop_p50_over_bare_p50']:.2f} x bare "
          f"({'ok' if c['loop_p50_within_1_3x_bare'] else 'ABOVE 1.3x'}); miss rate "
          f"{'within' if c['loop_miss_rate_within_1_5x_bare'] else 'ABOVE'} 1.5x bare; lockstep "
          f"{bench[t]['lockstep_realtime_factor'] or 0.0:.2f} x real time vs floor {c['lockstep_floor']:.2f}")
print(f"in process: {bench['inprocess_realtime_factor']:.1f} x real time end to end over 100 s "
      f"({'ok' if bench['inprocess_at_least_200'] else 'BELOW 200'}; loop alone "
      f"{bench['inprocess_loop_realtime_factor']:.1f} x); a 10 s run {bench['inprocess_10s_realtime_factor']:.1f} x, "
      f"of which {bench['process_start_s']:.3f} s is starting the binary")

sc = bench["scope"]
print(f"scope: loop p50 {sc['loop_latency_p50_us']['with_page_open']:.1f} us with the page open against "
      f"{sc['loop_latency_p50_us']['without']:.1f} us without ({sc['p50_with_over_without']:.3f} x, "
      f"{'within' if sc['p50_within_10_percent'] else 'OUTSIDE'} 10 %); miss rate "
      f"{100 * sc['loop_miss_rate']['with_page_open']:.2f} % against {100 * sc['loop_miss_rate']['without']:.2f} %")

print(f"{'security':11} {'level':12} {'loop p50 [us], rounds':>26} {'misses, rounds':>24}")
for t in TRANSPORTS:
    for level in levels:
        d = security[t][level]
        p50 = "/".join(f"{v:.1f}" for v in d["loop_latency_us"]["p50"])
        miss = "/".join(f"{100 * v:.2f}" for v in d["loop_miss_rate"])
        print(f"{t:11} {level:12} {p50:>26} {miss + ' %':>24}")
sd = security["secured_default"]
print(f"secured default ({sd['transport']}, {sd['periodic']}): misses {sd['miss_rate_over_open'] or 0.0:.2f} x the open loop "
      f"(medians; rounds {', '.join(f'{r:.2f}' if r is not None else '-' for r in sd['round_ratios'])}), "
      f"{'within' if sd['within_1_5x_open'] else 'ABOVE'} 1.5 x")

# Empirical distributions (CDF) of every bare exchange and loop, log time axis.
# One colour per vendor and design; the bare exchange dashed, the loop solid.
COLOURS = ("#7b2cbf", "#009e73", "#56b4e9", "#e69f00", "#d55e00", "#000000")
# The script names its files relative to --out and gnuplot runs there: a
# quote in the directory's name would end the string it stands in.
plot = [f"'{os.path.relpath(path, out)}' using 1:(1.0/{sum(1 for _ in open(path))}) smooth cumulative with lines lw 2 "
        f"lc rgb '{COLOURS[(i // 2) % len(COLOURS)]}' dt {1 if i % 2 else 2} title '{title}'"
        for i, (title, path) in enumerate(curves)]
script = "\n".join([
    "set terminal pngcairo size 1000,650 noenhanced",  # design names hold underscores
    "set output 'bench_latency.png'",
    "set title 'Round trip at 5 kHz: bare exchange and hilnet loop, per DDS vendor and design (round 2 of 3)'",
    "set xlabel 'round trip / loop latency [us]'", "set ylabel 'fraction of samples at or below'",
    "set logscale x", "set xrange [10:2000]", "set yrange [0:1]", "set grid", "set key right bottom",
    "plot " + ", ".join(plot), ""])
with open(f"{out}/bench_latency.gp", "w") as f:
    f.write(script)
subprocess.run(["gnuplot", "bench_latency.gp"], check=True, cwd=out)

# Every pass/fail check above, by name; ./hilnet bench exits non-zero when one fails.
failed = [f"{t}: {name}" for t in TRANSPORTS for name, ok in bench[t]["checks"].items() if isinstance(ok, bool) and not ok]
if not bench["inprocess_at_least_200"]:
    failed.append("in process: at least 200 x real time")
if not sd["within_1_5x_open"]:
    failed.append("security: the secured default's misses within 1.5 x the open loop's")
if not sc["p50_within_10_percent"]:
    failed.append("scope: loop p50 within 10 % with the page open")
for f in failed:
    print(f"bench check failed: {f}")
print(f"bench: {len(failed)} checks failed" if failed else "bench: every check passed")
sys.exit(1 if failed else 0)
