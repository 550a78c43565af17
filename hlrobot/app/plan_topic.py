"""What the ``plan`` topic carries about a motion about to run: its sampled references and the
obstacles around it (world frame), so a monitor (``hlrobot view``, Foxglove) can draw both."""

from __future__ import annotations

import dataclasses
from typing import Any, Sequence

import numpy as np

from hlrobot.config.tasks import ObstacleConfig

#: reference samples per second on the topic (a 2 s motion: 101 samples, ~5 kB of JSON)
PLAN_SAMPLE_RATE_HZ = 50.0


def plan_samples(trajectory: Any, rate_hz: float = PLAN_SAMPLE_RATE_HZ) -> dict:
    """``t_s`` [s], ``p_ee_m`` [m] and ``p_elbow_m`` [m] (None without an elbow task) of a
    TaskTrajectory at about ``rate_hz``, the last sample always included."""
    t = np.asarray(trajectory.t_s)
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    step = max(1, int(round(1.0 / (rate_hz * dt))))
    idx = np.unique(np.append(np.arange(0, t.size, step), t.size - 1))
    elbow = trajectory.p_elbow_m
    return {"t_s": t[idx], "p_ee_m": np.asarray(trajectory.p_ee_m)[idx], "p_elbow_m": None if elbow is None else np.asarray(elbow)[idx]}


def obstacle_payload(o: ObstacleConfig) -> dict:
    """One obstacle as the topic carries it: kind, name, center_m, rpy_rad and its dimensions."""
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(o).items() if v is not None}


def publish_plan(telemetry: Any, name: str, summary: dict, trajectory: Any, obstacles_world: Sequence[ObstacleConfig]) -> None:
    """The plan of a motion about to run, on ``telemetry``'s ``plan`` topic (BusTelemetry.publish_plan)."""
    telemetry.publish_plan(name, summary, plan_samples(trajectory), [obstacle_payload(o) for o in obstacles_world])
