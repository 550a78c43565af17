"""A page in headless Chromium, screenshotted on demand over the DevTools protocol.

`chromium --screenshot` takes one picture once its *virtual* time budget is spent, and virtual
time does not wait for WebSocket messages: on a busy machine the picture could show the scene
half replayed (seen once in CI: the robot mid-motion, no executed path yet). Here the page
stays open and the test takes pictures in real time until the scene shows what it must, or
its deadline passes.
"""

from __future__ import annotations

import base64
import json
import subprocess
import time
import urllib.request
from pathlib import Path

from websockets.sync.client import connect

_DIRECT = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # never through an HTTP(S)_PROXY


class BrowserPage:
    """``with BrowserPage(chromium, url, profile_dir) as page: png = page.screenshot()``"""

    def __init__(self, browser: str, url: str, profile_dir: Path, size: tuple[int, int] = (1000, 700), start_timeout_s: float = 60.0) -> None:
        self.proc = subprocess.Popen(
            [browser, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             f"--window-size={size[0]},{size[1]}", "--remote-debugging-port=0", f"--user-data-dir={profile_dir}",
             "--no-first-run", "--no-default-browser-check", "--no-proxy-server", url],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        try:
            port = self._port(profile_dir / "DevToolsActivePort", start_timeout_s)
            # loopback only: no proxy from the environment, for the browser or for us
            self.ws = connect(self._page_socket(port, start_timeout_s), max_size=64 * 2**20, open_timeout=start_timeout_s, proxy=None)
            self._id = 0
            # the viewport itself (a window's size includes the browser's own bars)
            self.call("Emulation.setDeviceMetricsOverride", {"width": size[0], "height": size[1], "deviceScaleFactor": 1, "mobile": False})
        except BaseException:
            self.proc.kill()
            self.proc.wait()
            raise

    def _port(self, active_port: Path, timeout_s: float) -> int:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"chromium exited with {self.proc.returncode} before it opened its DevTools port")
            lines = active_port.read_text().splitlines() if active_port.exists() else []
            if lines and lines[0].strip().isdigit():
                return int(lines[0])
            time.sleep(0.1)
        raise TimeoutError(f"chromium did not write {active_port} within {timeout_s} s")

    @staticmethod
    def _page_socket(port: int, timeout_s: float) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with _DIRECT.open(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                pages = [t for t in json.load(r) if t.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
            time.sleep(0.1)
        raise TimeoutError(f"chromium opened no page within {timeout_s} s")

    def call(self, method: str, params: dict | None = None, timeout_s: float = 60.0) -> dict:
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params or {}}))
        deadline = time.monotonic() + timeout_s
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg["result"]

    def screenshot(self, path: Path) -> Path:
        path.write_bytes(base64.b64decode(self.call("Page.captureScreenshot", {"format": "png"})["data"]))
        return path

    def close(self) -> None:
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

    def __enter__(self) -> "BrowserPage":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
