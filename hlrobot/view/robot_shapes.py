"""The robot as the view draws it: the collision capsules of its description (the same shapes the
clearance checks use), placed in the world frame by forward kinematics of the measured joints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hlrobot.geometry.so3 import quat_wxyz_from_matrix
from hlrobot.model.arm_model import ArmModel


@dataclass(frozen=True)
class LinkCapsuleShape:
    """A capsule of ``link``: segment ``a_m`` -> ``b_m`` in the link frame [m], ``radius_m``."""

    link: str
    a_m: np.ndarray
    b_m: np.ndarray
    radius_m: float

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(self.b_m - self.a_m))


def _z_to(axis: np.ndarray) -> np.ndarray:
    """A rotation taking +z onto the unit vector ``axis``."""
    z = np.array([0.0, 0.0, 1.0])
    v, c = np.cross(z, axis), float(axis @ z)
    s = float(np.linalg.norm(v))
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + K + K @ K * ((1.0 - c) / s**2)


class RobotShapes:
    """Capsules of every link of ``model``'s description, and their world poses at a posture."""

    def __init__(self, model: ArmModel) -> None:
        d = model.description
        links = [d.base] + [j.link for j in d.joints]
        self.model = model
        self.capsules = tuple(
            LinkCapsuleShape(link.name, np.array(c.from_m, dtype=float), np.array(c.to_m, dtype=float), float(c.radius_m))
            for link in links for c in link.collision
        )
        if not self.capsules:
            raise ValueError(f"robot description {d.name!r} has no collision capsules to draw")
        # each capsule's pose in its link frame: centred on the segment, local z along it
        self._T_link_capsule = []
        for c in self.capsules:
            T = np.eye(4)
            length = c.length_m
            T[:3, :3] = _z_to((c.b_m - c.a_m) / length) if length > 1e-9 else np.eye(3)
            T[:3, 3] = 0.5 * (c.a_m + c.b_m)
            self._T_link_capsule.append(T)

    def poses(self, q_rad: np.ndarray) -> list[np.ndarray]:
        """``T_world_capsule`` (4x4) of each capsule at ``q_rad``: centre, local z along the segment."""
        m = self.model
        m.compute_frames(np.asarray(q_rad, dtype=float))
        return [m.pose(c.link) @ T for c, T in zip(self.capsules, self._T_link_capsule)]

    def placements(self, q_rad: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(position [m], orientation quaternion wxyz) of each capsule at ``q_rad``, world frame."""
        return [(T[:3, 3].copy(), quat_wxyz_from_matrix(T[:3, :3])) for T in self.poses(q_rad)]
