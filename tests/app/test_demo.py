"""`hlrobot demo` end to end over real UDP (emulator subprocess, lockstep): its JSON meets its targets;
timing auto falls back to lockstep when the host does not keep the robot's pace (before or during the run)."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.sim

REPO = Path(__file__).resolve().parents[2]


def _config_with_a_free_bus_port(tmp_path: Path) -> Path:
    """configs/sim.yaml with the bus on a free port (a user's router may hold 7447); the demo
    itself puts the embedded emulator on free UDP ports."""
    data = yaml.safe_load((REPO / "configs" / "sim.yaml").read_text())
    for key in ("controller", "tasks"):
        data[key] = str(REPO / "configs" / data[key])
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    data.setdefault("bus", {})["listen"] = [f"tcp/127.0.0.1:{port}"]
    p = tmp_path / "sim.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_demo_runs_end_to_end_and_meets_its_targets(tmp_path):
    out = tmp_path / "demo"
    cfg = _config_with_a_free_bus_port(tmp_path)
    r = subprocess.run(
        [sys.executable, "-m", "hlrobot", "demo", "--config", str(cfg), "--timing", "lockstep", "--out", str(out), "--json", str(tmp_path / "demo.json")],
        cwd=REPO, capture_output=True, text=True, timeout=600,
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    result = json.loads((tmp_path / "demo.json").read_text())
    assert result["ok"] and all(t["met"] for t in result["targets"])
    m = result["metrics"]
    assert m["ee_position_error_mean_m"] < 5e-3 and m["ee_orientation_error_mean_rad"] < 0.02
    assert result["plan"]["status"] == "ok" and result["plan"]["min_clearance_m"] >= result["plan"]["clearance_margin_m"]
    assert result["motion_status"] == "completed" and result["watchdog_trips"] == 0
    assert result["simulator"]["returncode"] == 0 and result["simulator"]["state_cycles"]["CMD"] > 3000
    for name in ("tracking", "hand_path"):
        png = Path(result["figures"][name])
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "demo met all targets" in r.stdout and "[3/4] executing" in r.stdout


def test_demo_help_names_the_targets():
    r = subprocess.run([sys.executable, "-m", "hlrobot", "demo", "--help"], cwd=REPO, capture_output=True, text=True)
    text = " ".join(r.stdout.split())
    assert r.returncode == 0 and "Exit code 0 only when every target is met" in text
    assert "default auto: realtime when a 3 s link check" in text


def _demo_in_process(tmp_path, monkeypatch, check, watchdog=None):
    from hlrobot.app import demo as demo_mod

    cfg = _config_with_a_free_bus_port(tmp_path)
    if watchdog:
        data = yaml.safe_load(cfg.read_text())
        data.setdefault("runtime", {}).setdefault("watchdog", {}).update(watchdog)
        cfg.write_text(yaml.safe_dump(data))
    monkeypatch.setattr(demo_mod, "check_link", lambda session, *a: check)
    lines: list[str] = []
    result = demo_mod.run_demo(demo_mod.DemoOptions(config=cfg, out_dir=tmp_path / "out", plots=False, settle_s=0.0), say=lines.append)
    return result, lines


def test_auto_timing_runs_lockstep_when_the_link_check_fails(tmp_path, monkeypatch):
    from hlrobot.app.link_check import LinkCheck

    check = LinkCheck(False, "answered 0.9950 of the measurements, below 0.999", 3.0, 3000, 15, 0.995, 0.999)
    result, _ = _demo_in_process(tmp_path, monkeypatch, check)
    assert result["ok"] and result["simulator_timing"] == "lockstep" and result["realtime_attempts"] == []
    assert result["link_check"]["answer_rate"] == 0.995 and not result["link_check"]["ok"]


def test_auto_timing_reruns_in_lockstep_when_the_host_loses_the_pace_mid_run(tmp_path, monkeypatch):
    # a compute budget no controller meets: realtime trips compute_overrun on its first cycles
    # (lockstep has no deadline to overrun), the way a busy host trips missed_cycles
    from hlrobot.app.link_check import LinkCheck

    check = LinkCheck(True, "answered 1.0000 of the measurements (>= 0.999)", 3.0, 3000, 0, 1.0, 0.999)
    result, lines = _demo_in_process(tmp_path, monkeypatch, check, {"compute_budget_s": 1e-5, "max_consecutive_overruns": 1})
    assert [a["watchdog_trip"] for a in result["realtime_attempts"]] == ["compute_overrun"]
    assert "approach aborted" in result["realtime_attempts"][0]["failure"]
    assert result["simulator_timing"] == "lockstep" and result["motion_status"] == "completed" and result["ok"]
    assert any("running it again in lockstep" in line for line in lines)
