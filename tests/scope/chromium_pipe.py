"""Headless Chromium driven over its DevTools protocol on a pipe
(--remote-debugging-pipe: it reads fd 3 and writes fd 4, JSON messages ended by
a NUL byte), for the scope's test and the benchmark. No websocket, no npm.
The browser runs niced, as a browser on the loop's own 2-core machine should.
"""
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time


def _high(fd):
    """The same pipe end at a number above 10, so that dup2 onto 3 and 4 cannot clobber it."""
    moved = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
    os.close(fd)
    return moved


class Chromium:
    def __init__(self, deadline, window="1200,1150"):
        self.deadline = deadline  # time.monotonic() by which every answer must have come
        to_r, self._to_w = (_high(fd) for fd in os.pipe())
        self._from_r, from_w = (_high(fd) for fd in os.pipe())
        self._profile = tempfile.mkdtemp(prefix="hilnet_chromium_")

        def wire_child():
            os.dup2(to_r, 3)
            os.dup2(from_w, 4)

        self._process = subprocess.Popen(
            ["nice", "-n", "19", "chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-extensions", "--disable-background-networking", "--remote-debugging-pipe",
             f"--user-data-dir={self._profile}", f"--window-size={window}", "about:blank"],
            preexec_fn=wire_child, pass_fds=(3, 4), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_r)
        os.close(from_w)
        self._pending = b""
        self._id = 0
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        self.send("Page.enable", session=self.session)

    def send(self, method, params=None, session=None):
        """One command; returns its result (events in between are skipped). Raises RuntimeError."""
        self._id += 1
        message = {"id": self._id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_w, json.dumps(message).encode() + b"\0")
        while True:
            while b"\0" in self._pending:
                raw, self._pending = self._pending.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return reply.get("result", {})
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise RuntimeError(f"chromium: no answer to {method} in time")
            ready, _, _ = select.select([self._from_r], [], [], left)
            if ready:
                chunk = os.read(self._from_r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed its pipe")
                self._pending += chunk

    def page(self, method, params=None):
        return self.send(method, params, self.session)

    def evaluate(self, expression):
        return self.page("Runtime.evaluate", {"expression": expression, "returnByValue": True}).get("result", {}).get("value")

    def close(self):
        try:
            os.write(self._to_w, json.dumps({"id": 999999, "method": "Browser.close"}).encode() + b"\0")
            self._process.wait(timeout=10)
        except Exception:
            self._process.kill()
            self._process.wait()
        shutil.rmtree(self._profile, ignore_errors=True)
