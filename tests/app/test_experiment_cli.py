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


@pytest.mark.timeout(300)
def test_a_cell_gives_the_same_motion_whichever_cells_run_with_it(tmp_path):
    """Each cell starts on a fresh simulated arm at its own start posture: T2 run after T1 and
    T2 run alone are the same motion, bit for bit (lockstep)."""
    from conftest import free_port_sim_config

    cfg = str(free_port_sim_config(tmp_path))
    digests = []
    for tasks in ("T1,T2", "T2"):
        out = tmp_path / f"exp_{tasks.replace(',', '_')}.json"
        r = subprocess.run(
            [sys.executable, "-m", "hlrobot", "experiment", "--config", cfg, "--tasks", tasks, "--mounts", "industrial", "--obstacles", "none", "--json", str(out)],
            cwd=REPO, capture_output=True, text=True, timeout=290,
        )
        assert r.returncode == 0, r.stderr[-3000:]
        cells = {c["task"]: c for c in json.loads(out.read_text())["cells"]}
        assert cells["T2"]["status"] == "completed"
        digests.append(cells["T2"]["motion_digest"])
    assert digests[0] == digests[1]


@pytest.mark.timeout(600)
def test_the_readme_s_experiment_table_is_what_the_command_writes(tmp_path):
    """The whole sweep (16 cells, ~50 s) through `--readme` on a copy of the README: the table
    must come out as the README has it (the lockstep emulator makes every cell deterministic);
    only the wall time may differ."""
    from hlrobot.app.experiment import README_BEGIN, README_END

    from conftest import free_port_sim_config

    readme = tmp_path / "README.md"
    original = (REPO / "README.md").read_text()
    readme.write_text(original)
    r = subprocess.run(
        [sys.executable, "-m", "hlrobot", "experiment", "--config", str(free_port_sim_config(tmp_path)), "--readme", str(readme)],
        cwd=REPO, capture_output=True, text=True, timeout=590,
    )
    assert r.returncode == 0, r.stderr[-3000:]

    def table(text: str) -> list[str]:
        rows = text.split(README_BEGIN, 1)[1].split(README_END, 1)[0].strip().splitlines()
        return [row.split("; the sweep took")[0] for row in rows]

    assert table(readme.read_text()) == table(original), "the README's experiment table is stale: run `hlrobot experiment --readme README.md`"
    assert readme.read_text().replace(README_BEGIN, "").count("| T1 | anthropomorphic | none |") == 1


def test_readme_without_the_table_markers_is_refused_before_the_sweep(tmp_path):
    (tmp_path / "R.md").write_text("# no table here\n")
    r = subprocess.run([sys.executable, "-m", "hlrobot", "experiment", "--readme", str(tmp_path / "R.md")], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "no experiment table between the lines" in r.stderr and "Traceback" not in r.stderr
