"""Execute a task trajectory on a running loop: approach its start, then track it.

1. IK for the trajectory's first EE pose (elbow reference as the secondary objective), seeded
   with the measured posture;
2. approach: a minimum-jerk joint motion from the measured posture to that solution, tracked
   by the joint impedance controller (skipped when already there);
3. the motion itself with the loop's main controller (Eq. 9), then ``settle_s`` of holding
   the final reference.
Both controllers are torque controllers, so the switch between them happens in command mode,
at a cycle boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.control.minimum_jerk import minimum_jerk_profile
from hlrobot.control.reference_player import ReferencePlayer
from hlrobot.control.reference_trajectory import JointSamples, TaskTrajectory
from hlrobot.model.arm_model import ArmModel
from hlrobot.model.inverse_kinematics import IK_LIMIT_MARGIN_RAD, IkResult, PathIkResult
from hlrobot.app.jobs import JobRunner, run_in_process
from hlrobot.config.controller import ApproachConfig
from hlrobot.config.robot import MountConfig, RobotConfig
from hlrobot.geometry.so3 import matrix_to_rpy
from hlrobot.runtime.loop import ControlLoop, Motion, MotionStatus


#: points on the approach's path where its flange speed is bounded (minimum jerk over a joint line is smooth)
_FLANGE_SPEED_SAMPLES = 33


class ExecutionError(RuntimeError):
    """The trajectory cannot be executed (start pose unreachable, motion aborted)."""


class InfeasiblePathError(ExecutionError):
    """IK along the path cannot follow it inside the joint limits from any start branch tried;
    raised before the arm moves. Carries the worst pose error and the joints held at their margin."""

    def __init__(self, message: str, *, max_position_error_m: float, max_orientation_error_rad: float, joints_at_margin: list[str]) -> None:
        super().__init__(message)
        self.max_position_error_m = max_position_error_m
        self.max_orientation_error_rad = max_orientation_error_rad
        self.joints_at_margin = joints_at_margin


@dataclass
class ExecutionResult:
    approach: Motion | None
    motion: Motion
    ik: IkResult
    info: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.motion.status is MotionStatus.COMPLETED


def joint_approach(
    q_from: np.ndarray, q_to: np.ndarray, qd_max_rad_s: np.ndarray, dt_s: float = 0.001, speed_fraction: float | None = None,
    min_duration_s: float | None = None, *, model: ArmModel | None = None, flange_speed_max_m_s: float = math.inf,
) -> JointSamples:
    """Minimum-jerk joint motion whose peak speed stays below ``speed_fraction`` x the limits:
    each joint's ``qd_max_rad_s`` and, with ``model``, the flange's ``flange_speed_max_m_s`` (the
    safety filter's EE speed check) along the straight joint path. Defaults:
    :class:`~hlrobot.config.controller.ApproachConfig`."""
    defaults = ApproachConfig()
    speed_fraction = defaults.speed_fraction if speed_fraction is None else speed_fraction
    min_duration_s = defaults.min_duration_s if min_duration_s is None else min_duration_s
    if not 0.0 < speed_fraction <= 1.0:
        raise ValueError(f"joint_approach: speed_fraction must be in (0, 1] (got {speed_fraction})")
    q_from = np.asarray(q_from, float)
    dq = np.asarray(q_to, float) - q_from
    # minimum jerk peaks at 1.875 x the mean speed
    T = max(min_duration_s, float(np.max(1.875 * np.abs(dq) / (speed_fraction * qd_max_rad_s))))
    if model is not None and math.isfinite(flange_speed_max_m_s):
        # flange speed at duration T: |J_lin(q(s)) dq| * s'(tau) / T; bound it on a grid of tau
        tau = np.linspace(0.0, 1.0, _FLANGE_SPEED_SAMPLES)
        s, ds, _ = minimum_jerk_profile(tau)
        path_speed = np.array([np.linalg.norm(model.frame_jacobian(q_from + si * dq, "flange")[:3] @ dq) for si in s])
        T = max(T, float(np.max(path_speed * ds)) / (speed_fraction * flange_speed_max_m_s))
    n = int(round(T / dt_s)) + 1
    t = np.linspace(0.0, T, n)
    s, ds, dds = minimum_jerk_profile(t / T)
    return JointSamples(
        t_s=t, q_rad=q_from + s[:, None] * dq, qd_rad_s=(ds / T)[:, None] * dq, qdd_rad_s2=(dds / T**2)[:, None] * dq,
        meta={"kind": "approach", "duration_s": T},
    )


def execute(
    loop: ControlLoop,
    trajectory: TaskTrajectory,
    approach_controller: JointImpedance,
    *,
    settle_s: float = 0.5,
    name: str = "motion",
    ee_frame: str = "flange",
    approach_tolerance_rad: float = 1e-3,
    elbow_in_ik: bool = True,
    choose_branch: bool = True,
    path_waypoints: int = 12,
    extra_seeds: list[np.ndarray] | None = None,
    max_path_error_m: float = 1e-3,
    max_path_error_rad: float = 0.01,
    robot: RobotConfig | None = None,
    run_job: JobRunner | None = None,
    approach: ApproachConfig | None = None,
) -> ExecutionResult:
    """Run approach + motion on an active loop; returns when the motion is over.

    ``elbow_in_ik``: start from the arm angle that puts the elbow nearest its first reference
    (default); False keeps the measured arm angle (the EE pose alone decides the start).
    ``choose_branch``: pick the start posture by following the whole path with IK from several
    seeds (the current posture, its roll-joint variants and ``extra_seeds``, e.g. the mount's
    ready posture) (:func:`~hlrobot.model.inverse_kinematics.best_start_posture`), so the motion does not
    run a joint into its limit halfway; False starts from the IK solution nearest the current posture.
    When even the best branch misses a waypoint by more than ``max_path_error_m`` /
    ``max_path_error_rad`` (the path leaves what the arm reaches inside its limits), the arm does
    not move: :class:`InfeasiblePathError` (instead of a safety hold halfway through the motion).
    ``robot`` / ``run_job``: the robot's config section and how to run the IK job (a session's
    :meth:`~hlrobot.app.session.Session.run_job`: its worker process); without ``run_job`` the IK
    runs here, between two cycles; without ``robot``, on the loop's model description.
    ``approach``: its speed, shortest duration and settle time (``controller.approach``; default
    :class:`~hlrobot.config.controller.ApproachConfig`).
    """
    approach_cfg = approach or ApproachConfig()
    # the approach stays inside what the safety filter allows (its joint speeds may be scaled down)
    safety_limits = loop.safety.limits
    qd_max = np.minimum(loop.model.limits.qd_max_rad_s, safety_limits.qd_max_rad_s)
    if robot is None:
        robot = _robot_config_of(loop.model)
    model = loop.model
    loop.run(max_cycles=5)  # a fresh measurement
    q_now = loop.state.q_rad.copy()
    cycle_s = loop.state.cycle_s or 0.001
    Ts, elbows, elbow0 = path_waypoints_of(trajectory, path_waypoints if choose_branch else 1, elbow_in_ik=elbow_in_ik)
    # the IK, the motion's player and the approach's are built as a job (the session's worker
    # process) while the loop keeps answering the robot: between two cycles they cost 2-3 ms
    ik, path, motion_tables, approach_player = (run_job or run_in_process)(
        "hlrobot.app.jobs:prepare_motion", robot, trajectory, Ts, q_now, p_world_elbow=elbows, elbow0=elbow0, ee_frame=ee_frame,
        extra_seeds=extra_seeds, choose_branch=choose_branch, dt_s=cycle_s, approach_tolerance_rad=approach_tolerance_rad,
        approach=approach_cfg, qd_max_rad_s=qd_max, flange_speed_max_m_s=safety_limits.ee_speed_max_m_s,
    )
    if motion_tables is None:
        raise ExecutionError(f"{name}: the start pose of the trajectory is not reachable: {ik.message}")
    if path is not None:
        check_path_feasible(name, path, model, path_waypoints, max_path_error_m, max_path_error_rad)
    motion_player = ReferencePlayer(trajectory, motion_tables)
    # the approach starts where the arm is now: the job's (from q_now) unless the arm moved on
    # meanwhile (it holds while the job runs), then built here
    q_here = loop.state.q_rad.copy()
    if np.abs(q_here - q_now).max() > approach_tolerance_rad:
        approach_player = None
        if np.abs(ik.q_rad - q_here).max() > approach_tolerance_rad:
            approach_player = ReferencePlayer(joint_approach(
                q_here, ik.q_rad, qd_max, dt_s=cycle_s, speed_fraction=approach_cfg.speed_fraction,
                min_duration_s=approach_cfg.min_duration_s, model=model, flange_speed_max_m_s=safety_limits.ee_speed_max_m_s,
            ))
    main_controller = loop.controller
    approach = None
    if approach_player is not None:
        approach = loop.start_motion(approach_player, controller=approach_controller, settle_s=approach_cfg.settle_s, name=f"{name}/approach")
        loop.run(until_motion_done=True)
        if approach.status is not MotionStatus.COMPLETED:
            raise ExecutionError(f"{name}: approach aborted: {approach.reason}")
    motion = loop.start_motion(motion_player, controller=main_controller, settle_s=settle_s, name=name)
    loop.run(until_motion_done=True)
    return ExecutionResult(approach, motion, ik, {"q_start_rad": ik.q_rad.tolist()})


def path_waypoints_of(trajectory: TaskTrajectory, n: int, *, elbow_in_ik: bool = True) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """``n`` EE poses evenly along the trajectory (n = 1: its first) for choosing the start
    posture: ``(T_world_ee (n x 4 x 4), elbow positions (n x 3) or None, first elbow or None)``."""
    elbow0 = trajectory.p_elbow_m[0] if trajectory.has_elbow and elbow_in_ik else None
    idx = np.linspace(0, len(trajectory.t_s) - 1, n).round().astype(int) if n > 1 else np.array([0])
    Ts = np.tile(np.eye(4), (len(idx), 1, 1))
    Ts[:, :3, :3], Ts[:, :3, 3] = trajectory.R_ee[idx], trajectory.p_ee_m[idx]
    elbows = trajectory.p_elbow_m[idx] if elbow0 is not None else None
    return Ts, elbows, elbow0


def check_path_feasible(
    name: str, path: PathIkResult, model: ArmModel, waypoints: int, max_position_error_m: float = 1e-3, max_orientation_error_rad: float = 0.01,
) -> None:
    """Raise :class:`InfeasiblePathError` when IK along the path missed a waypoint by more than the limits."""
    if path.max_position_error_m > max_position_error_m or path.max_orientation_error_rad > max_orientation_error_rad:
        raise _infeasible(name, path, model, waypoints)


def _infeasible(name: str, path: PathIkResult, model: ArmModel, waypoints: int, margin_rad: float = IK_LIMIT_MARGIN_RAD) -> InfeasiblePathError:
    lim = model.limits
    margin = np.minimum(path.q_rad - lim.q_min_rad, lim.q_max_rad - path.q_rad).min(axis=0)
    at = [model.joint_names[j] for j in np.flatnonzero(margin <= margin_rad + 1e-3)]
    return InfeasiblePathError(
        f"{name}: the path leaves what the arm reaches inside its joint limits (IK along {waypoints} waypoints from every start "
        f"branch tried: worst miss {1000 * path.max_position_error_m:.1f} mm / {path.max_orientation_error_rad:.3f} rad; "
        + (f"held at the {margin_rad} rad IK margin: {', '.join(at)}" if at else "no joint at its limit: out of reach") + "); the arm did not move",
        max_position_error_m=path.max_position_error_m, max_orientation_error_rad=path.max_orientation_error_rad, joints_at_margin=at,
    )


def _robot_config_of(model: ArmModel) -> RobotConfig:
    """A robot section that builds ``model`` again (for callers without their config at hand)."""
    if model.T_parent_tool is not None:
        raise ValueError("execute: pass robot= (the robot config) for a model with a tool")
    T = model.T_world_base
    return RobotConfig(mount=MountConfig(preset="custom", xyz_m=tuple(float(x) for x in T[:3, 3]), rpy_rad=tuple(float(x) for x in matrix_to_rpy(T[:3, :3]))))
