"""`hlrobot run` against the emulator (started by --with-sim), metrics printed and written as JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.sim

REPO = Path(__file__).resolve().parents[2]


def _config_with_free_ports(tmp_path: Path) -> Path:
    from conftest import free_port_sim_config

    return free_port_sim_config(tmp_path)


def _run_test_motion(cfg: Path, out: Path, hogs: int = 0) -> subprocess.CompletedProcess:
    """``hlrobot run --timing lockstep --test-motion`` with ``hogs`` CPU-bound processes beside it."""
    load = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(hogs)]
    try:
        return subprocess.run(
            [sys.executable, "-m", "hlrobot", "run", "--config", str(cfg), "--with-sim", "--timing", "lockstep", "--test-motion", "--json", str(out)],
            cwd=REPO, capture_output=True, text=True, timeout=600,
        )
    finally:
        for p in load:
            p.kill()
            p.wait(10)


@pytest.fixture(scope="module")
def idle_run(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess, dict]:
    tmp = tmp_path_factory.mktemp("run")
    cfg = _config_with_free_ports(tmp)
    out = tmp / "run.json"
    r = _run_test_motion(cfg, out)
    return cfg, r, (json.loads(out.read_text()) if out.exists() else {})


def test_run_test_motion_on_the_emulator_prints_and_writes_metrics(idle_run):
    _, r, rep = idle_run
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "EE position error mean / max" in r.stdout and "motion completed" in r.stdout
    assert rep["status"] == "completed"
    m = rep["metrics"]
    assert m["ee_position_error_mean_m"] < 5e-3 and m["ee_orientation_error_mean_rad"] < 0.02
    assert rep["simulator"]["returncode"] == 0


def test_lockstep_runs_are_bit_identical_with_two_cpu_bound_processes_beside(idle_run, tmp_path):
    """Lockstep depends on no wall clock: the same motion, to the bit, on a loaded machine."""
    cfg, _, idle = idle_run
    out = tmp_path / "loaded.json"
    r = _run_test_motion(cfg, out, hogs=2)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    loaded = json.loads(out.read_text())
    assert loaded["motion_digest"] == idle["motion_digest"]
    timing = {"compute_us_p50", "compute_us_p99", "compute_us_max"}
    assert {k: v for k, v in loaded["metrics"].items() if k not in timing} == {k: v for k, v in idle["metrics"].items() if k not in timing}


def test_run_without_a_trajectory_source_is_a_usage_error():
    r = subprocess.run([sys.executable, "-m", "hlrobot", "run", "--config", "configs/sim.yaml"], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 2 and "--test-motion" in r.stderr


def test_run_is_on_the_bus_an_estop_aborts_its_motion_and_the_trip_is_printed_once(tmp_path):
    """Step 5 of the README's safety checklist: watch and e-stop `hlrobot run --test-motion`."""
    sys.path.insert(0, str(REPO / "tests" / "bus"))
    from bus_helpers import Collector, tool_session
    from hlrobot.bus.codec import encode
    from hlrobot.config.app import load_app_config

    cfg_path = _config_with_free_ports(tmp_path)
    bus = load_app_config(cfg_path).bus
    p = subprocess.Popen(
        [sys.executable, "-m", "hlrobot", "run", "--config", str(cfg_path), "--with-sim", "--timing", "lockstep", "--test-motion", "--settle", "5"],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    tool = tool_session(bus)
    try:
        line = p.stdout.readline()  # the motion is about to start
        assert "test motion" in line, line + p.stderr.read()
        col = Collector(tool, "hlrobot/lwr/motion")
        Collector(tool, "hlrobot/lwr/state").wait_for(lambda k, b: True, 60.0)  # it publishes: it is on the bus
        tool.put("hlrobot/lwr/cmd/estop", encode("estop", {"source": "test", "reason": "run on the bus"}))
        _, body, _ = col.wait_for(lambda k, b: b.get("status") == "aborted", 60.0)
        assert "estop" in body["reason"]
        out, err = p.communicate(timeout=120)
    finally:
        tool.close()
        if p.poll() is None:
            p.kill()
    assert p.returncode == 1, (out, err)
    assert "Traceback" not in err
    assert err.count("watchdog tripped (estop") == 1, err  # printed once, with what to do
    assert "re-arm needed" in err and "motion aborted: watchdog: estop" in err
