"""``hlrobot view`` in a real browser: headless Chromium (Debian's package; .ci/run installs it,
driven over the DevTools protocol: tests/view/browser_page.py)
opens the page while `serve` runs T1 around the paper's obstacles (fig5) on the emulator, and the
screenshot shows the robot, both obstacles, the elbow reference and the executed path, each in
its documented colour (hlrobot.view.scene.COLORS)."""

from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "app"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bus"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from browser_page import BrowserPage  # noqa: E402
from bus_helpers import Collector  # noqa: E402
from serve_helpers import running_serve  # noqa: E402

from hlrobot.bus.codec import encode  # noqa: E402
from hlrobot.view.scene import COLORS  # noqa: E402

pytestmark = [pytest.mark.sim, pytest.mark.bus]
REPO = Path(__file__).resolve().parents[2]
BROWSERS = ("chromium", "chromium-browser", "google-chrome")


def _browser() -> str:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    if os.environ.get("HLROBOT_REQUIRE_BROWSER"):
        pytest.fail(f"HLROBOT_REQUIRE_BROWSER is set but none of {', '.join(BROWSERS)} is on PATH (apt-get install chromium)")
    pytest.skip(f"no headless browser ({', '.join(BROWSERS)}); `apt-get install chromium` runs this test")


class Lines:
    """The lines a subprocess prints, read on a thread (so the test can wait with a timeout)."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.q: queue.SimpleQueue = queue.SimpleQueue()
        self.seen: list[str] = []
        threading.Thread(target=lambda: [self.q.put(line.rstrip("\n")) for line in proc.stdout], daemon=True).start()

    def wait_for(self, text: str, timeout_s: float) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                line = self.q.get(timeout=0.2)
            except queue.Empty:
                continue
            self.seen.append(line)
            if text in line:
                return line
        raise AssertionError(f"no line with {text!r} in {timeout_s} s; printed: {self.seen}")


def _hue_counts(png: Path) -> dict[str, int]:
    """Pixels of each role's colour: its hue within 12 degrees, saturated and not dark."""
    import matplotlib.colors as mcolors
    import matplotlib.image as mpimg

    rgb = mpimg.imread(png)[..., :3]
    hsv = mcolors.rgb_to_hsv(rgb)
    strong = (hsv[..., 1] > 0.3) & (hsv[..., 2] > 0.3)  # lines render lighter than their colour (sat ~0.4)
    out = {}
    for role in ("robot", "cylinder", "box", "executed_ee", "elbow_reference"):
        h = mcolors.rgb_to_hsv(np.array(COLORS[role]) / 255.0)[0]
        d = np.abs(hsv[..., 0] - h)
        out[role] = int((strong & (np.minimum(d, 1.0 - d) < 12.0 / 360.0)).sum())
    return out


def _shows_everything(counts: dict[str, int]) -> bool:
    return bool(counts) and counts["robot"] > 2000 and counts["cylinder"] > 1000 and counts["box"] > 1000 \
        and counts["executed_ee"] > 150 and counts["elbow_reference"] > 30


def test_the_view_shows_robot_references_path_and_obstacles_in_a_browser(tmp_path):
    browser = _browser()
    with running_serve(max_goals=1) as run:
        results = Collector(run.tool, "hlrobot/lwr/goal/result")
        Collector(run.tool, "hlrobot/lwr/heartbeat").wait_for(lambda k, b: True, timeout_s=60.0)
        view = subprocess.Popen(
            [sys.executable, "-m", "hlrobot", "view", "--config", str(REPO / "configs" / "sim.yaml"), "--connect", f"tcp/127.0.0.1:{run.port}",
             "--port", "0", "--rate", "20"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        )
        try:
            lines = Lines(view)
            url = lines.wait_for("hlrobot view: http://", 60.0).split()[2]
            lines.wait_for("drawing the robot", 30.0)
            run.tool.declare_publisher("hlrobot/lwr/cmd/goal").put(encode("goal", {"task": "T1", "obstacles": "fig5"}))
            done = results.wait_for(lambda k, b: "request" in b, timeout_s=240.0)[1]
            assert done["ok"], done
            assert "2 obstacles" in lines.wait_for("plan 'T1'", 10.0)
            # pictures in real time until the page shows every role (a page replays the scene
            # over its WebSocket first; on a busy machine that takes a while), at most 90 s
            shot, counts, pictures = tmp_path / "view.png", {}, 0
            with BrowserPage(browser, url, tmp_path / "chromium-profile") as page:
                deadline = time.monotonic() + 90.0
                while not _shows_everything(counts) and time.monotonic() < deadline:
                    time.sleep(1.0)
                    counts, pictures = _hue_counts(page.screenshot(shot)), pictures + 1
            view.send_signal(signal.SIGINT)
            summary = lines.wait_for("samples drawn", 30.0)
            assert view.wait(30) == 0
        finally:
            if view.poll() is None:
                view.kill()
    assert summary.endswith(", 0 dropped"), summary
    print(f"screenshot {shot} (picture {pictures}): pixels by role {counts}")
    assert counts["robot"] > 2000, counts  # the links (the 'software WebGL' notice's stripe is ~750 px of orange)
    assert counts["cylinder"] > 1000 and counts["box"] > 1000, counts
    assert counts["executed_ee"] > 150 and counts["elbow_reference"] > 30, counts
