"""The observer study: do observers disturb a real-time 5 kHz loop?

    observer_study.py BIN_DIR SCENARIOS_DIR OUT [--rounds 20] [--window-s 1.0] [--second-runs 3]

One real-time run of bearing_step.yaml over Fast DDS. On a timetable kept on
the plant's clock, each of four observers joins and leaves the run `rounds`
times, each time in a window of its own, and every such window follows a
quiet one of the same length (and half a second after the observer before
it left):

  echo            hilnet echo measurement (Fast DDS), printing every sample
  control_list    hilnet control list, again and again
  scope_page      the run's scope page open in headless Chromium
  cyclone_reader  hilnet echo measurement --transport cyclonedds

Then a second bearing_step.yaml run on another domain, `second-runs` times,
each after a quiet window. Each late sample of the first run (plant_stats.json)
and each stall episode's cause (stalls.json) is put in its window. The check,
per observer: its product-attributed misses at most 1.2 x those of the quiet
windows before it, plus 0.1 % of its samples; and no watchdog trip of the
product's. The second run takes real CPU: its cost is reported, not bounded.

Writes OUT/observer_study.csv (a row a window), observer_study.json (the
totals and the verdicts) and observer_study.png, and exits 1 when a check
fails. Long: about (8 rounds + 10 s a second run) seconds; it says where it is.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scope"))
from chromium_pipe import Chromium  # noqa: E402

OBSERVERS = ["echo", "control_list", "scope_page", "cyclone_reader"]
CAUSES = ["host", "scheduler", "product", "unattributed"]
RATIO, ALLOWANCE = 1.2, 0.001
RATE_HZ = 5000.0
SECOND_RUN_S = 3.0
WATCHDOG_S = 0.5
SETTLE_S = 0.5  # after an observer leaves, before the next quiet window: what it set going ends


def now_ns():
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)  # the plant's clock


def wait_for(path, seconds):
    end = time.monotonic() + seconds
    while not os.path.exists(path):
        if time.monotonic() > end:
            raise SystemExit(f"observer study: {path} did not appear in {seconds} s")
        time.sleep(0.05)
    time.sleep(0.05)  # written in one go, but give it a moment
    with open(path) as f:
        return json.load(f)


def sleep_until_ns(t_ns):
    left = (t_ns - now_ns()) * 1e-9
    if left > 0:
        time.sleep(left)


class Observer:
    """One observer, started at a window's start and stopped at its end."""

    def __init__(self, kind, bin_dir, domain, browser, scope_url):
        self.kind, self.bin, self.domain, self.browser, self.url = kind, bin_dir, domain, browser, scope_url
        self.process = None

    def _spawn(self, args):
        return subprocess.Popen([os.path.join(self.bin, "hilnet")] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def join(self):
        d = ["--domain", str(self.domain)]
        if self.kind == "echo":
            self.process = self._spawn(["echo", "measurement"] + d + ["--idle-exit", "5"])
        elif self.kind == "cyclone_reader":
            self.process = self._spawn(["echo", "measurement", "--transport", "cyclonedds"] + d + ["--idle-exit", "5"])
        elif self.kind == "scope_page":
            self.browser.page("Page.navigate", {"url": self.url})

    def during(self, until_ns):
        # hilnet control list: one listing after another until the window ends.
        while self.kind == "control_list" and now_ns() < until_ns:
            left_s = max(0.2, (until_ns - now_ns()) * 1e-9)
            subprocess.run([os.path.join(self.bin, "hilnet"), "control", "list", "bearing", "--domain", str(self.domain),
                            "--listen", f"{min(0.3, left_s):.2f}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=10)
        sleep_until_ns(until_ns)

    def leave(self):
        if self.process is not None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
            self.process = None
        if self.kind == "scope_page":
            self.browser.page("Page.navigate", {"url": "about:blank"})


def count_in_windows(windows, run_dir):
    """Misses and their causes per window; windows from a watchdog trip on are dropped."""
    with open(os.path.join(run_dir, "plant_stats.json")) as f:
        plant = json.load(f)
    late = plant["late_samples"]
    tripped_ns = plant.get("watchdog_trip_monotonic_ns")
    if tripped_ns is not None:
        windows[:] = [w for w in windows if w["end_ns"] <= tripped_ns]
    with open(os.path.join(run_dir, "stalls.json")) as f:
        stalls = json.load(f)
    for w in windows:
        w["misses"] = sum(1 for t in late["at_monotonic_ns"] if w["start_ns"] <= t < w["end_ns"])
        for c in CAUSES:
            w[c] = 0
    for e in stalls["episodes"]:
        if e["kind"] != "deadline_misses":
            continue
        for w in windows:
            if w["start_ns"] <= e["at_monotonic_ns"] < w["end_ns"]:
                w[e["cause"]] += e["samples"]
    return stalls


def pooled(windows):
    samples = sum(w["samples"] for w in windows)
    out = {"windows": len(windows), "samples": samples,
           "miss_rate": sum(w["misses"] for w in windows) / samples if samples else None}
    for c in CAUSES:
        out[c + "_rate"] = sum(w[c] for w in windows) / samples if samples else None
    return out


def plot(out, totals):
    rows = [(k, totals[k]["without"], totals[k]["with"]) for k in OBSERVERS + ["second_run"] if k in totals]
    with open(os.path.join(out, "observer_study.dat"), "w") as f:
        for kind, without, with_ in rows:
            f.write(f"{kind} {100 * without['product_rate']:.4f} {100 * with_['product_rate']:.4f} "
                    f"{100 * without['miss_rate']:.4f} {100 * with_['miss_rate']:.4f}\n")
    script = """set terminal pngcairo size 900,480
set output 'observer_study.png'
set title "Observers joining and leaving a 5 kHz real-time loop\\ndeadline misses in the windows with each, and in the quiet windows before them"
set ylabel 'misses (% of the window''s samples)'
set style data histogram
set style histogram cluster gap 1
set style fill solid 0.8 border -1
set key top left
set yrange [0:*]
set xtics noenhanced
plot 'observer_study.dat' using 4:xtic(1) title 'all, quiet', '' using 5 title 'all, observer', \\
     '' using 2 title 'product, quiet', '' using 3 title 'product, observer'
"""
    with open(os.path.join(out, "observer_study.gp"), "w") as f:
        f.write(script)
    subprocess.run(["gnuplot", "observer_study.gp"], cwd=out, check=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin_dir")
    ap.add_argument("scenarios")
    ap.add_argument("out")
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--window-s", type=float, default=1.0)
    ap.add_argument("--second-runs", type=int, default=3)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    domain, second_domain, port = 150 + os.getpid() % 20, 175 + os.getpid() % 20, 18000 + os.getpid() % 1000
    window_ns = int(a.window_s * 1e9)
    second_block_s = a.window_s + SECOND_RUN_S + 6.0  # quiet, then the second run's start-up, loop and end
    duration_s = 2.0 + a.rounds * len(OBSERVERS) * (2 * a.window_s + SETTLE_S + 0.3) + a.second_runs * second_block_s + 2.0
    run_dir = os.path.join(a.out, "run")
    print(f"observer study: one {duration_s:.0f} s real-time run, {a.rounds} rounds of {len(OBSERVERS)} observers, "
          f"{a.second_runs} second runs beside it", flush=True)
    browser = Chromium(time.monotonic() + duration_s + 120)
    time.sleep(2.0)  # its start takes both cores for a moment
    run = subprocess.Popen([os.path.join(a.bin_dir, "hilnet"), "run", os.path.join(a.scenarios, "bearing_step.yaml"),
                            "--out", run_dir, "--outputs", "summary", "--scope", str(port),
                            "--set", f"duration_s={duration_s}", "--set", f"dds.domain_id={domain}",
                            # It counts misses: a host stall past the 20 ms watchdog (this VM
                            # takes a vCPU for up to 100 ms) must not end the loop it watches.
                            "--set", f"watchdog.timeout_s={WATCHDOG_S}"],
                           stdout=open(os.path.join(a.out, "run.log"), "w"), stderr=subprocess.STDOUT)
    windows = []
    try:
        t0 = wait_for(os.path.join(run_dir, "plant_started.json"), 60)["t0_monotonic_ns"]
        at = t0 + 2 * 10**9
        for r in range(a.rounds):
            for kind in OBSERVERS:
                windows.append({"round": r, "kind": kind, "phase": "without", "start_ns": at, "end_ns": at + window_ns})
                at += window_ns
                sleep_until_ns(at)
                o = Observer(kind, a.bin_dir, domain, browser, f"http://127.0.0.1:{port}/")
                o.join()
                o.during(at + window_ns)
                o.leave()
                end = max(at + window_ns, now_ns())
                windows.append({"round": r, "kind": kind, "phase": "with", "start_ns": at, "end_ns": end})
                at = end + int(SETTLE_S * 1e9)
                sleep_until_ns(at)
            print(f"observer study: round {r + 1} of {a.rounds} done", flush=True)
        for r in range(a.second_runs):
            windows.append({"round": r, "kind": "second_run", "phase": "without", "start_ns": at, "end_ns": at + window_ns})
            sleep_until_ns(at + window_ns)
            second_dir = os.path.join(a.out, f"second_run_{r}")
            second = subprocess.Popen([os.path.join(a.bin_dir, "hilnet"), "run", os.path.join(a.scenarios, "bearing_step.yaml"),
                                       "--out", second_dir, "--outputs", "summary", "--set", f"duration_s={SECOND_RUN_S}",
                                       "--set", f"dds.domain_id={second_domain}"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            started = wait_for(os.path.join(second_dir, "plant_started.json"), 30)["t0_monotonic_ns"]
            second.wait(timeout=60)
            windows.append({"round": r, "kind": "second_run", "phase": "with", "start_ns": started,
                            "end_ns": started + int(SECOND_RUN_S * 1e9)})
            at = max(now_ns(), at + int(second_block_s * 1e9))
            print(f"observer study: second run {r + 1} of {a.second_runs} done", flush=True)
    finally:
        code = run.wait()
        browser.close()
    if code != 0:
        raise SystemExit(f"observer study: hilnet run exited with {code}; see {a.out}/run.log")
    for w in windows:
        w["samples"] = int(round((w["end_ns"] - w["start_ns"]) * 1e-9 * RATE_HZ))
    stalls = count_in_windows(windows, run_dir)
    with open(os.path.join(a.out, "observer_study.csv"), "w") as f:
        keys = ["round", "kind", "phase", "start_ns", "end_ns", "samples", "misses"] + CAUSES
        f.write(",".join(keys) + "\n")
        for w in windows:
            f.write(",".join(str(w[k]) for k in keys) + "\n")
    totals, failed = {}, []
    for kind in OBSERVERS + ["second_run"]:
        mine = [w for w in windows if w["kind"] == kind]
        if not mine:
            continue
        t = {"without": pooled([w for w in mine if w["phase"] == "without"]),
             "with": pooled([w for w in mine if w["phase"] == "with"])}
        if kind != "second_run":
            bound = RATIO * t["without"]["product_rate"] + ALLOWANCE
            t["product_bound_rate"] = bound
            t["passed"] = t["with"]["product_rate"] <= bound
            if not t["passed"]:
                failed.append(kind)
        totals[kind] = t
    product_trips = stalls["trips_by_cause"]["product"]
    if product_trips > 0:
        failed.append("a watchdog trip of the product's")
    result = {"rounds": a.rounds, "windows_counted": len(windows), "window_s": a.window_s, "ratio": RATIO, "allowance_rate": ALLOWANCE,
              "observers": totals, "trips_by_cause": stalls["trips_by_cause"], "misses_by_cause": stalls["misses_by_cause"],
              "failed": failed}
    with open(os.path.join(a.out, "observer_study.json"), "w") as f:
        json.dump(result, f, indent=1)
    plot(a.out, totals)
    for kind, t in totals.items():
        bound = f", bound {100 * t['product_bound_rate']:.3f} %" if "product_bound_rate" in t else " (reported, not bounded)"
        print(f"observer study: {kind:15s} misses {100 * t['without']['miss_rate']:.3f} % quiet, {100 * t['with']['miss_rate']:.3f} % "
              f"with; product {100 * t['without']['product_rate']:.3f} % quiet, {100 * t['with']['product_rate']:.3f} % with{bound}")
    print(f"observer study: trips by cause {stalls['trips_by_cause']}; {a.out}/observer_study.{{csv,json,png}}")
    if failed:
        print("observer study: FAILED: " + ", ".join(failed), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
