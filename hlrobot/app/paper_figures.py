"""The paper's figures for its sample cases, from executed motions on the emulator.

- Fig. 4: reference vs executed EE position, velocity, orientation and angular velocity
  (:func:`render_fig4_png`), the reference a broad light band under the executed line.
- Fig. 5: a strip of snapshots, the human reference arm next to the robot executing it,
  rendered offscreen with MuJoCo (:mod:`hlrobot.app.snapshot_strip`).

Orientation is drawn as the rotation vector of R(t) relative to the reference's first
orientation, log(R_ref(0)^T R(t)) [rad], in the world frame: it starts at zero and both lines
share it; angular velocities are world-frame [rad/s] (the executed one by differentiating the
recorded orientation).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hlrobot.geometry.so3 import log_so3_batch


def _angular_velocity(t: np.ndarray, R: np.ndarray) -> np.ndarray:
    """World-frame angular velocity [rad/s] of a rotation sequence, by central differences of R R^T."""
    w = np.zeros((len(t), 3))
    dR = np.gradient(R, t, axis=0)
    W = np.einsum("nij,nkj->nik", dR, R)  # dR R^T = hat(w)
    w[:, 0], w[:, 1], w[:, 2] = 0.5 * (W[:, 2, 1] - W[:, 1, 2]), 0.5 * (W[:, 0, 2] - W[:, 2, 0]), 0.5 * (W[:, 1, 0] - W[:, 0, 1])
    return w


def fig4_series(arrays: dict[str, np.ndarray]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(reference, executed) per panel: p [m], v [m/s], orientation [rad], w [rad/s], each (n, 3)."""
    t = np.asarray(arrays["t_s"], dtype=float)
    if t.size < 3:
        raise ValueError(f"Fig. 4 needs a motion of at least 3 samples (got {t.size})")
    R0 = arrays["R_ee_ref"][0]
    rel = lambda R: log_so3_batch(np.einsum("ji,njk->nik", R0, R))  # noqa: E731  log(R0^T R)
    v_ref = np.asarray(arrays["v_ee_ref"], dtype=float)
    return {
        "position [m]": (arrays["p_ee_ref"], arrays["p_ee"]),
        "velocity [m/s]": (v_ref[:, :3], np.gradient(arrays["p_ee"], t, axis=0)),
        "orientation [rad]": (rel(arrays["R_ee_ref"]), rel(arrays["R_ee"])),
        "angular velocity [rad/s]": (v_ref[:, 3:], _angular_velocity(t, arrays["R_ee"])),
    }


def render_fig4_png(arrays: dict[str, np.ndarray], out: Path, title: str) -> Path:
    """Fig. 4's four panels for one executed motion (recorder arrays) to ``out`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = fig4_series(arrays)
    t = np.asarray(arrays["t_s"], dtype=float) - float(arrays["t_s"][0])
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True, constrained_layout=True)
    colors = ("tab:red", "tab:green", "tab:blue")
    for ax, (label, (ref, real)) in zip(axes.ravel(), series.items()):
        for k, axis in enumerate("xyz"):
            # the reference as a broad light band underneath, the executed line thin on top
            ax.plot(t, ref[:, k], "-", color=colors[k], linewidth=6.0, alpha=0.3, solid_capstyle="butt", zorder=1)
            ax.plot(t, real[:, k], "-", color=colors[k], linewidth=1.1, zorder=2, label=f"{axis} executed (band: reference)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(loc="best", fontsize=8)
    e = np.linalg.norm(series["position [m]"][0] - series["position [m]"][1], axis=1)
    fig.suptitle(f"{title}: EE reference (bands) vs executed (lines); position error mean {e.mean() * 1e3:.2f} mm, max {e.max() * 1e3:.2f} mm")
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
