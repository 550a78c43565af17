"""Build controllers from the ``controller`` config section."""

from __future__ import annotations

import numpy as np

from hlrobot.config.controller import ControllerConfig
from hlrobot.control.base import Controller
from hlrobot.control.cartesian_elbow import CartesianElbow, CartesianElbowGains
from hlrobot.control.joint_hold import JointHold
from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.control.joint_limit_task import JointLimitGains
from hlrobot.model.arm_model import ArmModel

CONTROLLER_KINDS = ("cartesian_elbow", "joint_impedance", "joint_hold")


def build_controller(cfg: ControllerConfig, model: ArmModel, ee_frame: str = "flange") -> Controller:
    if cfg.kind == "cartesian_elbow":
        ce = cfg.cartesian_elbow
        if ce is None:
            raise ValueError("controller.kind is cartesian_elbow but controller.cartesian_elbow is missing; add its gains")
        gains = CartesianElbowGains(
            ee_stiffness=np.array(ce.ee_stiffness),
            ee_damping=np.array(ce.ee_damping),
            elbow_stiffness=np.array(ce.elbow_stiffness),
            elbow_damping=np.array(ce.elbow_damping),
            null_damping_nms_rad=ce.null_damping_nms_rad,
        )
        limits = None
        if ce.joint_limit_zone_rad > 0.0:
            limits = JointLimitGains(ce.joint_limit_zone_rad, ce.joint_limit_stiffness_nm_rad, ce.joint_limit_damping_nms_rad)
        return CartesianElbow(
            model, gains, ee_frame=ee_frame, projector=ce.projector, damping=ce.damping, damping_ratio=ce.damping_ratio,
            feedforward=ce.feedforward, elbow_enabled=ce.elbow_enabled, kernel=ce.kernel, joint_limits=limits,
        )
    if cfg.kind == "joint_impedance":
        ji = cfg.joint_impedance
        return JointImpedance(model, ji.stiffness, ji.damping, ji.feedforward)
    if cfg.kind == "joint_hold":
        return JointHold(model.nq)
    raise ValueError(f"unknown controller kind {cfg.kind!r}; valid: {', '.join(CONTROLLER_KINDS)}")
