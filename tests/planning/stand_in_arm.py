"""The LWR 4+ standing in for an arm in the planner's tests: its capsules and a sweep across the front (any ArmModel with named frames works)."""

from __future__ import annotations

import numpy as np

from hlrobot.config.tasks import TaskConfig
from hlrobot.planning.avoidance.arm_geometry import LinkCapsule

LINKS = (LinkCapsule("shoulder", "elbow", 0.06), LinkCapsule("elbow", "wrist", 0.05), LinkCapsule("wrist", "flange", 0.04))
Q0 = np.array([-1.0, 0.6, 0.0, -1.2, 0.0, 0.5, 0.0])
QF = np.array([1.0, 0.6, 0.0, -1.2, 0.0, 0.5, 0.0])
TASK = TaskConfig(q0_rad=tuple(Q0), q_fin_rad=tuple(QF), duration_s=2.0)
