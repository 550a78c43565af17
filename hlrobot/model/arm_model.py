"""ArmModel: Pinocchio-backed kinematics and dynamics of one arm, for 1 kHz use.

Two ways to call it:

- per control cycle: ``model.compute(q, qd)`` once (forward kinematics, joint Jacobians and
  their time variation, M(q), c(q, qd), g(q)), then read what you need with the accessors
  (``pose``, ``position``, ``jacobian``, ``jacobian_dot``, ``mass_matrix``, ``bias``,
  ``gravity_torque``). What they return is valid until the next ``compute`` (buffers kept per
  frame, or the arrays Pinocchio returns or owns) — no per-cycle allocation beyond what the
  Pinocchio bindings do; ``compute_frames(q)`` is the cheap form for frame poses alone;
- one-off: ``fk(q, frame)``, ``frame_jacobian(q, frame)``, ``M(q)``, ``gravity(q)``,
  ``c(q, qd)`` return fresh arrays. They work on a Pinocchio data object of their own, so a
  one-off call between ``compute`` and the accessors does not change what the accessors return.

Jacobians are 6 x nq, rows [vx vy vz wx wy wz], world-aligned at the frame origin
(Pinocchio's LOCAL_WORLD_ALIGNED). ``c(q, qd)`` is Coriolis/centrifugal plus gravity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hlrobot.model.description import ChainDescription
from hlrobot.model.pinocchio_build import build_pinocchio_model

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class UnknownFrameError(KeyError):
    """A frame name that the model does not have; carries the valid names."""

    def __init__(self, name: str, valid: list[str]) -> None:
        self.name = name
        self.valid = valid
        super().__init__(f"unknown frame {name!r}; valid frames: {', '.join(valid)}")

    def __str__(self) -> str:  # KeyError would repr() the message
        return self.args[0]


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits of the description, as arrays [rad, rad/s, Nm]."""

    q_min_rad: np.ndarray
    q_max_rad: np.ndarray
    qd_max_rad_s: np.ndarray
    tau_max_nm: np.ndarray


class ArmModel:
    """Kinematics and dynamics of a serial arm mounted at ``T_world_base``."""

    def __init__(
        self, desc: ChainDescription, T_world_base: np.ndarray | None = None, T_parent_tool: np.ndarray | None = None
    ) -> None:
        self.description = desc
        self.T_world_base = np.eye(4) if T_world_base is None else np.array(T_world_base, dtype=float)
        self.T_parent_tool = None if T_parent_tool is None else np.array(T_parent_tool, dtype=float)
        self.pin_model = build_pinocchio_model(desc, self.T_world_base, self.T_parent_tool)
        self.pin_data = self.pin_model.createData()  # the per-cycle API's (compute, then the accessors)
        self._once = self.pin_model.createData()  # the one-off API's: a one-off call never changes what the accessors return
        self.nq = self.pin_model.nq
        self.joint_names = list(desc.joint_names)
        self.frame_names = ["world", desc.base.name] + [f.name for f in desc.frames] + (["tool"] if self.T_parent_tool is not None else [])
        self._fid = {n: (0 if n == "world" else self.pin_model.getFrameId(n)) for n in self.frame_names}
        # link frames are valid too (for collision geometry), but not advertised
        for j in desc.joints:
            self._fid.setdefault(j.link.name, self.pin_model.getFrameId(j.link.name))
        self.limits = JointLimits(
            q_min_rad=np.array([j.q_min_rad for j in desc.joints]),
            q_max_rad=np.array([j.q_max_rad for j in desc.joints]),
            qd_max_rad_s=np.radians([j.velocity_limit_deg_s for j in desc.joints]),
            tau_max_nm=np.array([j.torque_limit_nm for j in desc.joints]),
        )
        self._T = {}
        self._M = np.zeros((self.nq, self.nq))
        self._Minv = np.zeros((self.nq, self.nq))
        self._q_last = np.zeros(self.nq)
        self._zeros = np.zeros(self.nq)
        self._lower = np.tril(np.ones((self.nq, self.nq), dtype=bool), -1)
        self._computed_dynamics = False
        self._m_copied = False
        # Pinocchio versions differ in whether M and M^-1 come with the lower triangle filled;
        # where they do, mirroring it each cycle (~3.5 us per matrix) is skipped
        self._mirror_lower = not self._fills_both_triangles()

    # ---- frames -------------------------------------------------------------------
    def frame_id(self, name: str) -> int:
        """Pinocchio frame id of ``name``; :class:`UnknownFrameError` lists the valid names."""
        try:
            return self._fid[name]
        except KeyError:
            raise UnknownFrameError(name, self.frame_names) from None

    def has_frame(self, name: str) -> bool:
        return name in self._fid

    def _fills_both_triangles(self) -> bool:
        """Whether this Pinocchio returns M and M^-1 symmetric (probed once, at a generic posture)."""
        m, d = self.pin_model, self.pin_model.createData()
        q = np.linspace(-0.4, 0.6, self.nq)
        pin.computeAllTerms(m, d, q, np.zeros(self.nq))
        M, Minv = d.M.copy(), pin.computeMinverse(m, d, q).copy()
        return bool(np.array_equal(M, M.T) and np.array_equal(Minv, Minv.T) and np.tril(M, -1).any())

    # ---- per-cycle API ---------------------------------------------------------------
    def compute(self, q: np.ndarray, qd: np.ndarray | None = None, dynamics: bool = True) -> None:
        """Update kinematics (and M, c, g when ``dynamics``) at (q, qd) for the accessors: one
        Pinocchio pass (``computeAllTerms``) and the frame placements; nothing is copied until an
        accessor asks for it."""
        m, d = self.pin_model, self.pin_data
        v = self._zeros if qd is None else qd
        self._q_last[:] = q
        if dynamics:
            pin.computeAllTerms(m, d, q, v)  # FK, joint J, dJ, M, nle, g
            self._computed_dynamics = True
            self._m_copied = False
        else:
            pin.forwardKinematics(m, d, q, v)
            pin.computeJointJacobians(m, d, q)
            pin.computeJointJacobiansTimeVariation(m, d, q, v)
            self._computed_dynamics = False
        pin.updateFramePlacements(m, d)

    def compute_frames(self, q: np.ndarray) -> None:
        """Update the frame poses alone at ``q`` (for :meth:`pose` / :meth:`position`; ~1 us of
        Pinocchio instead of the Jacobians and their time variation). The Jacobian and dynamics
        accessors keep the values of the last :meth:`compute` until the next one."""
        self._q_last[:] = q
        pin.framesForwardKinematics(self.pin_model, self.pin_data, q)
        self._computed_dynamics = False

    def pose(self, frame: str | int) -> np.ndarray:
        """T_world_frame (4x4) from the last :meth:`compute`."""
        fid = frame if isinstance(frame, int) else self.frame_id(frame)
        T = self._T.get(fid)
        if T is None:
            T = self._T[fid] = np.eye(4)
        T[:3, :] = self.pin_data.oMf[fid].homogeneous[:3, :]
        return T

    def position(self, frame: str | int) -> np.ndarray:
        """Frame origin in the world [m] from the last :meth:`compute` (a fresh 3-vector)."""
        fid = frame if isinstance(frame, int) else self.frame_id(frame)
        return self.pin_data.oMf[fid].translation.copy()

    def jacobian(self, frame: str | int) -> np.ndarray:
        """World-aligned 6 x nq Jacobian [v; w] of the frame origin (last :meth:`compute`; a fresh
        array from Pinocchio, which allocates it anyway)."""
        fid = frame if isinstance(frame, int) else self.frame_id(frame)
        return pin.getFrameJacobian(self.pin_model, self.pin_data, fid, _LWA)

    def jacobian_dot(self, frame: str | int) -> np.ndarray:
        """Time derivative of :meth:`jacobian` at (q, qd) of the last :meth:`compute` (a fresh array)."""
        fid = frame if isinstance(frame, int) else self.frame_id(frame)
        return pin.getFrameJacobianTimeVariation(self.pin_model, self.pin_data, fid, _LWA)

    def mass_matrix(self) -> np.ndarray:
        """Symmetric M(q) [kg m^2] (armature included) from the last ``compute(dynamics=True)``."""
        self._require_dynamics()
        if not self._m_copied:
            np.copyto(self._M, self.pin_data.M)
            if self._mirror_lower:  # this Pinocchio fills the upper triangle only
                np.copyto(self._M, self._M.T, where=self._lower)
            self._m_copied = True
        return self._M

    def mass_matrix_inverse(self) -> np.ndarray:
        """M(q)^-1 at the q of the last ``compute(dynamics=True)`` (Pinocchio's ABA-based
        computeMinverse: cheaper and better conditioned than inverting M)."""
        self._require_dynamics()
        Minv = pin.computeMinverse(self.pin_model, self.pin_data, self._q_last)
        if self._mirror_lower:
            np.copyto(self._Minv, Minv)
            np.copyto(self._Minv, self._Minv.T, where=self._lower)
            return self._Minv
        return Minv

    def bias(self) -> np.ndarray:
        """c(q, qd) = C(q, qd) qd + g(q) [Nm] from the last ``compute(dynamics=True)`` (Pinocchio's
        own array: valid until the next compute)."""
        self._require_dynamics()
        return self.pin_data.nle

    def gravity_torque(self) -> np.ndarray:
        """g(q) [Nm] from the last ``compute(dynamics=True)`` (computeAllTerms fills it: no second
        RNEA pass as the one-off :meth:`gravity` makes; Pinocchio's own array)."""
        self._require_dynamics()
        return self.pin_data.g

    def _require_dynamics(self) -> None:
        if not self._computed_dynamics:
            raise RuntimeError("call compute(q, qd, dynamics=True) before reading M or c")

    # ---- one-off API ------------------------------------------------------------------
    def fk(self, q: np.ndarray, frame: str = "flange") -> np.ndarray:
        """T_world_frame at q (a new 4x4)."""
        fid = self.frame_id(frame)
        pin.framesForwardKinematics(self.pin_model, self._once, np.asarray(q, dtype=float))
        return self._once.oMf[fid].homogeneous.copy()

    def frame_jacobian(self, q: np.ndarray, frame: str = "flange") -> np.ndarray:
        """World-aligned 6 x nq Jacobian at q (a new array)."""
        fid = self.frame_id(frame)
        return pin.computeFrameJacobian(self.pin_model, self._once, np.asarray(q, dtype=float), fid, _LWA).copy()

    def M(self, q: np.ndarray) -> np.ndarray:
        """Symmetric mass matrix at q [kg m^2] (a new array)."""
        Mq = pin.crba(self.pin_model, self._once, np.asarray(q, dtype=float)).copy()
        return np.triu(Mq) + np.triu(Mq, 1).T

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q) [Nm]: the torques that hold the arm still at q."""
        return pin.computeGeneralizedGravity(self.pin_model, self._once, np.asarray(q, dtype=float)).copy()

    def c(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Coriolis/centrifugal plus gravity torques c(q, qd) [Nm]."""
        return pin.nonLinearEffects(self.pin_model, self._once, np.asarray(q, dtype=float), np.asarray(qd, dtype=float)).copy()

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """tau = M(q) qdd + c(q, qd) [Nm] (RNEA)."""
        return pin.rnea(self.pin_model, self._once, np.asarray(q, float), np.asarray(qd, float), np.asarray(qdd, float)).copy()

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """qdd = M(q)^-1 (tau - c(q, qd)) [rad/s^2] (ABA)."""
        return pin.aba(self.pin_model, self._once, np.asarray(q, float), np.asarray(qd, float), np.asarray(tau, float)).copy()

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """Uniform q within the joint limits (the generator is passed explicitly)."""
        return rng.uniform(self.limits.q_min_rad, self.limits.q_max_rad)
