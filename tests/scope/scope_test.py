"""The live scope end to end, as a user meets it: a real-time bearing run with
--scope, its /api/state read twice a second apart, the page opened in
headless Chromium until its plot shows data that advances, a real click on
the button that activates the sliding controller, and the hand-over found in
the run's summary.json. A screenshot of the page is kept.

    scope_test.py BIN_DIR SCENARIOS_DIR OUT_DIR

Chromium is driven over its DevTools protocol on a pipe
(--remote-debugging-pipe: it reads fd 3 and writes fd 4, JSON messages ended by
a NUL byte); the click is a mouse press and release at the button's place.
Chromium starts before the run (its start takes both cores for a second or
two) and runs niced, as a browser on the loop's own 2-core machine should. Prints one line per step;
exits 1 naming the step that failed.
"""
import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

bin_dir, scenarios, out = sys.argv[1:4]
os.makedirs(out, exist_ok=True)
PORT = 18000 + os.getpid() % 1000
URL = f"http://127.0.0.1:{PORT}/"
BUTTON = "activate:sliding:standby"
DEADLINE = time.monotonic() + 120.0


def say(line):
    print(f"scope_test: {line}", flush=True)


def fail(why):
    say(f"FAILED: {why}")
    sys.exit(1)

def high(fd):
    """The same pipe end at a number above 10, so that dup2 onto 3 and 4 cannot clobber it."""
    moved = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
    os.close(fd)
    return moved


to_browser_r, to_browser_w = (high(fd) for fd in os.pipe())
from_browser_r, from_browser_w = (high(fd) for fd in os.pipe())
profile = tempfile.mkdtemp(prefix="hilnet_chromium_")


def wire_child():
    os.dup2(to_browser_r, 3)
    os.dup2(from_browser_w, 4)


browser = subprocess.Popen(
    ["nice", "-n", "19", "chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-extensions",
     "--disable-background-networking", "--remote-debugging-pipe", f"--user-data-dir={profile}",
     "--window-size=1200,1150", "about:blank"],
    preexec_fn=wire_child, pass_fds=(3, 4), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
os.close(to_browser_r)
os.close(from_browser_w)
pending = b""
next_id = 0


def send(method, params=None, session=None):
    """One command; returns its result (events in between are skipped)."""
    global next_id, pending
    next_id += 1
    message = {"id": next_id, "method": method, "params": params or {}}
    if session:
        message["sessionId"] = session
    os.write(to_browser_w, json.dumps(message).encode() + b"\0")
    while True:
        while b"\0" in pending:
            raw, pending = pending.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == next_id:
                if "error" in reply:
                    fail(f"{method}: {reply['error']}")
                return reply.get("result", {})
        left = DEADLINE - time.monotonic()
        if left <= 0:
            fail(f"no answer to {method} in time")
        ready, _, _ = select.select([from_browser_r], [], [], left)
        if ready:
            chunk = os.read(from_browser_r, 1 << 20)
            if not chunk:
                fail("chromium closed its pipe")
            pending += chunk


def evaluate(session, expression):
    result = send("Runtime.evaluate", {"expression": expression, "returnByValue": True}, session)
    return result.get("result", {}).get("value")



run = None
try:
    target = send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    send("Page.enable", session=session)
    time.sleep(2.0)  # let the browser settle before the loop starts
    run_log = open(f"{out}/run.log", "w")
    run = subprocess.Popen([f"{bin_dir}/hilnet", "run", f"{scenarios}/bearing_scope.yaml", "--set", "duration_s=16",
                            "--scope", str(PORT), "--outputs", "summary", "--out", f"{out}/run"],
                           stdout=run_log, stderr=subprocess.STDOUT)

    def state():
        with urllib.request.urlopen(URL + "api/state", timeout=2) as r:
            return json.load(r)

    first = None
    while time.monotonic() < DEADLINE and first is None:
        try:
            s = state()
            first = s if s["samples"] > 0 else None
        except OSError:
            pass
        if run.poll() is not None:
            fail(f"the run ended before its scope answered (see {out}/run.log)")
        time.sleep(0.2)
    if first is None:
        fail("/api/state never reported samples")
    time.sleep(1.0)
    second = state()
    names = sorted(c["name"] for c in second["controllers"])
    say(f"/api/state 1 s apart: samples {first['samples']} -> {second['samples']}, controllers {names}, "
        f"latency p50 {second['latency_us']['p50']:.1f} us, miss rate {second['deadline_miss_rate']:.4f}")
    if second["samples"] <= first["samples"]:
        fail("samples did not advance between two snapshots")
    if names != ["leadlag", "sliding"]:
        fail(f"controllers {names}, expected the scenario's leadlag and sliding")

    send("Page.navigate", {"url": URL}, session)
    say(f"opened {URL} in headless Chromium")
    seen = None
    while time.monotonic() < DEADLINE:
        scope = evaluate(session, "JSON.stringify(window.hilnetScope || null)")
        scope = json.loads(scope) if scope else None
        if scope and scope["events"] >= 3 and scope["points"] > 10:
            if seen is None:
                seen = scope
            elif scope["lastT"] >= seen["lastT"] + 0.5:
                say(f"plot advancing: t {seen['lastT']:.3f} -> {scope['lastT']:.3f} s, {scope['points']} points shown")
                break
        time.sleep(0.5 if seen is None else 1.0)
    else:
        fail("the page's plot never showed data that advances")

    selector = f'button[data-action="{BUTTON}"]'
    rect = None
    while time.monotonic() < DEADLINE and rect is None:
        rect = evaluate(session, f"""(() => {{ const b = document.querySelector('{selector}');
            if (!b || b.disabled) return null; b.scrollIntoView({{block: 'center'}});
            const r = b.getBoundingClientRect(); return {{x: r.x + r.width / 2, y: r.y + r.height / 2}}; }})()""")
        if rect is None:
            time.sleep(0.3)
    if rect is None:
        fail(f"no enabled button {selector} on the page")
    for kind in ("mousePressed", "mouseReleased"):
        send("Input.dispatchMouseEvent", {"type": kind, "x": rect["x"], "y": rect["y"], "button": "left",
                                          "clickCount": 1}, session)
    say(f"clicked {selector} at ({rect['x']:.0f}, {rect['y']:.0f})")
    answer = ""
    while time.monotonic() < DEADLINE and ": " not in answer:
        answer = evaluate(session, "document.getElementById('actions').textContent") or ""
        time.sleep(0.3)
    say(f"the page says: {answer.strip()}")
    time.sleep(1.5)  # the hand-over on the plot
    png = send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True}, session)["data"]
    with open(f"{out}/scope.png", "wb") as f:
        f.write(base64.b64decode(png))
    say(f"screenshot {out}/scope.png")
    if not answer.strip().endswith(": ok"):
        fail("the request was not answered ok")
finally:
    try:
        os.write(to_browser_w, json.dumps({"id": 999999, "method": "Browser.close"}).encode() + b"\0")
        browser.wait(timeout=10)
    except Exception:
        browser.kill()
        browser.wait()
    shutil.rmtree(profile, ignore_errors=True)
    if run is not None:
        try:
            run.wait(timeout=90)
        except subprocess.TimeoutExpired:
            run.kill()
            run.wait()
            fail("the run did not end")

with open(f"{out}/run/summary.json") as f:
    summary = json.load(f)
requests = [r for r in summary["control_requests"] if r["controller"] == "sliding" and r["action"] == "activate"]
if not requests or requests[0]["result"] != "ok":
    fail(f"summary.json has no answered activate of sliding: {summary['control_requests']}")
at_s = requests[0]["at_seq"] / summary["sample_rate_hz"]
handovers = [t for t in summary["takeovers"] if t["to_id"] == 2]
if not handovers:
    fail(f"summary.json has no hand-over to sliding (id 2): {summary['takeovers'][:5]}")
say(f"summary.json: activate sliding at sample {requests[0]['at_seq']} ({at_s:.3f} s), result ok; "
    f"hand-over 1 -> 2 at {handovers[0]['t_s']:.3f} s after {handovers[0]['samples']} samples; "
    f"{len(summary['takeovers'])} takeover(s) in all; loop latency p50 {summary['latency_us']['p50']:.1f} us, "
    f"miss rate {summary['deadline_miss_rate']:.4f}")
