"""Pose errors (position and orientation) and their Jacobians, for the controllers and the IK (tested by finite differences).

Pose error e = [p_ref - p; log(R_ref R^T)] in the world frame: the rotation part is the
rotation vector that takes the current orientation to the reference (log map of SO(3)), so
it is zero iff the orientations are equal and its norm is the rotation angle.
"""

from __future__ import annotations

import numpy as np

from hlrobot.geometry.so3 import log_so3, right_jacobian_inverse_so3


def pose_error(p_ref: np.ndarray, R_ref: np.ndarray, p: np.ndarray, R: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """6-vector [p_ref - p; log(R_ref R^T)] (world frame) [m; rad]."""
    if out is None:
        out = np.empty(6)
    np.subtract(p_ref, p, out=out[:3])
    log_so3(R_ref @ R.T, out[3:])
    return out


def rotation_error_angle(R_ref: np.ndarray, R: np.ndarray) -> float:
    """Angle [rad] of the rotation between two orientations (0..pi)."""
    c = 0.5 * (np.trace(R_ref @ R.T) - 1.0)
    return float(np.arccos(min(1.0, max(-1.0, c))))


def pose_error_jacobian(e: np.ndarray, J: np.ndarray) -> np.ndarray:
    """d e / d q for e = pose_error(p_ref, R_ref, p(q), R(q)) with J the world-aligned Jacobian.

    Position: -J_v. Rotation: the current orientation moves as R <- exp(J_w dq) R, so
    R_ref R^T <- exp(e) exp(-J_w dq) and d e = -J_r^{-1}(e_rot) J_w dq (right Jacobian of SO(3)).
    """
    out = np.empty_like(J)
    out[:3] = -J[:3]
    out[3:] = -right_jacobian_inverse_so3(e[3:]) @ J[3:]
    return out
