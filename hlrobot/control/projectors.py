"""Null-space projectors for torque-level redundancy resolution and the operational-space inertia.

For a task Jacobian J (m x n) and joint inertia M (n x n):

- dynamically consistent: N = I - J^T (J#)^T with J# = M^-1 J^T Lambda, Lambda = (J M^-1 J^T)^-1.
  A torque N tau0 produces no task acceleration: J M^-1 N tau0 = 0. N^2 = N, but N is not
  symmetric.
- static: N = I - J^T (J^+)^T with J^+ = J^T (J J^T)^-1 (Moore-Penrose). Symmetric and
  idempotent, N J^T = 0; it removes torques that are task forces, but the remaining torque still
  accelerates the task through the inertia coupling unless M is a multiple of I.

The paper (Eq. 8-9) writes P1 = I - J1^T J1, which is a projector only when J1 has orthonormal
rows (J1 J1^T = I); the two projectors above are the general forms.

Near singular configurations J M^-1 J^T loses rank: its eigenvalues are floored at
``damping``^2 before inverting, so outputs stay finite and exact elsewhere.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lapack

_dsyevd = lapack.dsyevd


def damped_inverse_spd(A: np.ndarray, damping: float = 1e-6) -> np.ndarray:
    """Inverse of a symmetric positive semi-definite matrix with eigenvalues floored at damping^2.

    Exact where A is well conditioned (so null-space projections stay exact), bounded by
    1/damping^2 where A loses rank.
    """
    return inverse_and_inverse_sqrt_spd(A, damping)[0]


def inverse_and_inverse_sqrt_spd(A: np.ndarray, damping: float = 1e-6, with_sqrt: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """(A^-1, A^-1/2) from one eigendecomposition, eigenvalues floored at damping^2
    (``with_sqrt`` False: ``(A^-1, None)``).

    For A = J M^-1 J^T this is the operational-space inertia Lambda and its square root, which
    the damping design needs: one eigh per cycle serves both.
    """
    w, V, info = _dsyevd(A)  # LAPACK directly: a third of numpy.linalg.eigh's overhead at 6x6
    if info != 0:
        raise np.linalg.LinAlgError(f"symmetric eigendecomposition failed (LAPACK dsyevd info={info})")
    floor = damping * damping
    inv_sqrt = [1.0 / math.sqrt(x if x > floor else floor) for x in w.tolist()]  # six floats: cheaper than 3 ufuncs
    V_scaled = V * inv_sqrt  # V W^-1/2
    return V_scaled @ V_scaled.T, (V_scaled @ V.T if with_sqrt else None)


def operational_space_inertia(J: np.ndarray, M_inv: np.ndarray, damping: float = 1e-6) -> np.ndarray:
    """Lambda = (J M^-1 J^T)^-1, damped near singularities."""
    return damped_inverse_spd(J @ M_inv @ J.T, damping)


def dynamically_consistent_inverse(J: np.ndarray, M_inv: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """J# = M^-1 J^T Lambda (n x m)."""
    return M_inv @ J.T @ Lambda


def dynamic_nullspace_projector(J: np.ndarray, M_inv: np.ndarray, damping: float = 1e-6) -> np.ndarray:
    """N = I - J^T (J#)^T, the dynamically consistent torque projector."""
    Lambda = operational_space_inertia(J, M_inv, damping)
    J_sharp = dynamically_consistent_inverse(J, M_inv, Lambda)
    return np.eye(J.shape[1]) - J.T @ J_sharp.T


def static_nullspace_projector(J: np.ndarray, damping: float = 1e-6) -> np.ndarray:
    """N = I - J^T (J^+)^T with the (damped) Moore-Penrose pseudo-inverse.

    Computed as I - J^T (J J^T + damping^2 I)^-1 J through the SVD of J, which keeps N exactly
    symmetric and idempotent up to rounding even when J is badly conditioned.
    """
    _, sv, Vt = np.linalg.svd(J, full_matrices=False)
    w = sv * sv / (sv * sv + damping * damping)
    return np.eye(J.shape[1]) - (Vt.T * w) @ Vt
