"""The long checks, too long for ./hilnet test: each passes or fails, one summary.

    long_checks.py BIN_DIR OUT [--only NAME ...]      (./hilnet soak runs it in a private netns)

  soak             bearing_soak.yaml, 10 min at 5 kHz, a swap every 10 s: every
                   swap honoured, no spurious hand-over, no trip nor contact the
                   product's (tests/bench/soak.sh)
  observer_study   observers join and leave a 5 kHz run 20 times each
                   (tests/bench/observer_study.py)
  failover_kills   20 kills of the owner: the standby takes over every time, no
                   contact (bearing_failover_kills.yaml)
  scale            hilnet scale: one loop holds (no trip, no contact, misses < 5 %)
  scope_attach     hilnet scope attached to a running loop serves its state
  budget_run       a real-time stepped sine, then hilnet budget --run on it
  security_levels  the secured loop (Cyclone DDS) with each protection of its periodic topics
  forgery          the raw-RTPS forger (steer, poison) against every protection
                   kind on both vendors, and secured runs across vendors: the
                   secured default refuses both attacks, access control alone
                   does not (the table behind docs/security.md; forgery.csv)
  can_fd           the bearing over CAN FD in the guest (./hilnet can-vm)
  live_control     bearing_live_control.yaml in real time
  rogue            bearing_rogue.yaml in real time: the rogue's commands never applied

A verdict is pass, fail, host (failed, and the stall detector proves the host
took the CPU over it: said with its proof, never a pass) or skipped (the
machine cannot run it, said why). Writes OUT/long_checks.json; exits 1 when a
check failed.
"""
import argparse
import json
import os
import subprocess
import sys
import time
import urllib.request

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCENARIOS = os.path.join(ROOT, "deploy", "scenarios")
HOST_STALL_US = 20000  # a stall the loop cannot ride through: the other scenarios' watchdog


def load(path):
    with open(path) as f:
        return json.load(f)


def run(cmd, log, timeout_s):
    with open(log, "w") as out:
        return subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, timeout=timeout_s).returncode


class Checks:
    def __init__(self, bin_dir, out):
        self.bin, self.out = os.path.abspath(bin_dir), os.path.abspath(out)  # the CAN guest needs whole paths
        self.hilnet = os.path.join(bin_dir, "hilnet")

    def dir(self, name):
        d = os.path.join(self.out, name)
        os.makedirs(d, exist_ok=True)
        return d

    def hilnet_run(self, name, scenario, *sets, timeout_s=600):
        d = self.dir(name)
        cmd = [self.hilnet, "run", os.path.join(SCENARIOS, scenario), "--out", os.path.join(d, "run"), "--outputs", "summary"]
        for s in sets:
            cmd += ["--set", s]
        code = run(cmd, os.path.join(d, "run.log"), timeout_s)
        path = os.path.join(d, "run", "summary.json")
        return code, (load(path) if os.path.exists(path) else None)

    @staticmethod
    def loop_held(s, miss_cap=0.05):
        """'' when a real-time run held: no trip, no contact, misses under the cap; else why not."""
        if s is None:
            return "no summary.json"
        why = []
        if s["watchdog_trips"] > 0:
            why.append(f"watchdog tripped at {s['watchdog_trip_s']} s ({s['stalls']['trips_by_cause']})")
        if s["contact"]:
            why.append(f"contact from {s.get('first_contact_s')} s")
        if s["deadline_miss_rate"] > miss_cap:
            why.append(f"misses {100 * s['deadline_miss_rate']:.2f} % > {100 * miss_cap:.0f} %")
        return "; ".join(why)

    @staticmethod
    def host_proof(run_dir, at_ns, before_s=0.5):
        """The detector's proof that the host took a loop's CPU for 20 ms or more in the before_s before at_ns."""
        path = os.path.join(run_dir, "stalls.json")
        if at_ns is None or not os.path.exists(path):
            return ""
        for e in load(path)["episodes"]:
            if e["cause"] == "host" and e["canary_gap_us"] >= HOST_STALL_US and at_ns - before_s * 1e9 <= e["at_monotonic_ns"] <= at_ns:
                return f"a canary on CPU {e['canary_cpu']} kept off it for {e['canary_gap_us'] / 1000:.1f} ms, " \
                       f"{(at_ns - e['at_monotonic_ns']) / 1e6:.0f} ms before"
        return ""

    def verdict_of_run(self, name, s, extra=""):
        why = self.loop_held(s)
        if extra:
            why = "; ".join(w for w in (why, extra) if w)
        if not why:
            return "pass", f"misses {100 * s['deadline_miss_rate']:.2f} %, p99 {s['latency_us']['p99']:.0f} us"
        if s is not None:
            at = s.get("first_contact_monotonic_ns")
            trip_proof = s["stalls"]["trips_by_cause"].get("host", 0) > 0 and s["stalls"]["trips_by_cause"].get("product", 0) == 0
            proof = self.host_proof(os.path.join(self.out, name, "run"), at) if at is not None else ""
            if proof or (trip_proof and not s["contact"]):
                return "host", why + ": " + (proof or "the trip was the host's (stalls.trips_by_cause)")
        return "fail", why

    # The checks, in the order they run.
    def soak(self):
        d = self.dir("soak")
        code = run(["bash", os.path.join(ROOT, "tests", "bench", "soak.sh"), self.bin, d], os.path.join(d, "soak.log"), 1200)
        path = os.path.join(d, "run", "summary.json")
        if not os.path.exists(path):
            return "fail", f"soak.sh exited {code} without a summary"
        s = load(path)
        why = []
        swaps = s["swaps"]
        if swaps["missed"] > 0:
            why.append(f"{swaps['missed']} of {swaps['scheduled']} swaps missed")
        if s["handovers"]["spurious"] > 0:
            why.append(f"{s['handovers']['spurious']} spurious hand-overs")
        if s["stalls"]["trips_by_cause"].get("product", 0) > 0:
            why.append("a watchdog trip of the product's")
        if s["contact"]:
            proof = self.host_proof(os.path.join(d, "run"), s.get("first_contact_monotonic_ns"))
            if proof and not why:
                return "host", f"contact from {s['first_contact_s']} s: {proof}"
            why.append(f"contact from {s['first_contact_s']} s" + (f" ({proof})" if proof else ", no host stall before it"))
        if why:
            return "fail", "; ".join(why)
        return "pass", f"{swaps['honoured']} of {swaps['scheduled']} swaps honoured, misses {100 * s['deadline_miss_rate']:.1f} %"

    def observer_study(self):
        d = self.dir("observer_study")
        code = run([sys.executable, os.path.join(ROOT, "tests", "bench", "observer_study.py"), self.bin, SCENARIOS, d],
                   os.path.join(d, "study.log"), 1200)
        with open(os.path.join(d, "study.log")) as f:
            last = [line.strip() for line in f if line.startswith("observer study:")][-6:]
        return ("pass" if code == 0 else "fail"), " | ".join(last[-5:-1]) if code == 0 else " | ".join(last)

    def failover_kills(self):
        code, s = self.hilnet_run("failover_kills", "bearing_failover_kills.yaml", timeout_s=900)
        if s is None:
            return "fail", f"exited {code} without a summary"
        m = s["metrics"]
        why = []
        if m["kills_without_takeover"] > 0:
            why.append(f"{m['kills_without_takeover']} kills without a takeover")
        if m["contacts"] > 0:
            why.append(f"{m['contacts']} contacts")
        detail = f"{s['kills']} kills, takeover at most {m['takeover_samples_max']} samples, " \
                 f"{m['runs_lost_to_host_stalls_before_the_kill']} runs lost to host stalls before the kill"
        return ("fail", "; ".join(why) + "; " + detail) if why else ("pass", detail)

    def scale(self):
        d = self.dir("scale")
        code = run([self.hilnet, "scale", os.path.join(SCENARIOS, "bearing_scale.yaml"), "--max-loops", "3", "--out", d],
                   os.path.join(d, "scale.log"), 900)
        path = os.path.join(d, "scale.json")
        if not os.path.exists(path):
            return "fail", f"hilnet scale exited {code} without scale.json"
        j = load(path)
        one = next((r for r in j["rows"] if r["loops"] == 1), None)
        if one is None or one["broken"]:
            return "fail", f"one loop alone broke: {one}"
        breaks = f"the set breaks at {j['breaks_at_loops']} loops" if j["breaks_at_loops"] else "no set of up to 3 loops broke"
        return "pass", f"one loop holds (misses worst {100 * one['miss_rate_worst']:.2f} %); {breaks}"

    def scope_attach(self):
        d = self.dir("scope_attach")
        domain, port = 140 + os.getpid() % 10, 17000 + os.getpid() % 1000
        runner = subprocess.Popen([self.hilnet, "run", os.path.join(SCENARIOS, "bearing_step.yaml"), "--out", os.path.join(d, "run"),
                                   "--outputs", "summary", "--set", "duration_s=8", "--set", f"dds.domain_id={domain}"],
                                  stdout=open(os.path.join(d, "run.log"), "w"), stderr=subprocess.STDOUT)
        scope = None
        state = None
        try:
            time.sleep(3.0)
            scope = subprocess.Popen([self.hilnet, "scope", "bearing", "--domain", str(domain), "--listen", str(port)],
                                     stdout=open(os.path.join(d, "scope.log"), "w"), stderr=subprocess.STDOUT)
            for _ in range(40):
                try:
                    state = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/state", timeout=1).read())
                    if state.get("samples", 0) > 0 and state.get("controllers"):
                        break
                except OSError:
                    pass
                time.sleep(0.25)
        finally:
            if scope is not None:
                scope.terminate()
                scope.wait(timeout=10)
            runner.wait(timeout=120)
        s = load(os.path.join(d, "run", "summary.json")) if os.path.exists(os.path.join(d, "run", "summary.json")) else None
        if not state or state.get("samples", 0) == 0 or not state.get("controllers"):
            return "fail", f"the scope served no samples or controllers: {str(state)[:200]}"
        verdict, why = self.verdict_of_run("scope_attach", s)
        return verdict, f"the scope saw sample {state['samples']} and {len(state['controllers'])} controller(s); " + why

    def budget_run(self):
        code, s = self.hilnet_run("budget_run", "bearing_bode.yaml", "mode=realtime")
        if s is None:
            return "fail", f"the stepped sine exited {code} without a summary"
        d = os.path.join(self.out, "budget_run")
        out = os.path.join(d, "budget.json")
        code = run([self.hilnet, "budget", os.path.join(SCENARIOS, "bearing_bode.yaml"), "--set", "mode=realtime", "--run",
                    os.path.join(d, "run"), "--out", out], os.path.join(d, "budget.log"), 120)
        if code != 0 or not os.path.exists(out):
            return "fail", f"hilnet budget --run exited {code}"
        with open(os.path.join(d, "budget.log")) as f:
            lines = [line.strip() for line in f if line.strip()]
        return "pass", "budget: " + (lines[-1] if lines else "written")

    def security_levels(self):
        results = []
        for level in ("rtps_origin", "origin", "sign", "encrypt"):  # on a secured run's vendor, Cyclone DDS
            code, s = self.hilnet_run(f"security_{level}", "bearing_step.yaml", "security=on", f"security.protection.periodic={level}")
            v, why = self.verdict_of_run(f"security_{level}", s)
            results.append((level, v, why))
        worst = "fail" if any(v == "fail" for _, v, _ in results) else "host" if any(v == "host" for _, v, _ in results) else "pass"
        return worst, "; ".join(f"{level}: {v}, {why}" for level, v, why in results)

    def forge(self, name, vendor, periodic, attack):
        """One secured real-time run with the forger beside it for 1.5 s: what the plant applied."""
        d = self.dir(name)
        run_dir = os.path.join(d, "run")
        cmd = [self.hilnet, "run", os.path.join(SCENARIOS, "bearing_step.yaml"), "--out", run_dir,  # samples.csv marks the forged
               "--set", "duration_s=5", "--set", "watchdog.timeout_s=1", "--set", "security=on", "--set", f"transport={vendor}",
               "--set", f"security.protection.periodic={periodic}"]
        with open(os.path.join(d, "run.log"), "w") as log:
            runner = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
            try:
                for _ in range(600):
                    if os.path.exists(os.path.join(run_dir, "plant_started.json")):
                        break
                    time.sleep(0.05)
                time.sleep(0.5)
                run([os.path.join(self.bin, "hilnet_rtps_forger"), "--attack", attack, "--duration", "1.5", "--out",
                     os.path.join(d, "forger.json")], os.path.join(d, "forger.log"), 60)
            finally:
                runner.wait(timeout=120)
        s = load(os.path.join(run_dir, "summary.json"))
        forger = load(os.path.join(d, "forger.json"))
        with open(os.path.join(run_dir, "samples.csv")) as f:
            header = f.readline().strip().split(",")
            col = header.index("controller_signal_3")
            forged = sum(1 for line in f if line.split(",")[col] == "666")
        return {"vendor": vendor, "periodic": periodic, "attack": attack, "learnt": forger.get("learnt", False),
                "forged_sent": forger.get("forged_sent", 0), "forged_applied": forged,
                "applied_as_controller_1": s["applied_commands_by_controller"].get("1", 0), "samples": s["samples"],
                "watchdog_trips": s["watchdog_trips"], "contact": s["contact"]}

    def forgery(self):
        rows = []
        for vendor in ("cyclonedds", "fastdds"):
            for periodic in ("none", "origin", "rtps_origin"):
                for attack in ("steer", "poison"):
                    rows.append(self.forge(f"forgery/{vendor}_{periodic}_{attack}", vendor, periodic, attack))
                    r = rows[-1]
                    print(f"long checks: forgery: {vendor} {periodic} {attack}: {r['forged_applied']} forged applied, "
                          f"{r['applied_as_controller_1']} of {r['samples']} applied as controller 1, trips {r['watchdog_trips']}, contact {r['contact']}", flush=True)
        # Secured runs across vendors (security.try_across_vendors): does the loop close either way round?
        across = []
        for plant, controller in (("cyclonedds", "fastdds"), ("fastdds", "cyclonedds")):
            for i in range(3):
                code, s = self.hilnet_run(f"forgery/across_{plant}_plant_{i}", "bearing_step.yaml", "security=on",
                                          "security.try_across_vendors=true", f"transport={plant}",
                                          f"controller_client.transport={controller}")
                across.append({"plant": plant, "controller": controller, "closed": s is not None and s["watchdog_trips"] == 0
                               and not s["contact"] and s["applied_commands_by_controller"].get("1", 0) > 0})
        d = self.dir("forgery")
        with open(os.path.join(d, "forgery.csv"), "w") as f:
            keys = list(rows[0])
            f.write(",".join(keys) + "\n")
            for r in rows:
                f.write(",".join(str(r[k]) for k in keys) + "\n")
        with open(os.path.join(d, "forgery.json"), "w") as f:
            json.dump({"attacks": rows, "across_vendors": across}, f, indent=1)
        of = {(r["vendor"], r["periodic"], r["attack"]): r for r in rows}
        why = [f"the forger learnt nothing against {k}" for k, r in of.items() if not r["learnt"]]
        default_steer, default_poison = of[("cyclonedds", "rtps_origin", "steer")], of[("cyclonedds", "rtps_origin", "poison")]
        if default_steer["forged_applied"] > 0 or default_steer["contact"]:
            why.append(f"the secured default applied {default_steer['forged_applied']} forged commands")
        if default_poison["watchdog_trips"] > 0:
            why.append("the secured default's loop was stopped by a poisoned sequence number")
        if of[("cyclonedds", "none", "steer")]["forged_applied"] < 1000:
            why.append("the counterpart (access control only) applied fewer than 1000 forged commands: the attack did not work")
        closed = {f"{plant} plant": sum(x["closed"] for x in across if x["plant"] == plant) for plant in ("cyclonedds", "fastdds")}
        table = ", ".join(f"{v[:4]}/{p}/{a}: {of[(v, p, a)]['forged_applied']}" for v, p, a in of)
        detail = f"forged applied: {table}; across vendors closed (of 3): {closed}"
        return ("fail", "; ".join(why) + "; " + detail) if why else ("pass", detail)

    def can_fd(self):
        if not os.path.exists("/dev/kvm") and subprocess.run(["which", "qemu-system-x86_64"], capture_output=True).returncode != 0:
            return "skipped", "no qemu here"
        d = self.dir("can_fd")
        env = dict(os.environ, HILNET_BIN_DIR=self.bin)
        with open(os.path.join(d, "can_vm.log"), "w") as log:
            code = subprocess.run(["bash", os.path.join(ROOT, "deploy", "can_vm", "can_vm.sh"), os.path.join(SCENARIOS, "bearing_can_realtime.yaml"),
                                   "--set", "can.fd=true", "--out", d], stdout=log, stderr=subprocess.STDOUT, env=env, timeout=900).returncode
        path = os.path.join(d, "run", "summary.json")
        if not os.path.exists(path):
            return "fail", f"can_vm.sh exited {code} without a summary"
        s = load(path)
        why = self.loop_held(s, miss_cap=0.10)  # the guest's two-node bound (can_vm_test.cc)
        return ("fail", why) if why else ("pass", f"misses {100 * s['deadline_miss_rate']:.2f} %, p50 {s['latency_us']['p50']:.0f} us")

    def live_control(self):
        code, s = self.hilnet_run("live_control", "bearing_live_control.yaml", "duration_s=20")
        return self.verdict_of_run("live_control", s)

    def rogue(self):
        code, s = self.hilnet_run("rogue", "bearing_rogue.yaml")
        extra = "" if s is None or s["rogue_commands_applied"] == 0 else f"{s['rogue_commands_applied']} rogue commands applied"
        return self.verdict_of_run("rogue", s, extra)


ORDER = ["soak", "observer_study", "failover_kills", "scale", "scope_attach", "budget_run", "security_levels", "forgery", "can_fd",
         "live_control", "rogue"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin_dir")
    ap.add_argument("out")
    ap.add_argument("--only", nargs="*", choices=ORDER)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    checks = Checks(a.bin_dir, a.out)
    results = {}
    names = a.only or ORDER
    for i, name in enumerate(names):
        print(f"long checks: {i + 1}/{len(names)} {name} ...", flush=True)
        started = time.monotonic()
        try:
            verdict, why = getattr(checks, name)()
        except Exception as e:  # a check that broke is a failed check, named
            verdict, why = "fail", f"{type(e).__name__}: {e}"
        results[name] = {"verdict": verdict, "why": why, "wall_s": round(time.monotonic() - started, 1)}
        print(f"long checks: {name}: {verdict.upper()}: {why}", flush=True)
        with open(os.path.join(a.out, "long_checks.json"), "w") as f:
            json.dump(results, f, indent=1)
    print("\nlong checks:")
    for name, r in results.items():
        print(f"  {name:16s} {r['verdict']:8s} {r['wall_s']:7.0f} s  {r['why']}")
    failed = [n for n, r in results.items() if r["verdict"] == "fail"]
    print(f"long checks: {len(results) - len(failed)} of {len(results)} not failed"
          + (f"; failed: {', '.join(failed)}" if failed else "") + f"; {a.out}/long_checks.json")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
