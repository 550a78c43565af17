"""Where the robot base sits in the world: the paper's two mounting presets.

World frame (both presets): origin on the floor, x forward (the direction the virtual
human faces), y to the left, z up.

- ``industrial``: base upright on a table top 0.80 m high, base axes = world axes
  (Fig. 3B of the paper; candle pose points straight up).
- ``anthropomorphic``: mounted like a human right arm on a torso (Fig. 3A): base z axis
  pointing to the right (world -y), base x forward, so the robot shoulder (A2 axis,
  0.3105 m along base z) sits at (0, 0, 1.45) m, a standing adult's shoulder height,
  and the candle pose is the right arm stretched out sideways.
"""

from __future__ import annotations

import math

import numpy as np

from hlrobot.geometry.se3 import transform_from_xyz_rpy

#: preset name -> (xyz_m, rpy_rad) of the base in the world
MOUNT_PRESETS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "industrial": ((0.0, 0.0, 0.80), (0.0, 0.0, 0.0)),
    "anthropomorphic": ((0.0, 0.3105, 1.45), (math.pi / 2.0, 0.0, 0.0)),
}


#: where the virtual human's shoulder sits relative to the robot's shoulder (world frame) [m].
#: industrial: chosen by tools/shoulder_placement.py, the offset at which every mapped path of
#: T.1-T.4, free and around the paper's obstacles, is followed by IK within the joint limits
#: (12 waypoints, from the ready posture and its variants, as execute() checks) with the largest
#: closest approach to a limit (Nelder-Mead, 30 evaluations; 2026-12-16: 8/8 paths reachable,
#: smallest margin 0.266 rad at T.4; at the former (0, 0, 0.20) T.2 missed by 2.6 mm with A4 at
#: its limit). anthropomorphic: on the robot's shoulder (the robot arm is the human arm). The
#: tool's best offset there, (-0.092, 0.058, 0.205), makes T.4's path reachable (on the shoulder
#: it misses by 191 mm, A3 at its limit), but executed, T.4 then needs E1 at 100.1 % of the
#: safety filter's speed limit (80 % of the datasheet) and is stopped by a safety hold, while
#: on the shoulder it is refused before the arm moves: the safer of the two failures is kept.
VIRTUAL_HUMAN_SHOULDER_OFFSETS_M: dict[str, tuple[float, float, float]] = {
    "industrial": (-0.074, 0.032, 0.241),
    "anthropomorphic": (0.0, 0.0, 0.0),
    "custom": (0.0, 0.0, 0.0),
}


#: a comfortable posture per mount (elbow bent, wrist mid-range) [rad]: the emulator's default
#: start and an IK seed that keeps the arm on a branch away from the joint limits
READY_POSTURES_RAD: dict[str, tuple[float, ...]] = {
    "industrial": (0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0),
    "anthropomorphic": (0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0),
}


def mount_transform(preset: str) -> np.ndarray:
    """T_world_base of a preset; unknown names list the valid ones."""
    try:
        xyz, rpy = MOUNT_PRESETS[preset]
    except KeyError:
        raise ValueError(f"unknown mount preset {preset!r}; valid: {', '.join(MOUNT_PRESETS)}") from None
    return transform_from_xyz_rpy(xyz, rpy)
