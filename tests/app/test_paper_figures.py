"""The paper's figures: Fig. 4's series against their definitions, and `hlrobot experiment
--figures` writing Fig. 4 and a Fig. 5-like strip (MuJoCo offscreen) for an executed cell."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hlrobot.app.paper_figures import fig4_series
from hlrobot.geometry.so3 import exp_so3

REPO = Path(__file__).resolve().parents[2]


def test_fig4_orientation_is_relative_to_the_start_and_angular_velocity_is_the_rate():
    t = np.linspace(0.0, 1.0, 1001)
    w = np.array([0.0, 0.3, 0.8])  # constant world-frame angular velocity [rad/s]
    R0 = exp_so3(np.array([0.4, -0.2, 0.1]))
    R = np.array([exp_so3(w * ti) @ R0 for ti in t])
    p = np.stack([t, t**2, np.zeros_like(t)], axis=1)
    arrays = {"t_s": t, "p_ee": p, "p_ee_ref": p, "R_ee": R, "R_ee_ref": R, "v_ee_ref": np.hstack([np.gradient(p, t, axis=0), np.tile(w, (t.size, 1))])}
    s = fig4_series(arrays)
    ref_o, real_o = s["orientation [rad]"]
    np.testing.assert_allclose(real_o[0], 0.0, atol=1e-12)
    # log(R0^T exp(w t) R0) = R0^T w t: the rotation vector grows linearly at the rate seen from the start frame
    np.testing.assert_allclose(real_o[500], R0.T @ w * 0.5, atol=1e-9)
    np.testing.assert_allclose(s["angular velocity [rad/s]"][1][5:-5], np.tile(w, (t.size - 10, 1)), atol=1e-5)
    np.testing.assert_allclose(s["velocity [m/s]"][1][5:-5, 1], 2 * t[5:-5], atol=1e-6)
    with pytest.raises(ValueError, match="at least 3 samples"):
        fig4_series({k: v[:2] for k, v in arrays.items()})


@pytest.mark.sim
@pytest.mark.timeout(300)
def test_experiment_writes_fig4_and_the_snapshot_strip_of_an_executed_cell(tmp_path):
    import matplotlib.colors as mcolors
    import matplotlib.image as mpimg

    from conftest import free_port_sim_config

    out = tmp_path / "figs"
    r = subprocess.run(
        [sys.executable, "-m", "hlrobot", "experiment", "--config", str(free_port_sim_config(tmp_path)), "--tasks", "T1", "--mounts", "anthropomorphic",
         "--obstacles", "fig5", "--figures", str(out)], cwd=REPO, capture_output=True, text=True, timeout=290,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert sorted(p.name for p in out.iterdir()) == ["fig4_T1_fig5.png", "fig5_T1_fig5.png"]
    assert f"figures of T1/fig5: {out / 'fig4_T1_fig5.png'}, {out / 'fig5_T1_fig5.png'}" in r.stdout
    strip = mpimg.imread(out / "fig5_T1_fig5.png")[..., :3]
    hsv = mcolors.rgb_to_hsv(strip)
    orange = (np.abs(hsv[..., 0] - 33 / 360) < 0.04) & (hsv[..., 1] > 0.6) & (hsv[..., 2] > 0.5)
    blue = (np.abs(hsv[..., 0] - 226 / 360) < 0.05) & (hsv[..., 1] > 0.5)
    skin = (np.abs(hsv[..., 0] - 28 / 360) < 0.05) & (hsv[..., 1] > 0.2) & (hsv[..., 1] < 0.5) & (hsv[..., 2] > 0.7)
    assert orange.sum() > 3000 and blue.sum() > 3000 and skin.sum() > 500, (orange.sum(), blue.sum(), skin.sum())  # robot, cylinders, human arm
