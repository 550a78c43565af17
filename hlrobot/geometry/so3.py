"""Rotations: roll-pitch-yaw, the exponential and logarithm maps of SO(3).

The log map gives the proper rotation error used by the controllers: for R_err = R_ref R^T,
``log_so3(R_err)`` is the rotation vector (axis * angle, |angle| <= pi) that takes R to R_ref,
expressed in the world frame.
"""

from __future__ import annotations

import math

import numpy as np

_EPS = 1e-12


def rpy_to_matrix(rpy_rad) -> np.ndarray:
    """Fixed-axis roll (x), pitch (y), yaw (z), as in URDF: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy_rad
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2])."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:  # gimbal lock: put everything in yaw
        return np.array([0.0, pitch, math.atan2(-R[0, 1], R[1, 1])])
    return np.array([math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])])


def hat(w) -> np.ndarray:
    """Skew-symmetric matrix with hat(w) @ v == cross(w, v)."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def exp_so3(w) -> np.ndarray:
    """Rotation matrix of the rotation vector ``w`` (Rodrigues: I + a K + b K^2, K = hat(w)).

    Plain floats with K^2 = w w^T - |w|^2 I written out: ~3 us, against ~15 us for hat() and
    two 3x3 products in numpy (it runs every control cycle in the reference player).
    """
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    t2 = x * x + y * y + z * z
    theta = math.sqrt(t2)
    if theta < 1e-8:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / t2
    bxy, bxz, byz = b * x * y, b * x * z, b * y * z
    return np.array(
        [
            [1.0 - b * (y * y + z * z), bxy - a * z, bxz + a * y],
            [bxy + a * z, 1.0 - b * (x * x + z * z), byz - a * x],
            [bxz - a * y, byz + a * x, 1.0 - b * (x * x + y * y)],
        ]
    )


def log_so3(R: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Rotation vector of ``R`` (axis * angle, angle in [0, pi]); exact near 0 and near pi."""
    if out is None:
        out = np.empty(3)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()  # one conversion, not nine numpy scalar reads
    cos_t = 0.5 * (r00 + r11 + r22 - 1.0)
    cos_t = min(1.0, max(-1.0, cos_t))
    theta = math.acos(cos_t)
    vx, vy, vz = r21 - r12, r02 - r20, r10 - r01
    if theta < 1e-6:
        # R ~ I + hat(w): first-order, with the cubic correction
        k = 0.5 + theta * theta / 12.0
    elif math.pi - theta < 1e-4:
        # near pi the antisymmetric part vanishes: take the axis from the symmetric part
        R = np.asarray(R, dtype=float)
        B = 0.5 * (R + R.T) - np.eye(3) * cos_t
        i = int(np.argmax(np.diag(B)))
        # B = (1 - cos t) a a^T, so column i is (1 - cos t) a_i a
        axis = B[:, i] / math.sqrt(max(B[i, i] * (1.0 - cos_t), _EPS))
        # fix the sign with the (small) antisymmetric part
        if axis @ np.array([vx, vy, vz]) < 0.0:
            axis = -axis
        out[:] = axis * theta
        return out
    else:
        k = theta / (2.0 * math.sin(theta))
    out[0], out[1], out[2] = k * vx, k * vy, k * vz
    return out


def log_so3_batch(R: np.ndarray) -> np.ndarray:
    """:func:`log_so3` of each of N rotations (N, 3, 3) -> (N, 3), vectorized (the same branches:
    first order near 0, the symmetric part near pi)."""
    R = np.asarray(R, dtype=float)
    cos_t = np.clip(0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    theta = np.arccos(cos_t)
    v = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    small, near_pi = theta < 1e-6, np.pi - theta < 1e-4
    k = np.where(small, 0.5 + theta * theta / 12.0, theta / (2.0 * np.sin(np.where(small | near_pi, 1.0, theta))))
    out = k[:, None] * v
    for i in np.flatnonzero(near_pi):  # rare: the scalar form
        out[i] = log_so3(R[i])
    return out


def left_jacobian_inverse_so3(w) -> np.ndarray:
    """J_l^{-1}(w): maps the world angular velocity to d/dt of the rotation vector w."""
    theta = math.sqrt(float(w @ w))
    K = hat(w)
    if theta < 1e-6:
        return np.eye(3) - 0.5 * K + K @ K / 12.0
    c = (1.0 / theta**2) * (1.0 - (theta * math.sin(theta)) / (2.0 * (1.0 - math.cos(theta))))
    return np.eye(3) - 0.5 * K + c * K @ K


def right_jacobian_inverse_so3(w) -> np.ndarray:
    """J_r^{-1}(w) = J_l^{-1}(-w): d log(exp(w) exp(d)) / d d at d = 0 (a perturbation on the right)."""
    return left_jacobian_inverse_so3(-np.asarray(w, dtype=float))


def quat_wxyz_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (Shepperd's method)."""
    t = R[0, 0] + R[1, 1] + R[2, 2]
    if t > 0.0:
        s = math.sqrt(t + 1.0) * 2.0
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2.0
        q = np.array([(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s])
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2.0
        q = np.array([(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s])
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2.0
        q = np.array([(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s])
    q /= np.linalg.norm(q)
    return q if q[0] >= 0.0 else -q
