"""``controller`` section: which controller runs and its gains.

Units: Cartesian stiffness [N/m, N/m, N/m, Nm/rad, Nm/rad, Nm/rad] in the order
x y z rx ry rz (world axes); damping [N s/m ..., N m s/rad ...]; joint gains [Nm/rad], [Nm s/rad].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

from hlrobot.config.common import Vec3, Vec6, Vec7
from hlrobot.schema.errors import FieldValueError
from hlrobot.schema.fields import param


@dataclass(frozen=True, kw_only=True)
class CartesianElbowConfig:
    """Eq. 9 of the paper: EE Cartesian impedance + elbow impedance in the EE null space."""

    ee_stiffness: Vec6 = param(lo=0.0, unit="N/m, Nm/rad")
    ee_damping: Vec6 = param((0.0,) * 6, lo=0.0, unit="Ns/m, Nms/rad", doc="used when damping = fixed")
    elbow_stiffness: Vec3 = param((0.0, 0.0, 0.0), lo=0.0, unit="N/m")
    elbow_damping: Vec3 = param((0.0, 0.0, 0.0), lo=0.0, unit="Ns/m")
    elbow_enabled: bool = True
    null_damping_nms_rad: float = param(0.5, lo=0.0, hi=100.0, unit="Nms/rad", doc="joint damping applied in the EE null space only (damps self-motion)")
    projector: Literal["dynamic", "static"] = param("dynamic", doc="null-space projector of the elbow torque")
    damping: Literal["fixed", "ratio"] = param("fixed", doc="fixed: ee_damping as given; ratio: from the operational-space inertia")
    damping_ratio: float = param(1.0, lo=0.0, hi=5.0)
    feedforward: bool = param(True, doc="include M(q) qdd_ref + Coriolis of the reference motion (Eq. 7)")
    kernel: Literal["compiled", "python"] = param(
        "compiled", doc="compiled: the law's algebra in C after one Pinocchio pass (~20 us a cycle); python: its numpy definition (~60 us)"
    )
    joint_limit_zone_rad: float = param(
        0.0, lo=0.0, hi=1.0, unit="rad",
        doc="joint-limit task in the EE null space (shared with the elbow task): acts within this distance of a limit; 0: off",
    )
    joint_limit_stiffness_nm_rad: float = param(60.0, lo=0.0, hi=1000.0, unit="Nm/rad", doc="its spring, per rad inside the zone")
    joint_limit_damping_nms_rad: float = param(5.0, lo=0.0, hi=1000.0, unit="Nms/rad", doc="its damping of motion towards the limit (at the limit)")

    #: stiffness bounds: the KRC's own Cartesian impedance range (5000 N/m, 300 Nm/rad), beyond which
    #: a 1 kHz torque loop on this arm is no longer stable
    MAX_TRANSLATIONAL_N_M: ClassVar[float] = 5000.0
    MAX_ROTATIONAL_NM_RAD: ClassVar[float] = 300.0

    def check(self) -> None:
        for k, v in enumerate(self.ee_stiffness):
            hi = self.MAX_TRANSLATIONAL_N_M if k < 3 else self.MAX_ROTATIONAL_NM_RAD
            if v > hi:
                raise FieldValueError(f"ee_stiffness[{k}]", v, f"0 .. {hi:g} {'N/m' if k < 3 else 'Nm/rad'}", "stiffness too high")
        for k, v in enumerate(self.elbow_stiffness):
            if v > self.MAX_TRANSLATIONAL_N_M:
                raise FieldValueError(f"elbow_stiffness[{k}]", v, f"0 .. {self.MAX_TRANSLATIONAL_N_M:g} N/m", "stiffness too high")


@dataclass(frozen=True, kw_only=True)
class JointImpedanceConfig:
    stiffness: Vec7 = param((200.0, 200.0, 150.0, 150.0, 80.0, 30.0, 30.0), lo=0.0, hi=5000.0, unit="Nm/rad",
                            doc="at most the KRC's joint impedance range (5000 Nm/rad)")
    damping: Vec7 = param((20.0, 20.0, 15.0, 15.0, 8.0, 3.0, 3.0), lo=0.0, unit="Nms/rad")
    feedforward: bool = True


@dataclass(frozen=True, kw_only=True)
class ApproachConfig:
    """The joint motion that brings the arm to a motion's start posture (minimum jerk, tracked by
    the joint impedance controller): as long as its slowest joint needs at ``speed_fraction``."""

    speed_fraction: float = param(
        0.5, lo=0.0, lo_open=True, hi=1.0,
        doc="peak joint speed of the approach as a fraction of each joint's speed limit (the safety filter's limits apply on "
        "top). 0.2 made the approaches of `hlrobot experiment` 11.6 s of robot time on average, 3.5x its motions",
    )
    min_duration_s: float = param(1.0, lo=0.1, hi=60.0, unit="s", doc="shortest approach, however small the step")
    settle_s: float = param(0.3, lo=0.0, hi=10.0, unit="s", doc="holding the start posture before the motion begins")


@dataclass(frozen=True, kw_only=True)
class ControllerConfig:
    kind: Literal["cartesian_elbow", "joint_impedance", "joint_hold"] = "cartesian_elbow"
    cartesian_elbow: CartesianElbowConfig | None = None
    joint_impedance: JointImpedanceConfig = param(JointImpedanceConfig())
    approach: ApproachConfig = param(ApproachConfig())
