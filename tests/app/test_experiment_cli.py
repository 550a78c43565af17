"""`hlrobot experiment` on one cell of the industrial mount (the mount presets hold lists)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.sim

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.timeout(300)
def test_experiment_runs_a_cell_and_reports_its_motion_digest(tmp_path):
    from conftest import free_port_sim_config

    out = tmp_path / "exp.json"
    r = subprocess.run(
        [sys.executable, "-m", "hlrobot", "experiment", "--config", str(free_port_sim_config(tmp_path)), "--tasks", "T1", "--mounts", "industrial", "--obstacles", "none", "--json", str(out)],
        cwd=REPO, capture_output=True, text=True, timeout=290,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    rep = json.loads(out.read_text())
    (cell,) = rep["cells"]
    assert (cell["task"], cell["mount"], cell["scene"], cell["status"]) == ("T1", "industrial", "none", "completed")
    assert len(cell["motion_digest"]) == 64 and cell["metrics"]["ee_position_error_mean_m"] < 0.05
    assert "1/1 cells completed" in r.stdout
