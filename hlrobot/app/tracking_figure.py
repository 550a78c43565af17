"""Reference vs executed end-effector position and velocity, one column per axis (cf. the paper's
Fig. 4): drawn by ``hlrobot plot`` from a recording and by the demo from a finished motion
(``TrackingSeries.from_motion(motion.recorder.arrays())``)."""

from __future__ import annotations

from pathlib import Path


def render_tracking_png(series, out: Path, title: str = "") -> Path:
    """Draw a :class:`~hlrobot.bus.tracking.TrackingSeries` to ``out`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True, constrained_layout=True)
    t = series.t_s
    for k, axis in enumerate("xyz"):
        top, bottom = axes[0, k], axes[1, k]
        # the reference as a broad light band underneath, the executed line thin on top: where they
        # agree (the goal) both stay visible, where they differ the band shows the reference
        for ax, ref, real in ((top, series.p_ref_m[:, k], series.p_m[:, k]), (bottom, series.v_ref_m_s[:, k], series.v_m_s[:, k])):
            ax.plot(t, ref, "-", color="tab:blue", linewidth=5.0, alpha=0.35, solid_capstyle="butt", zorder=1, label="reference")
            ax.plot(t, real, "-", color="tab:red", linewidth=1.2, zorder=2, label="real")
        top.set_title(f"{axis}")
        bottom.set_xlabel("t [s]")
        top.grid(True, alpha=0.3)
        bottom.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel(f"{series.frame} position [m]")
    axes[1, 0].set_ylabel(f"{series.frame} velocity [m/s]")
    axes[0, 0].legend(loc="best")
    e = series.errors()
    fig.suptitle(f"{title}  (position error mean {e['position_error_mean_m'] * 1e3:.1f} mm, max {e['position_error_max_m'] * 1e3:.1f} mm)".strip())
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
