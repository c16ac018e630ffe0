"""The live scope end to end, as a user meets it: a real-time bearing run with
--scope, its /api/state read twice a second apart, the page opened in
headless Chromium until its plot shows data that advances, a real click on
the button that activates the sliding controller, and the hand-over found in
the run's summary.json. A screenshot of the page is kept.

    scope_test.py BIN_DIR SCENARIOS_DIR OUT_DIR

Chromium (chromium_pipe.py) starts before the run: its start takes both
cores for a second or two. The click is a mouse press and release at the
button's place. Prints one line per step;
exits 1 naming the step that failed.
"""
import base64
import http.client
import json
import os
import subprocess
import sys
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from chromium_pipe import Chromium  # noqa: E402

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

class Hogs:
    """What any local process can do to the scope without its token, for as
    long as the page is open: 100 connections that never send a request
    (reopened as soon as the server drops them) and 10 live streams (asked
    again after a refusal). Counts what the server did with them."""

    def __init__(self, idle=100, streams=10):
        import socket
        import threading
        self.socket, self.stop = socket, threading.Event()
        self.idle_cut_after_s, self.stream_codes = [], []
        self.threads = [threading.Thread(target=self.idle, daemon=True) for _ in range(idle)]
        self.threads += [threading.Thread(target=self.stream, daemon=True) for _ in range(streams)]
        for t in self.threads:
            t.start()

    def idle(self):
        while not self.stop.is_set():
            try:
                s = self.socket.create_connection(("127.0.0.1", PORT), timeout=30)
                opened = time.monotonic()
                if s.recv(1) == b"":  # the server closed it
                    self.idle_cut_after_s.append(time.monotonic() - opened)
                s.close()
            except OSError:
                time.sleep(0.1)

    def stream(self):
        while not self.stop.is_set():
            try:
                c = http.client.HTTPConnection("127.0.0.1", PORT, timeout=30)
                c.request("GET", "/api/stream")
                r = c.getresponse()
                self.stream_codes.append(r.status)
                while r.status == 200 and not self.stop.is_set() and r.read(256):
                    pass
                c.close()
            except (OSError, http.client.HTTPException):  # the server ended the stream (60 s, or its stop)
                pass
            time.sleep(0.2)

    def end(self):
        self.stop.set()


def chunked_post_answer(token_header):
    """A chunked POST of 8 MiB: the answer, and how much of the body the server
    let us send before it answered."""
    import socket
    s = socket.create_connection(("127.0.0.1", PORT), timeout=10)
    s.sendall((f"POST /api/control HTTP/1.1\r\nHost: 127.0.0.1:{PORT}\r\nContent-Type: application/json\r\n"
               f"{token_header}Transfer-Encoding: chunked\r\n\r\n").encode())
    chunk = b"%x\r\n" % 65536 + b"x" * 65536 + b"\r\n"
    sent = 0
    s.settimeout(0.05)
    answer = b""
    while sent < 8 << 20 and not answer:
        try:
            s.sendall(chunk)
            sent += 65536
        except OSError:
            break
        try:
            answer = s.recv(4096)
        except socket.timeout:
            pass
    s.settimeout(5)
    try:
        answer = answer or s.recv(4096)
    except OSError:
        pass
    s.close()
    return answer.split(b"\r\n", 1)[0].decode(errors="replace"), sent


run = None
browser = None
hogs = None
try:
    browser = Chromium(DEADLINE)
    time.sleep(2.0)  # let the browser settle before the loop starts
    run_log = open(f"{out}/run.log", "w")
    run = subprocess.Popen([f"{bin_dir}/hilnet", "run", f"{scenarios}/bearing_scope.yaml", "--set", "duration_s=20",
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

    # The run prints the scope's address and where its token is, never the
    # token: not in its output, nor in any file of the run but that one.
    with open(f"{out}/run.log") as f:
        printed = [line.split("scope at ", 1)[1].split()[0] for line in f if "scope at " in line]
    if not printed:
        fail("hilnet run did not print the scope's address")
    token_file = f"{out}/run/scope_token"
    with open(token_file) as f:
        token = f.read().strip()
    for private in (f"{out}/run", token_file, f"{out}/run/scope.log", f"{out}/run/plant_server.log"):
        if os.stat(private).st_mode & 0o077:
            fail(f"{private} is open to others: {oct(os.stat(private).st_mode)}")
    leaks = [path for path in [f"{out}/run.log"] + [os.path.join(d, n) for d, _, names in os.walk(f"{out}/run") for n in names]
             if path != token_file and token.encode() in open(path, "rb").read()]
    if leaks:
        fail(f"the token is in {leaks}")
    # The body limits first: a chunked body is refused before it is read,
    # with the token or without; 8 MiB was read whole before.
    for who, header in (("without the token", ""), ("with it", f"X-Hilnet-Token: {token}\r\n")):
        status, sent = chunked_post_answer(header)
        say(f"a chunked POST of 8 MiB {who}: '{status}' after {sent >> 10} KiB sent")
        if not status.startswith("HTTP/1.1 411") or sent >= 8 << 20:
            fail(f"a chunked body {who} was not refused before it was read: '{status}', {sent} bytes taken")
    hogs = Hogs()
    time.sleep(3.0)  # every worker and stream slot the hogs can take, taken
    browser.page("Page.navigate", {"url": printed[0] + "?token=" + token})
    say(f"opened {printed[0]}?token=... in headless Chromium (the token from {token_file}, in no other file)")
    seen = None
    while time.monotonic() < DEADLINE:
        scope = browser.evaluate("JSON.stringify(window.hilnetScope || null)")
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
        rect = browser.evaluate(f"""(() => {{ const b = document.querySelector('{selector}');
            if (!b || b.disabled) return null; b.scrollIntoView({{block: 'center'}});
            const r = b.getBoundingClientRect(); return {{x: r.x + r.width / 2, y: r.y + r.height / 2}}; }})()""")
        if rect is None:
            time.sleep(0.3)
    if rect is None:
        fail(f"no enabled button {selector} on the page")
    for kind in ("mousePressed", "mouseReleased"):
        browser.page("Input.dispatchMouseEvent", {"type": kind, "x": rect["x"], "y": rect["y"], "button": "left",
                                                  "clickCount": 1})
    say(f"clicked {selector} at ({rect['x']:.0f}, {rect['y']:.0f})")
    answer = ""
    while time.monotonic() < DEADLINE and ": " not in answer:
        answer = browser.evaluate("document.getElementById('actions').textContent") or ""
        time.sleep(0.3)
    say(f"the page says: {answer.strip()}")
    time.sleep(1.5)  # the hand-over on the plot
    png = browser.page("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True})["data"]
    with open(f"{out}/scope.png", "wb") as f:
        f.write(base64.b64decode(png))
    say(f"screenshot {out}/scope.png")
    if not answer.strip().endswith(": ok"):
        fail("the request was not answered ok")

    hogs.end()
    time.sleep(3.0)  # the hogs' last connections cut, their threads ended
    cut = sorted(hogs.idle_cut_after_s)
    accepted = hogs.stream_codes.count(200)
    say(f"beside the page: {len(cut)} idle connections cut by the server, after {cut[len(cut) // 2] if cut else 0:.2f} s "
        f"(median), {cut[-1] if cut else 0:.2f} s (longest), from connect; the hogs' streams: {accepted} accepted, "
        f"{hogs.stream_codes.count(503)} refused 503")
    # From its connect, an idle connection waits at most one round of the
    # 64 workers in the kernel's backlog, one in the server's queue of 64,
    # then its own 2 s to send a request: 6 s (httplib's default gave it 5 s
    # of its own, behind an unbounded queue).
    if not cut or cut[len(cut) // 2] > 6.0:
        fail("idle connections without a request were not cut within 6 s of their connect")
    if hogs.stream_codes.count(503) == 0:
        fail("ten untokened streams were all let in")

    # The same request from outside the page: without the token (another
    # local user), and with it but naming the server by a host name (a page
    # of another site, DNS rebinding). The click above is the counterpart:
    # the same request, with the token, from the page, is answered.
    body = json.dumps({"action": "standby", "target": "sliding"})

    def post(headers):
        c = http.client.HTTPConnection("127.0.0.1", PORT, timeout=10)
        c.putrequest("POST", "/api/control", skip_host=True)
        for k, v in headers.items():
            c.putheader(k, v)
        c.putheader("Content-Length", str(len(body)))
        c.endheaders()
        c.send(body.encode())
        return c.getresponse().status

    plain = {"Host": f"127.0.0.1:{PORT}", "Content-Type": "application/json"}
    codes = {"no token": post(plain),
             "rebound host name": post(dict(plain, **{"Host": f"scope.example.com:{PORT}", "X-Hilnet-Token": token})),
             "another site's origin": post(dict(plain, **{"X-Hilnet-Token": token, "Origin": "http://example.com"}))}
    say(f"requests from outside the page: {codes}")
    if any(code != 403 for code in codes.values()):
        fail(f"a request from outside the page was not refused: {codes}")
except RuntimeError as e:
    fail(str(e))
finally:
    if hogs is not None:
        hogs.end()
    if browser is not None:
        browser.close()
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
