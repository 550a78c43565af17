"""Figures of a run: the planned human hand path among the obstacles (top and side views).

Obstacles are drawn by kind (their projection's outline, a colour and hatch per kind, labelled
with kind and name); the path's start and end are marked.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from hlrobot.config.tasks import ObstacleConfig
from hlrobot.geometry.so3 import rpy_to_matrix


def _outline(obs: ObstacleConfig, axes: tuple[int, int]) -> np.ndarray:
    """Closed outline of an obstacle's projection onto two world axes: the hull of its corners
    (box), of its two cap circles (cylinder; a capsule also of its end spheres), a circle (sphere)."""
    R = rpy_to_matrix(obs.rpy_rad)
    c = np.asarray(obs.center_m)
    if obs.kind == "sphere":
        a = np.linspace(0, 2 * np.pi, 60)
        return c[list(axes)] + obs.radius_m * np.c_[np.cos(a), np.sin(a)]
    if obs.kind == "box":
        h = 0.5 * np.asarray(obs.size_m)
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    else:  # cylinder / capsule along local z: circles at the caps (capsule: of its end spheres too)
        a = np.linspace(0.0, 2.0 * np.pi, 72, endpoint=False)
        ring = obs.radius_m * np.c_[np.cos(a), np.sin(a), np.zeros_like(a)]
        half = 0.5 * obs.length_m
        local = np.vstack([ring + [0.0, 0.0, half], ring + [0.0, 0.0, -half]])
        if obs.kind == "capsule":
            sphere = obs.radius_m * np.c_[np.cos(a), np.zeros_like(a), np.sin(a)]
            local = np.vstack([local, sphere + [0, 0, half], sphere + [0, 0, -half], sphere[:, [1, 0, 2]] + [0, 0, half], sphere[:, [1, 0, 2]] + [0, 0, -half]])
    pts = (local @ R.T + c)[:, list(axes)]
    # convex hull of the 8 projected corners (gift wrapping on so few points is fine)
    from scipy.spatial import ConvexHull

    hull = ConvexHull(pts)
    v = pts[hull.vertices]
    return np.vstack([v, v[:1]])


#: (face colour, hatch) per obstacle kind
KIND_STYLE = {"sphere": ("tab:green", "oo"), "capsule": ("tab:purple", "\\\\"), "cylinder": ("tab:blue", "//"), "box": ("tab:orange", "..")}


def render_hand_path_png(
    t_s: np.ndarray, p_hand_m: np.ndarray, obstacles: Sequence[ObstacleConfig], out: Path, *, title: str = "",
    p_free_m: np.ndarray | None = None, p_elbow_m: np.ndarray | None = None,
) -> Path:
    """Top (x-y) and front (y-z) views of the planned hand path in the planning frame."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 5), constrained_layout=True)
    for ax, (i, j), name in ((axes[0], (0, 1), "top view"), (axes[1], (1, 2), "front view")):
        for obs in obstacles:
            o = _outline(obs, (i, j))
            color, hatch = KIND_STYLE.get(obs.kind, ("0.6", ""))
            label = f"{obs.kind} '{obs.name}'" if obs.name and obs.name != obs.kind else obs.kind
            ax.fill(o[:, 0], o[:, 1], facecolor=color, alpha=0.25, edgecolor=color, hatch=hatch, linewidth=1.5, label=label)
        if p_free_m is not None:
            ax.plot(p_free_m[:, i], p_free_m[:, j], ":", color="tab:gray", label="free motion (Eq. 3)")
        if p_elbow_m is not None:
            ax.plot(p_elbow_m[:, i], p_elbow_m[:, j], "-", color="tab:green", alpha=0.6, label="elbow")
        ax.plot(p_hand_m[:, i], p_hand_m[:, j], "-", color="tab:red", label="hand (plan)")
        ax.plot(p_hand_m[0, i], p_hand_m[0, j], "o", color="tab:red", markersize=8, label="start")
        ax.plot(p_hand_m[-1, i], p_hand_m[-1, j], "s", color="black", markerfacecolor="none", markersize=9, markeredgewidth=1.8, label="end")
        ax.plot(0.0, 0.0, "k+", markersize=12, label="shoulder")
        ax.set_xlabel("xyz"[i] + " [m]")
        ax.set_ylabel("xyz"[j] + " [m]")
        ax.set_title(name)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle(title)
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
