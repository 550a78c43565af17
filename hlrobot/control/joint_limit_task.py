"""A joint-limit task for the redundancy: a repulsive joint torque inside a zone near each limit.

For joint i with distance d to its nearer limit (d = q - q_min or q_max - q), inside the zone
d < rho the task pushes away from that limit and damps motion towards it:

    tau_i = +-( k (rho - d) + a D max(0, -+qd_i) ),   a = (rho - d) / rho   (sign: away from the limit)

and zero outside the zone (continuous at d = rho). It is a potential field (Khatib 1986) on
V = k/2 (rho - d)^2 plus a one-sided damper. In Eq. 9 it joins the elbow torque before the
projection into the EE null space, so it never disturbs the EE task. On a 7-joint arm with a
6-D EE task the null space has one dimension (the self-motion): a third task strictly below the
elbow task would have no freedom left, so the limit task shares the self-motion with the elbow
task and wins only near a limit, where its spring grows (Sentis-Khatib put joint limits above
postures for the same reason).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointLimitGains:
    zone_rad: float = 0.35  # rho [rad]: where the task starts to act
    stiffness_nm_rad: float = 60.0  # k [Nm/rad]
    damping_nms_rad: float = 5.0  # D [Nms/rad]

    def check(self) -> None:
        if not (np.isfinite(self.zone_rad) and 0.0 < self.zone_rad <= 1.0):
            raise ValueError(f"joint limit zone_rad must be in (0, 1] [rad], got {self.zone_rad}")
        for name in ("stiffness_nm_rad", "damping_nms_rad"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0.0 <= v <= 1000.0):
                raise ValueError(f"joint limit {name} must be in [0, 1000], got {v}")


class JointLimitTask:
    """The task's torque for joint limits ``q_min_rad``, ``q_max_rad`` (preallocated, no allocation per call)."""

    def __init__(self, q_min_rad: np.ndarray, q_max_rad: np.ndarray, gains: JointLimitGains) -> None:
        gains.check()
        self.q_min = np.asarray(q_min_rad, dtype=float).copy()
        self.q_max = np.asarray(q_max_rad, dtype=float).copy()
        if self.q_min.shape != self.q_max.shape or not (self.q_max - self.q_min > 2.0 * gains.zone_rad).all():
            raise ValueError(f"joint limit zone {gains.zone_rad} rad: each joint's range must exceed twice the zone")
        self.gains = gains
        self._lo = np.zeros_like(self.q_min)
        self._hi = np.zeros_like(self.q_min)
        self._tmp = np.zeros_like(self.q_min)

    def torque(self, q: np.ndarray, qd: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write the task's torque [Nm] at (q [rad], qd [rad/s]) into ``out`` and return it."""
        g, lo, hi, tmp = self.gains, self._lo, self._hi, self._tmp
        rho, k, D = g.zone_rad, g.stiffness_nm_rad, g.damping_nms_rad
        # penetration into the zone at each limit, >= 0
        np.subtract(q, self.q_min, out=lo)
        np.subtract(rho, lo, out=lo)
        np.maximum(lo, 0.0, out=lo)
        np.subtract(self.q_max, q, out=hi)
        np.subtract(rho, hi, out=hi)
        np.maximum(hi, 0.0, out=hi)
        np.subtract(lo, hi, out=out)
        out *= k  # spring: + near q_min, - near q_max
        # damping towards the limit, scaled by how deep in the zone
        np.minimum(qd, 0.0, out=tmp)
        tmp *= lo
        out -= (D / rho) * tmp
        np.maximum(qd, 0.0, out=tmp)
        tmp *= hi
        out -= (D / rho) * tmp
        return out
