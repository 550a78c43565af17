"""Losing the emulator (kill -9) in the middle of `hlrobot run`: one line names what was lost and
when, the motion's abort reason is printed, the exit status is non-zero, no traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.sim
REPO = Path(__file__).resolve().parents[2]


def _config(tmp_path: Path) -> Path:
    from conftest import free_port_sim_config

    return free_port_sim_config(tmp_path)


def _children(pid: int, needle: str) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            stat = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
            cmd = Path(f"/proc/{d}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if int(stat[1]) == pid and needle in cmd:
            out.append(int(d))
    return out


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the emulator process through /proc (Linux)")
def test_kill_9_of_the_emulator_during_a_motion_ends_with_one_line(tmp_path):
    cfg = _config(tmp_path)
    p = subprocess.Popen([sys.executable, "-m", "hlrobot", "run", "--config", str(cfg), "--with-sim", "--test-motion", "--timing", "realtime"],
                         cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = p.stdout.readline()  # printed once the approach is planned and the motion is about to start
        assert "test motion" in line, line + p.stderr.read()
        time.sleep(0.5)
        sims = _children(p.pid, "sim_server")
        assert sims, "the emulator process was not found"
        os.kill(sims[0], signal.SIGKILL)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 1, (out, err)
    assert "Traceback" not in err, err
    assert "lost the emulator" in err and "SIGKILL" in err and "robot time" in err
    # what ended the run is said too: the motion's abort, or (killed while the approach was still
    # being computed on a loaded host, no motion running yet) the loop giving up on the silent robot
    assert "motion aborted" in err or "motion" in out or "lost the robot: no valid measurement" in err
