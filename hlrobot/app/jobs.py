"""The heavy work of a run, as jobs for the worker process (:mod:`hlrobot.runtime.worker`).

Each job is a module-level function of picklable arguments (configs, arrays) that returns
picklable results; models are built once per worker and kept (:func:`robot_model`). They are
also plain functions: calling one in this process gives the same result bit for bit.
"""

from __future__ import annotations

import math
import pickle
from typing import Any, Callable

import numpy as np

from hlrobot.config.app import AppConfig
from hlrobot.config.controller import ApproachConfig
from hlrobot.config.robot import RobotConfig
from hlrobot.model.arm_model import ArmModel

#: ``run_job(target, *args, **kwargs)``: how a run executes a job (the session's worker, or in process)
JobRunner = Callable[..., Any]

# keyed by the pickled config: configs may hold lists (a mount preset's offsets), not hashable
_MODELS: dict[bytes, ArmModel] = {}
_PLANNING_INPUTS: dict[bytes, Any] = {}


def robot_model(robot: RobotConfig) -> ArmModel:
    """The arm model of ``robot`` (built on first use in this process, then kept)."""
    key = pickle.dumps(robot)
    m = _MODELS.get(key)
    if m is None:
        m = _MODELS[key] = robot.build_model()
    return m


def warm_up(robot: RobotConfig) -> str:
    """Build the model and import what the other jobs need (a worker's first job)."""
    robot_model(robot)
    import hlrobot.model.inverse_kinematics  # noqa: F401
    import hlrobot.planning.planner  # noqa: F401

    return "ready"


def start_posture(
    robot: RobotConfig, T_world_ee: np.ndarray, q_now: np.ndarray, *, p_world_elbow: np.ndarray | None, elbow0: np.ndarray | None,
    ee_frame: str, extra_seeds: list[np.ndarray] | None, choose_branch: bool,
):
    """IK for the first pose of a path (``T_world_ee``: waypoints (K, 4, 4)), on the branch that
    follows the whole path inside the joint limits (``choose_branch``), seeded with ``q_now``.
    Returns ``(IkResult, PathIkResult | None)``."""
    from hlrobot.model.inverse_kinematics import best_start_posture, solve_ik

    model = robot_model(robot)
    if choose_branch:
        path = best_start_posture(model, T_world_ee, q_now, p_world_elbow=p_world_elbow, ee_frame=ee_frame, extra_seeds=extra_seeds)
        seed = path.q_rad[0]
    else:
        path, seed = None, q_now
    ik = solve_ik(model, T_world_ee[0], seed, ee_frame=ee_frame, p_world_elbow=elbow0)
    return ik, path


def prepare_motion(
    robot: RobotConfig, trajectory: Any, T_world_ee: np.ndarray, q_now: np.ndarray, *, p_world_elbow: np.ndarray | None,
    elbow0: np.ndarray | None, ee_frame: str, extra_seeds: list[np.ndarray] | None, choose_branch: bool, dt_s: float,
    approach_tolerance_rad: float, approach: ApproachConfig | None = None, qd_max_rad_s: np.ndarray | None = None,
    flange_speed_max_m_s: float = math.inf,
):
    """Everything :func:`hlrobot.app.execute.execute` needs before the arm moves, built here rather
    than between two cycles of the loop (the motion's player alone took 1.2-1.6 ms there, the
    approach another 0.5-1 ms: two to three unanswered measurements per motion in realtime):
    the start posture (:func:`start_posture`), the motion's player tables (the trajectory itself is
    not sent back: the caller has it), and the approach's player from ``q_now`` (None when the arm
    is within ``approach_tolerance_rad`` of the start; its speed: ``approach`` x the tighter of the
    arm's and ``qd_max_rad_s`` joint speed limits and x ``flange_speed_max_m_s``).
    Returns ``(IkResult, PathIkResult | None, PlayerTables | None, ReferencePlayer | None)``;
    tables and player are None when the IK failed."""
    from hlrobot.app.execute import joint_approach
    from hlrobot.control.reference_player import ReferencePlayer

    ik, path = start_posture(robot, T_world_ee, q_now, p_world_elbow=p_world_elbow, elbow0=elbow0, ee_frame=ee_frame,
                             extra_seeds=extra_seeds, choose_branch=choose_branch)
    if not ik.success:
        return ik, path, None, None
    if np.abs(ik.q_rad - q_now).max() > approach_tolerance_rad:
        a, model = approach or ApproachConfig(), robot_model(robot)
        qd_max = model.limits.qd_max_rad_s if qd_max_rad_s is None else np.minimum(model.limits.qd_max_rad_s, qd_max_rad_s)
        approach_player = ReferencePlayer(joint_approach(
            q_now, ik.q_rad, qd_max, dt_s=dt_s, speed_fraction=a.speed_fraction, min_duration_s=a.min_duration_s, model=model,
            flange_speed_max_m_s=flange_speed_max_m_s,
        ))
        return ik, path, ReferencePlayer.tables(trajectory), approach_player
    return ik, path, ReferencePlayer.tables(trajectory), None


def standard_motion(robot: RobotConfig, q_rad: np.ndarray, reverse: bool, ee_frame: str):
    """The built-in test motion from posture ``q_rad`` (see :mod:`hlrobot.app.standard_motion`)."""
    from hlrobot.app.standard_motion import standard_motion as build

    return build(robot_model(robot), q_rad, reverse=reverse, ee_frame=ee_frame)


def plan_references(cfg: AppConfig, task: Any, scene: str, name: str | None) -> tuple[Any, dict, list]:
    """Plan ``task`` around ``scene`` and retarget it: ``(TaskTrajectory, summary, obstacles in the world frame)``."""
    from hlrobot.app.task_references import plan_task_references
    from hlrobot.planning.task_setup import load_planning_inputs

    key = pickle.dumps(cfg)
    inputs = _PLANNING_INPUTS.get(key)
    if inputs is None:
        inputs = _PLANNING_INPUTS[key] = load_planning_inputs(cfg)
    refs = plan_task_references(cfg, task, scene, inputs=inputs, robot_model=robot_model(cfg.robot), name=name)
    return refs.trajectory, refs.summary, refs.obstacles_world


def run_in_process(target: str, *args: Any, **kwargs: Any) -> Any:
    """A :data:`JobRunner` without a worker: call the job here (the loop does not run meanwhile)."""
    import importlib

    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)(*args, **kwargs)
