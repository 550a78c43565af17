"""Figures: obstacles drawn by kind with their true outline, start and end marked, reference visible."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.app.figures import KIND_STYLE, _outline, render_hand_path_png
from hlrobot.config.tasks import ObstacleConfig


def test_a_vertical_cylinder_is_a_circle_from_above_and_a_rectangle_from_the_front():
    cyl = ObstacleConfig(kind="cylinder", name="can", center_m=(0.5, 0.1, -0.4), radius_m=0.15, length_m=0.2)
    top = _outline(cyl, (0, 1))
    r = np.linalg.norm(top - [0.5, 0.1], axis=1)
    assert r.max() == pytest.approx(0.15, rel=1e-9) and r.min() > 0.149  # a circle, not its bounding square
    front = _outline(cyl, (1, 2))
    assert front[:, 0].min() == pytest.approx(-0.05) and front[:, 1].max() == pytest.approx(-0.3)


def test_the_hand_path_figure_labels_obstacles_by_kind_and_marks_start_and_end(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    saved = {}
    monkeypatch.setattr(plt.Figure, "savefig", lambda self, out, **kw: saved.setdefault("fig", self))
    scene = [ObstacleConfig(kind="cylinder", name="can", center_m=(0.5, 0.1, -0.4), radius_m=0.15, length_m=0.2),
             ObstacleConfig(kind="box", name="shelf", center_m=(0.7, -0.2, -0.3), size_m=(0.2, 0.3, 0.4))]
    p = np.c_[np.linspace(0.4, 0.6, 50), np.linspace(-0.3, 0.3, 50), np.full(50, -0.2)]
    render_hand_path_png(np.linspace(0, 1, 50), p, scene, tmp_path / "h.png")
    ax = saved["fig"].axes[0]
    labels = [h.get_label() for h in ax.get_legend().legend_handles]
    assert "cylinder 'can'" in labels and "box 'shelf'" in labels and "start" in labels and "end" in labels
    faces = {pt.get_label(): pt.get_facecolor() for pt in ax.patches}
    assert faces["cylinder 'can'"] != faces["box 'shelf'"]  # told apart by kind
    assert set(KIND_STYLE) == {"sphere", "capsule", "cylinder", "box"}


def test_the_reference_stays_visible_under_the_executed_line(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hlrobot.bus.tracking import TrackingSeries
    from hlrobot.app.tracking_figure import render_tracking_png

    saved = {}
    monkeypatch.setattr(plt.Figure, "savefig", lambda self, out, **kw: saved.setdefault("fig", self))
    t = np.linspace(0, 1, 100)
    p = np.c_[t, t, t]
    render_tracking_png(TrackingSeries(t, p, p.copy(), p, p.copy()), tmp_path / "t.png")  # a perfect track: the lines coincide
    for ax in saved["fig"].axes:
        ref, real = (next(line for line in ax.get_lines() if line.get_label() == name) for name in ("reference", "real"))
        # drawn first and broader: where the two coincide the reference still shows on both sides
        assert ref.get_zorder() < real.get_zorder() and ref.get_linewidth() >= 3 * real.get_linewidth()
