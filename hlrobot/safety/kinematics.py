"""FlangeKinematics: world-frame pose and twist of one frame, for the Cartesian checks and the bus.

It keeps its own Pinocchio data, so the safety layer never reads or disturbs what the
controller computed this cycle (a controller bug must not blind the check that catches it).
One :meth:`update` per cycle: two Pinocchio calls (joint Jacobians with the forward kinematics,
the frame's placement), read through views of that data fetched once
(:mod:`hlrobot.model.data_views`); the frame's Jacobian and velocity are derived from the joint
Jacobians only when read (the safety screen computes the velocity itself, in C).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hlrobot.model.arm_model import ArmModel
from hlrobot.model.data_views import c_order, follows_compute, frame_columns


class FlangeKinematics:
    """After :meth:`update`: ``p_m``, ``R`` (valid until the next update), and on first read
    ``J`` / ``J_v`` (world-aligned Jacobian [v; w] at the frame's origin), ``v_m_s`` = J_v qd,
    ``w_rad_s`` = J_w qd, ``T_world_frame``. ``JwT`` (the joint Jacobians, one joint per row
    [v_o; w]) and ``ncol`` (the joints that move the frame) are what the screen reads."""

    def __init__(self, model: ArmModel, frame: str = "flange") -> None:
        self.frame = frame
        self._model = model.pin_model
        self._data = model.pin_model.createData()
        self._fid = model.frame_id(frame)
        self.nq = model.nq
        self.ncol = frame_columns(model, self._fid)
        self._qd = np.zeros(model.nq)
        self._J: np.ndarray | None = None
        self._v: np.ndarray | None = None
        self._w: np.ndarray | None = None
        fetched: list[tuple[np.ndarray, ...]] = []

        def fetch() -> tuple[np.ndarray, ...]:
            fetched.append(self._fetch())
            return fetched[-1]

        self.stable = True  # while probing: update() reads no view
        self.stable = follows_compute(fetch, self.update, model.nq)
        self.JwT, self.p_m, self._R_T = fetched[0]

    def _fetch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        placement = self._data.oMf[self._fid]
        return c_order(self._data.J), np.ascontiguousarray(placement.translation), c_order(placement.rotation)

    def update(self, q_rad: np.ndarray, qd_rad_s: np.ndarray) -> None:
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, q_rad)  # includes forward kinematics
        pin.updateFramePlacement(m, d, self._fid)
        if not self.stable:  # a Pinocchio that copies: fetch again
            self.JwT, self.p_m, self._R_T = self._fetch()
        self._qd[:] = qd_rad_s
        self._J = self._v = self._w = None

    @property
    def R(self) -> np.ndarray:
        """World-frame orientation of the frame."""
        return self._R_T.T

    @property
    def T_world_frame(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.R, self.p_m
        return T

    @property
    def J(self) -> np.ndarray:
        """World-aligned 6 x nq Jacobian [v; w] of the frame's origin: v_p = v_o + w x p."""
        if self._J is None:
            n, cols = self.ncol, self.JwT[: self.ncol]
            J = np.zeros((6, self.nq))
            J[:, :n] = cols.T
            J[:3, :n] += np.cross(cols[:, 3:], self.p_m).T
            self._J = J
        return self._J

    @property
    def J_v(self) -> np.ndarray:
        """The linear part of :attr:`J` [m/rad]."""
        return self.J[:3]

    @property
    def v_m_s(self) -> np.ndarray:
        """J_v qd [m/s]."""
        if self._v is None:
            self._v = self.J_v @ self._qd
        return self._v

    @property
    def w_rad_s(self) -> np.ndarray:
        """J_w qd [rad/s] (the bus reads it; the checks do not)."""
        if self._w is None:
            self._w = self.J[3:] @ self._qd
        return self._w
