"""MotionRecorder: what happened during one motion, in arrays preallocated when it starts.

Per cycle it keeps the robot time, the measured joint positions, the references, the command
torque and the compute time: a few row copies. The measured EE pose and elbow position are
computed from the recorded positions with hlrobot's model when :meth:`arrays` is asked for
(after the motion), not in the cycle. :meth:`Motion.metrics` turns that into
:class:`~hlrobot.runtime.run_metrics.RunMetrics`.
"""

from __future__ import annotations

import hashlib

import numpy as np

from hlrobot.control.reference import Reference
from hlrobot.driver.state import RobotState
from hlrobot.model.arm_model import ArmModel


class MotionRecorder:
    def __init__(self, model: ArmModel, capacity: int, ee_frame: str = "flange", elbow_frame: str = "elbow") -> None:
        if capacity < 2:
            raise ValueError(f"recorder capacity must be >= 2 cycles (got {capacity})")
        self.model = model
        self.ee_fid = model.frame_id(ee_frame)
        self.elbow_fid = model.frame_id(elbow_frame)
        n = int(capacity)
        self.capacity = n
        self.t_s = np.zeros(n)
        self.q_rad = np.zeros((n, model.nq))
        self.p_ee_ref = np.zeros((n, 3))
        self.R_ee_ref = np.zeros((n, 3, 3))
        self.v_ee_ref = np.zeros((n, 6))
        self.p_elbow_ref = np.zeros((n, 3))
        self.has_elbow_ref = np.zeros(n, dtype=bool)
        self.compute_ns = np.zeros(n, dtype=np.int64)
        self.tau_cmd = np.zeros((n, model.nq))
        self.n = 0
        self.dropped = 0

    def record(self, state: RobotState, reference: Reference, compute_ns: int, tau_cmd: np.ndarray) -> None:
        """Store one cycle (dropped, and counted, beyond the capacity)."""
        i = self.n
        if i >= self.capacity:
            self.dropped += 1
            return
        self.t_s[i] = state.t_s
        self.q_rad[i] = state.q_rad
        self.p_ee_ref[i] = reference.p_ee_m
        self.R_ee_ref[i] = reference.R_ee
        self.v_ee_ref[i] = reference.v_ee
        self.p_elbow_ref[i] = reference.p_elbow_m
        self.has_elbow_ref[i] = reference.has_elbow
        self.compute_ns[i] = compute_ns
        self.tau_cmd[i] = tau_cmd
        self.n = i + 1

    def digest(self) -> str:
        """SHA-256 of what the robot did (robot times, measured positions, commanded torques):
        two runs of a deterministic setup (the emulator in lockstep) give the same digest."""
        n = self.n
        h = hashlib.sha256()
        for a in (self.t_s[:n], self.q_rad[:n], self.tau_cmd[:n]):
            h.update(np.ascontiguousarray(a).tobytes())
        return h.hexdigest()

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded samples (copies trimmed to the cycles recorded), with the measured EE pose
        and elbow position computed here from the recorded joint positions."""
        n = self.n
        m = self.model
        p_ee, R_ee, p_elbow = np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3))
        for i in range(n):
            m.compute_frames(self.q_rad[i])
            T = m.pose(self.ee_fid)
            p_ee[i], R_ee[i] = T[:3, 3], T[:3, :3]
            p_elbow[i] = m.pose(self.elbow_fid)[:3, 3]
        out = {k: getattr(self, k)[:n].copy() for k in (
            "t_s", "q_rad", "p_ee_ref", "R_ee_ref", "v_ee_ref", "p_elbow_ref", "has_elbow_ref", "compute_ns", "tau_cmd")}
        out.update(p_ee=p_ee, R_ee=R_ee, p_elbow=p_elbow)
        return out
