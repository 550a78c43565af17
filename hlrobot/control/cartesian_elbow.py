"""CartesianElbow: the paper's mapping controller (Eq. 7-9).

    tau = J1^T Lambda1 (a_ref - dJ1 qd) + C(q, qd) qd          feed-forward of the reference (Eq. 7)
        + J1^T (K1 e1 + D1 de1)                                 EE Cartesian impedance (Eq. 7)
        + N1 (J2^T (K2 e2 + D2 de2) - D_null qd + tau_jl)       elbow impedance in the EE null space (Eq. 8-9)

with e1 = [p_ref - p; log(R_ref R^T)] and de1 = v_ref - J1 qd at the EE (world frame), e2, de2
the elbow position error and its rate, and N1 the null-space projector of the EE task:
dynamically consistent by default (N1 = I - J1^T (J1#)^T, J1# = M^-1 J1^T Lambda1), so the
elbow torque produces no EE acceleration; optionally the static one (see
:mod:`hlrobot.control.projectors`; the paper's P1 = I - J1^T J1 is a projector only when J1
has orthonormal rows). Gravity is left to the robot controller (FRI joint impedance with zero
stiffness: the KRC compensates it), so the output is the torque on top of gravity
compensation. ``D_null`` is a small joint damping acting only in the null space, which damps
the self-motion that the elbow spring alone would leave undamped (the paper's D2 = 0).
``tau_jl`` (``joint_limits``, off unless given) is the joint-limit task of
:mod:`hlrobot.control.joint_limit_task`, in the same null space as the elbow task.

Damping: ``fixed`` uses D1 as given; ``ratio`` designs D1 from the operational-space inertia
Lambda1 and K1 for a damping ratio each cycle (:mod:`hlrobot.control.damping_design`).

``kernel``: after one Pinocchio pass for the model terms, ``compiled`` (the default) computes
the law in C and writes the command (``_eq9_kernel.c``: ~3 us instead of ~50 us of numpy calls
per cycle); ``python`` runs the numpy form below, which is the definition the tests hold the
kernel to.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from hlrobot.control.base import ControllerParameterError, TorqueController, gain_vector
from hlrobot.control.damping_design import ratio_damping_weights
from hlrobot.control.joint_limit_task import JointLimitGains, JointLimitTask
from hlrobot.control.projectors import inverse_and_inverse_sqrt_spd, static_nullspace_projector
from hlrobot.control.reference import Reference
from hlrobot.geometry.pose_error import pose_error
from hlrobot.driver.command import COMMAND_ARRAYS, Command, CommandMode
from hlrobot.driver.state import RobotState
from hlrobot.model.arm_model import ArmModel
from hlrobot.model.data_views import ModelViews

try:
    from hlrobot.control import _eq9_kernel
except ImportError as exc:  # pragma: no cover - a broken install
    _eq9_kernel = None
    _EQ9_IMPORT_ERROR = str(exc)
    _FLAG_RATIO = _FLAG_FEEDFORWARD = _FLAG_ELBOW = _FLAG_HAS_ELBOW_REF = _FLAG_STATIC = 0
else:
    _EQ9_IMPORT_ERROR = ""
    _FLAG_RATIO, _FLAG_FEEDFORWARD, _FLAG_ELBOW = _eq9_kernel.RATIO, _eq9_kernel.FEEDFORWARD, _eq9_kernel.ELBOW
    _FLAG_HAS_ELBOW_REF, _FLAG_STATIC = _eq9_kernel.HAS_ELBOW_REF, _eq9_kernel.STATIC_PROJECTOR

_JOINT_IMPEDANCE = CommandMode.JOINT_IMPEDANCE
# the kernel writes the command block as laid out here (CMD_* in _eq9_kernel.c)
if [name for name, _ in COMMAND_ARRAYS][:4] != ["q_rad", "tau_nm", "joint_stiffness", "joint_damping"] or COMMAND_ARRAYS[-1][0] != "ft_base":
    raise ImportError("cartesian_elbow: the Command block's layout changed; update CMD_* in _eq9_kernel.c")


@dataclass(frozen=True)
class CartesianElbowGains:
    ee_stiffness: np.ndarray  # [N/m x3, Nm/rad x3]
    ee_damping: np.ndarray  # [Ns/m x3, Nms/rad x3] (fixed damping)
    elbow_stiffness: np.ndarray  # [N/m x3]
    elbow_damping: np.ndarray  # [Ns/m x3]
    null_damping_nms_rad: float = 0.5


class CartesianElbow(TorqueController):
    name = "cartesian_elbow"

    def __init__(
        self,
        model: ArmModel,
        gains: CartesianElbowGains,
        *,
        ee_frame: str = "flange",
        elbow_frame: str = "elbow",
        projector: Literal["dynamic", "static"] = "dynamic",
        damping: Literal["fixed", "ratio"] = "fixed",
        damping_ratio: float = 1.0,
        feedforward: bool = True,
        elbow_enabled: bool = True,
        singular_damping: float = 1e-3,
        kernel: Literal["compiled", "python"] = "compiled",
        joint_limits: JointLimitGains | None = None,
    ) -> None:
        n = self.name
        self.model = model
        self.K1 = gain_vector(n, "ee_stiffness", gains.ee_stiffness, 6)
        self._K1_sqrt = np.sqrt(self.K1)
        self.D1_fixed = np.diag(gain_vector(n, "ee_damping", gains.ee_damping, 6))
        self.K2 = gain_vector(n, "elbow_stiffness", gains.elbow_stiffness, 3)
        self.D2 = gain_vector(n, "elbow_damping", gains.elbow_damping, 3)
        if not (np.isfinite(gains.null_damping_nms_rad) and gains.null_damping_nms_rad >= 0.0):
            raise ControllerParameterError(n, "null_damping_nms_rad", gains.null_damping_nms_rad, "a finite number >= 0")
        self.D_null = float(gains.null_damping_nms_rad)
        if projector not in ("dynamic", "static"):
            raise ControllerParameterError(n, "projector", projector, "'dynamic' or 'static'")
        if damping not in ("fixed", "ratio"):
            raise ControllerParameterError(n, "damping", damping, "'fixed' or 'ratio'")
        if not (0.0 <= damping_ratio <= 5.0):
            raise ControllerParameterError(n, "damping_ratio", damping_ratio, "0 <= ratio <= 5")
        if kernel not in ("compiled", "python"):
            raise ControllerParameterError(n, "kernel", kernel, "'compiled' (the law in C, the default) or 'python' (its numpy definition)")
        if kernel == "compiled" and _eq9_kernel is None:
            raise ControllerParameterError(n, "kernel", kernel, f"'python': the compiled kernel is not built ({_EQ9_IMPORT_ERROR}; reinstall with pip install -e .)")
        if kernel == "compiled" and model.nq != 7:
            raise ControllerParameterError(n, "kernel", kernel, f"'python' for an arm with {model.nq} joints (the compiled kernel is built for 7)")
        self.ee_fid = model.frame_id(ee_frame)  # raises with the list of valid frames
        self.elbow_fid = model.frame_id(elbow_frame)
        self.projector = projector
        self.damping = damping
        self.damping_ratio = float(damping_ratio)
        self._D1_weights = ratio_damping_weights(self._K1_sqrt, self.damping_ratio)  # D1 = Lambda1^1/2 * W
        self.feedforward = bool(feedforward)
        self.elbow_enabled = bool(elbow_enabled)
        self.singular_damping = float(singular_damping)
        self.kernel = kernel
        # the joint-limit task shares the EE null space with the elbow task (see joint_limit_task)
        self.joint_limit_task = None if joint_limits is None else JointLimitTask(model.limits.q_min_rad, model.limits.q_max_rad, joint_limits)
        self._tau_null = np.zeros(model.nq)
        jl = joint_limits
        self._jl_args = (0.0, 0.0, 0.0) if jl is None else (float(jl.zone_rad), float(jl.stiffness_nm_rad), float(jl.damping_nms_rad))  # zone 0: off
        self._q_min = np.ascontiguousarray(model.limits.q_min_rad, dtype=float)
        self._q_max = np.ascontiguousarray(model.limits.q_max_rad, dtype=float)
        self._flags = (
            (_FLAG_RATIO if damping == "ratio" else 0) | (_FLAG_FEEDFORWARD if self.feedforward else 0)
            | (_FLAG_ELBOW if self.elbow_enabled else 0) | (_FLAG_STATIC if projector == "static" else 0)
        )
        # the kernel's constants in one block (its layout: G_* in _eq9_kernel.c)
        self._gains = np.ascontiguousarray(np.concatenate([
            self.K1, np.diag(self.D1_fixed), np.asarray(self._D1_weights, dtype=float).reshape(-1), self.K2, self.D2, self._q_min, self._q_max,
        ]))
        self._eig = np.zeros(37)  # the kernel's eigen warm start (zeros: start cold)
        self._views = ModelViews(model, self.ee_fid, self.elbow_fid) if kernel == "compiled" else None
        self._kernel_scalars = () if self._views is None else (*self._jl_args, self._views.ncol_ee, self._views.ncol_elbow)
        nq = model.nq
        self._zero3 = np.zeros(3)
        self._p_hold = np.zeros(3)
        self._R_hold = np.eye(3)
        self._zero6 = np.zeros(6)
        self._tau = np.zeros(nq)
        self._T_hold = np.eye(4)
        # last-cycle diagnostics (read by telemetry, not by the loop)
        self.last_ee_error = np.zeros(6)  # e1 [m; rad] (the update computes it in place here)
        self.last_elbow_error = np.zeros(3)

    def reset(self, state: RobotState) -> None:
        self._eig[:] = 0.0
        self._T_hold[:] = self.model.fk(state.q_rad, self.model.pin_model.frames[self.ee_fid].name)
        self._p_hold[:] = self._T_hold[:3, 3]
        self._R_hold[:] = self._T_hold[:3, :3]

    def update(self, state: RobotState, reference: Reference, dt_s: float, command: Command) -> Command:
        if self.kernel == "compiled":
            return self._update_compiled(state, reference, command)
        m = self.model
        q, qd = state.q_rad, state.qd_rad_s
        m.compute(q, qd)  # one Pinocchio pass for every term below
        T = m.pose(self.ee_fid)
        J1 = m.jacobian(self.ee_fid)
        # M^-1 J1^T serves Lambda1 = (J1 M^-1 J1^T)^-1 and the projector (J1# = M^-1 J1^T Lambda1)
        MinvJ1T = m.mass_matrix_inverse() @ J1.T
        # Lambda1's square root comes from the same eigendecomposition
        Lambda1, Lambda1_sqrt = inverse_and_inverse_sqrt_spd(J1 @ MinvJ1T, self.singular_damping, self.damping == "ratio")

        has_cart = reference.has_cartesian
        if has_cart:
            p_ref, R_ref, v_ref = reference.p_ee_m, reference.R_ee, reference.v_ee
        else:  # no Cartesian reference: hold the pose we had at activation
            p_ref, R_ref, v_ref = self._T_hold[:3, 3], self._T_hold[:3, :3], self._zero6
        e1 = pose_error(p_ref, R_ref, T[:3, 3], T[:3, :3], self.last_ee_error)
        de1 = v_ref - J1 @ qd
        D1 = Lambda1_sqrt * self._D1_weights if self.damping == "ratio" else self.D1_fixed

        # The elbow torque x = J2^T (K2 e2 + D2 de2) - D_null qd enters projected: N1 x = x - J1^T
        # Lambda1 (M^-1 J1^T)^T x, so its task-space part joins the feed-forward acceleration and
        # both go through one Lambda1 product: F1 = K1 e1 + D1 de1 + Lambda1 (a_ref - dJ1 qd - (M^-1 J1^T)^T x)
        if self.elbow_enabled:
            x = self._elbow_torque(m, qd, reference)
            if self.joint_limit_task is not None:
                x += self.joint_limit_task.torque(q, qd, self._tau_null)
            if self.projector == "dynamic":
                u = MinvJ1T.T @ x
                np.negative(u, out=u)
            else:  # static: N1 x with the damped Moore-Penrose projector (not folded into Lambda1)
                x = static_nullspace_projector(J1, self.singular_damping) @ x
                u = None
        else:
            x, u = None, None
        if self.feedforward:
            a = (reference.a_ee if has_cart else self._zero6) - m.jacobian_dot(self.ee_fid) @ qd
            u = a if u is None else a + u
        F1 = self.K1 * e1
        F1 += D1 @ de1
        if u is not None:
            F1 += Lambda1 @ u
        tau = self._tau
        np.matmul(J1.T, F1, out=tau)  # every EE term through one J1^T
        if x is not None:
            tau += x
        if self.feedforward:
            tau += m.bias()
            tau -= m.gravity_torque()  # C(q, qd) qd: the robot compensates g
        return self._emit(state, tau, command)

    def _update_compiled(self, state: RobotState, reference: Reference, command: Command) -> Command:
        """The same law, its algebra in one call of the compiled kernel (``_eq9_kernel.c``)."""
        q, qd = state.q_rad, state.qd_rad_s
        self.model.compute(q, qd)
        v = self._views.current()  # Pinocchio's arrays, no per-cycle Python reads of them
        flags = self._flags
        if reference.has_cartesian:
            p_ref, R_ref, v_ref, a_ref = reference.p_ee_m, reference.R_ee, reference.v_ee, reference.a_ee
        else:
            p_ref, R_ref, v_ref, a_ref = self._p_hold, self._R_hold, self._zero6, self._zero6
        if self.elbow_enabled and reference.has_elbow:
            flags |= _FLAG_HAS_ELBOW_REF
            p_el_ref, v_el_ref = reference.p_elbow_m, reference.v_elbow
        else:
            p_el_ref, v_el_ref = self._zero3, self._zero3
        command.mode = _JOINT_IMPEDANCE
        _eq9_kernel.update(  # the frames' Jacobians from the joint ones, then the law; writes the command's block
            command.block, self.last_ee_error, self.last_elbow_error, self._eig,
            v.JwT, v.dJwT, v.MT, v.nle, v.g, q, qd, v.p_ee, v.R_ee_T, v.p_elbow,
            p_ref, R_ref, v_ref, a_ref, p_el_ref, v_el_ref, self._gains,
            self.D_null, self.singular_damping, flags, *self._kernel_scalars,
        )
        return command

    def _elbow_torque(self, m: ArmModel, qd: np.ndarray, reference: Reference) -> np.ndarray:
        """x = J2^T (K2 e2 + D2 de2) - D_null qd: the elbow task's torque before the projection (Eq. 8)."""
        if reference.has_elbow:
            J2 = m.jacobian(self.elbow_fid)[:3]
            e2 = np.subtract(reference.p_elbow_m, m.pose(self.elbow_fid)[:3, 3], out=self.last_elbow_error)
            f2 = self.K2 * e2
            f2 += self.D2 * (reference.v_elbow - J2 @ qd)
            x = J2.T @ f2
        else:
            x = np.zeros(m.nq)
            self.last_elbow_error[:] = 0.0
        x -= self.D_null * qd
        return x
