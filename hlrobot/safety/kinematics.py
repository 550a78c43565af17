"""FlangeKinematics: world-frame pose and twist of one frame, for the Cartesian checks and the bus.

It keeps its own Pinocchio data, so the safety layer never reads or disturbs what the
controller computed this cycle (a controller bug must not blind the check that catches it).
One :meth:`update` per cycle (about 8 us), computed only when something needs it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hlrobot.model.arm_model import ArmModel

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class FlangeKinematics:
    """After :meth:`update`: ``T_world_frame`` (a fresh 4x4, C order), ``p_m``, ``R`` (its views), ``J`` / ``J_v`` (Pinocchio's
    fresh Jacobian), ``v_m_s`` = J_v qd; ``w_rad_s`` = J_w qd is computed when first read."""

    def __init__(self, model: ArmModel, frame: str = "flange") -> None:
        self.frame = frame
        self._model = model.pin_model
        self._data = model.pin_model.createData()
        self._fid = model.frame_id(frame)
        self.nq = model.nq
        self.T_world_frame = np.eye(4)
        self.p_m = self.T_world_frame[:3, 3]  # world-frame position of the frame [m]
        self.R = self.T_world_frame[:3, :3]  # world-frame orientation
        self.J = np.zeros((6, model.nq))  # world-aligned Jacobian [v; w]
        self.J_v = self.J[:3]  # linear part [m/rad] (a view)
        self.v_m_s = np.zeros(3)  # J_v qd [m/s]
        self._qd = np.zeros(model.nq)
        self._w: np.ndarray | None = None

    def update(self, q_rad: np.ndarray, qd_rad_s: np.ndarray) -> None:
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, q_rad)  # includes forward kinematics
        # updateFramePlacement returns the placement (reading oMf again costs ~1.7 us); one
        # homogeneous matrix gives p and R; the Jacobian Pinocchio returns is used as it is
        T = np.ascontiguousarray(pin.updateFramePlacement(m, d, self._fid).homogeneous)  # C order for the screen (a no-op)
        self.T_world_frame, self.p_m, self.R = T, T[:3, 3], T[:3, :3]
        J = pin.getFrameJacobian(m, d, self._fid, _LWA)
        self.J, self.J_v = J, J[:3]
        np.dot(self.J_v, qd_rad_s, out=self.v_m_s)
        self._qd[:] = qd_rad_s
        self._w = None

    @property
    def w_rad_s(self) -> np.ndarray:
        """J_w qd [rad/s] (the bus reads it; the checks do not)."""
        if self._w is None:
            self._w = self.J[3:] @ self._qd
        return self._w
