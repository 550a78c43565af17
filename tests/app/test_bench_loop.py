"""`hlrobot bench loop`: realtime runtime + emulator; reports either way (a host may not hold 1 kHz)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.sim

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.timeout(180)
def test_bench_loop_writes_a_report_whether_or_not_the_host_holds_the_rate(tmp_path):
    data = yaml.safe_load((REPO / "configs" / "sim.yaml").read_text())
    for key in ("controller", "tasks"):
        data[key] = str(REPO / "configs" / data[key])
    data["driver"]["fri"]["activate_timeout_s"] = 5.0
    cfg = tmp_path / "sim.yaml"
    cfg.write_text(yaml.safe_dump(data))
    out = tmp_path / "loop.json"
    r = subprocess.run(
        [sys.executable, "-m", "hlrobot", "bench", "loop", "--config", str(cfg), "--duration", "2", "--json", str(out),
         "--plan", "T1", "--plan-window", "1.5"],
        capture_output=True, text=True, cwd=REPO, timeout=170,
    )
    assert r.returncode == 0, r.stderr
    rep = json.loads(out.read_text())
    assert rep["benchmark"] == "loop" and rep["machine"]["cpus"] >= 1
    assert 0.0 <= rep["answer_rate"] <= 1.0 and rep["quality_reached"] in ("UNACCEPTABLE", "BAD", "OK", "PERFECT")
    if rep["reached_cmd"]:
        assert rep["motions"] >= 1 and rep["runtime_timing_us"]["cycles"] > 0
        # each job the loop waited for is timed again alone: the slowdown is what the loop cost it
        jobs = rep["worker_jobs"]
        assert {"standard_motion", "prepare_motion"} <= set(jobs)
        assert all(j["standalone_s"] > 0 and j["in_loop_max_s"] > 0 for j in jobs.values())
        # --plan: holding still, then planning T1 as serve plans a goal, each window measured
        pl = rep["runs"][0]["planning"]
        if rep["runs"][0]["watchdog_trips"] == 0:
            assert pl["task"] == "T1" and pl["plans"] >= 1 and "plan_references" in jobs
            for w in (pl["holding"], pl["planning"]):
                assert w["cycles"] > 0 and 0.0 <= w["answer_rate"] <= 1.0 and w["compute_us_p99"] >= w["compute_us_p50"] > 0
            assert "answered, compute p50/p99" in r.stdout
    else:
        assert "quality" in rep["activation_error"] and rep["motions"] == 0
    assert "answer rate" in r.stdout or "answer_rate" in r.stdout
