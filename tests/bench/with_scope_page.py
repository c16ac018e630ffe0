"""Runs a command that serves a scope (hilnet run ... --scope PORT) with the
scope's page open in headless Chromium for as long as the command runs, and
passes its output and exit code through: the benchmark's "page open" case.

    with_scope_page.py PORT COMMAND...

Chromium starts (niced) before the command, and the page opens as soon as the
scope answers.
"""
import os
import subprocess
import sys
import time
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scope"))
from chromium_pipe import Chromium  # noqa: E402

port, command = sys.argv[1], sys.argv[2:]
url = f"http://127.0.0.1:{port}/"
browser = Chromium(time.monotonic() + 600.0)
time.sleep(2.0)  # its start takes both cores for a moment
run = subprocess.Popen(command)
opened = False
try:
    while run.poll() is None:
        if not opened:
            try:
                urllib.request.urlopen(url + "api/state", timeout=1).read()
                browser.page("Page.navigate", {"url": url})  # watching: no token needed
                opened = True
            except OSError:
                pass
        time.sleep(0.2)
finally:
    if run.poll() is None:
        run.terminate()
    run.wait()
    browser.close()
if not opened:
    print("with_scope_page: the scope never answered; the page was not opened", file=sys.stderr)
    sys.exit(1)
sys.exit(run.returncode)
