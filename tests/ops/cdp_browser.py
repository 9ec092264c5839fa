"""Headless Chromium (Debian's `chromium`) driven over the DevTools protocol, for tests of web pages:
open a page, evaluate JavaScript in it, take a screenshot. Bounded: every wait has a deadline."""
import base64
import json
import os
import re
import select
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request

import websocket  # python3-websocket


class Browser:
    def __init__(self, width=1400, height=1000):
        binary = shutil.which("chromium") or shutil.which("chromium-browser")
        if not binary:
            raise SystemExit("no chromium on PATH (apt-get install chromium; ./run does)")
        self.profile = tempfile.mkdtemp(prefix="hrr-chromium-")
        # A session of its own: close() ends chromium and every helper process it started.
        self.process = subprocess.Popen(
            [binary, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run", "--hide-scrollbars",
             f"--window-size={width},{height}", "--remote-debugging-port=0", "--remote-allow-origins=*",
             f"--user-data-dir={self.profile}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
        self.ws = None
        try:
            port = self._devtools_port(deadline=time.monotonic() + 60)
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                pages = [t for t in json.load(r) if t["type"] == "page"]
            self.ws = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=30, suppress_origin=True)
        except BaseException:
            self.close()
            raise
        self.next_id = 0

    def _devtools_port(self, deadline):
        """The port from chromium's "DevTools listening on ws://…" line; its stderr is read no further
        (the rest goes nowhere: the pipe is closed, and chromium's later lines are dropped)."""
        pending = b""
        fd = self.process.stderr.fileno()
        while time.monotonic() < deadline:
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                break
            chunk = os.read(fd, 4096)
            if not chunk:
                raise SystemExit("chromium exited before it listened")
            pending += chunk
            match = re.search(rb"DevTools listening on ws://[^:]+:(\d+)/", pending)
            if match:
                self.process.stderr.close()
                return int(match.group(1))
        raise SystemExit("chromium did not say where DevTools listens within 60 s")

    def call(self, method, timeout=30, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:  # events may come before the reply: bounded all the same
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise SystemExit(f"DevTools {method}: {reply['error']}")
                return reply["result"]
        raise SystemExit(f"DevTools {method}: no reply within {timeout} s")

    def open(self, url):
        self.call("Page.enable")
        self.call("Page.navigate", url=url)

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            raise SystemExit(f"in the page: {expression}: {result['exceptionDetails'].get('text')}")
        return result["result"].get("value")

    def wait_for(self, expression, timeout, what):
        """Until the expression is truthy in the page; its last value when it never was."""
        deadline = time.monotonic() + timeout
        value = None
        while time.monotonic() < deadline:
            try:
                value = self.evaluate(expression)
            except SystemExit:
                value = None
            if value:
                return value
            time.sleep(0.2)
        raise SystemExit(f"the page: {what} (within {timeout} s; last {value!r})")

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png")["data"]
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        return path

    def close(self):
        if self.ws is not None:
            try:
                self.ws.close()
            except Exception:
                pass
            self.ws = None
        if self.process.poll() is None:
            try:
                os.killpg(self.process.pid, signal.SIGTERM)
                self.process.wait(timeout=10)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)  # helpers that outlived it
        except ProcessLookupError:
            pass
        if self.process.poll() is None:
            self.process.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)
