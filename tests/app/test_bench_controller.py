"""`hlrobot bench controller`: the controller and the safety filter alone on the standard motion,
back to back and paced (as the process is, and inside the session's process set-up)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_bench_controller_times_each_part_and_tracks_the_motion(tmp_path):
    out = tmp_path / "controller.json"
    r = subprocess.run(
        [sys.executable, "-m", "hlrobot", "bench", "controller", "--motions", "1", "--json", str(out)],
        cwd=REPO, capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    rep = json.loads(out.read_text())
    assert rep["controller"] == "cartesian_elbow" and rep["kernel"] == "compiled"
    for name in ("back_to_back", "paced", "paced_session_setup"):
        p = rep[name]
        assert p["cycles"] > 1000
        for part in ("reference_sample", "controller_update", "safety_filter", "compute_window"):
            assert 0 < p[part]["p50_us"] <= p[part]["p99_us"] <= p[part]["max_us"]
        # the benchmark's arm follows the motion: nothing held, the end within a millimetre
        assert p["safety_holds"] == 0 and p["final_ee_error_m"] < 1e-3
    setup = rep["paced_session_setup"]["process_setup"]
    assert "cpus" in setup  # configs/sim.yaml: the loop's CPU, as a session with its emulator runs
