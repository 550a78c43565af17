"""Inverse kinematics for redundant arms: an EE pose, plus an optional elbow position as a
secondary objective, within the joint limits.

Solved as bounded nonlinear least squares (scipy's trust-region reflective) with analytic
Jacobians, in two stages so the elbow never costs EE accuracy: (1) residual
[p_ref - p; log(R_ref R^T); w_elbow (p_elbow_ref - p_elbow); w_reg (q - q_seed)] picks the arm
angle that brings the elbow closest; (2) the EE pose alone, regularized towards the stage-1
solution, removes the small EE error that the elbow term traded for. The regularization picks,
among the redundant solutions, the one closest to the seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from hlrobot.geometry.pose_error import pose_error, pose_error_jacobian
from hlrobot.model.arm_model import ArmModel


@dataclass(frozen=True)
class IkResult:
    q_rad: np.ndarray
    success: bool
    position_error_m: float
    orientation_error_rad: float
    elbow_error_m: float | None
    message: str


#: solutions keep this far inside the joint limits [rad] (more than the safety layer's margin)
IK_LIMIT_MARGIN_RAD = 0.15


def solve_ik(
    model: ArmModel,
    T_world_ee: np.ndarray,
    q_seed: np.ndarray,
    *,
    ee_frame: str = "flange",
    p_world_elbow: np.ndarray | None = None,
    elbow_frame: str = "elbow",
    limit_margin_rad: float = IK_LIMIT_MARGIN_RAD,
    w_elbow: float = 0.1,
    w_reg: float = 1e-3,
    tol_position_m: float = 1e-4,
    tol_orientation_rad: float = 1e-3,
) -> IkResult:
    """q reaching ``T_world_ee`` (and as near ``p_world_elbow`` as the redundancy allows).

    ``limit_margin_rad`` keeps solutions this far inside the joint limits: more than the safety
    layer's own margin (0.05-0.1 rad), so a motion that starts at an IK solution does not begin
    at the edge of the range the safety layer allows.
    """
    lo = model.limits.q_min_rad + limit_margin_rad
    hi = model.limits.q_max_rad - limit_margin_rad
    seed = np.clip(np.asarray(q_seed, dtype=float), lo + 1e-9, hi - 1e-9)
    p_ref, R_ref = T_world_ee[:3, 3], T_world_ee[:3, :3]
    fee, fel = model.frame_id(ee_frame), model.frame_id(elbow_frame)
    n_el = 0 if p_world_elbow is None else 3

    def stage(q_init: np.ndarray, anchor: np.ndarray, use_elbow: bool):
        ne = n_el if use_elbow else 0

        def fun(q: np.ndarray) -> np.ndarray:
            model.compute(q, None, dynamics=False)
            T = model.pose(fee)
            r = np.empty(6 + ne + model.nq)
            r[:6] = pose_error(p_ref, R_ref, T[:3, 3], T[:3, :3])
            if ne:
                r[6:9] = w_elbow * (p_world_elbow - model.pose(fel)[:3, 3])
            r[6 + ne:] = w_reg * (q - anchor)
            return r

        def jac(q: np.ndarray) -> np.ndarray:
            model.compute(q, None, dynamics=False)
            T = model.pose(fee)
            e = pose_error(p_ref, R_ref, T[:3, 3], T[:3, :3])
            Jr = np.empty((6 + ne + model.nq, model.nq))
            Jr[:6] = pose_error_jacobian(e, model.jacobian(fee))
            if ne:
                Jr[6:9] = -w_elbow * model.jacobian(fel)[:3]
            Jr[6 + ne:] = w_reg * np.eye(model.nq)
            return Jr

        return least_squares(fun, q_init, jac=jac, bounds=(lo, hi), method="trf", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)

    sol = stage(seed, seed, True)
    if n_el:
        sol = stage(np.clip(sol.x, lo + 1e-9, hi - 1e-9), sol.x, False)
    q = sol.x
    T = model.fk(q, ee_frame)
    e = pose_error(p_ref, R_ref, T[:3, 3], T[:3, :3])
    pos, rot = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
    el = None if p_world_elbow is None else float(np.linalg.norm(p_world_elbow - model.fk(q, elbow_frame)[:3, 3]))
    ok = bool(np.isfinite(q).all() and pos <= tol_position_m and rot <= tol_orientation_rad)
    msg = "converged" if ok else f"pose not reached: position error {pos:.2e} m, orientation error {rot:.2e} rad ({sol.message})"
    return IkResult(q, ok, pos, rot, el, msg)


@dataclass(frozen=True)
class PathIkResult:
    """IK followed along waypoints of a path from one seed."""

    q_rad: np.ndarray  # (K, nq) postures at the waypoints
    reachable: bool  # every waypoint reached within tolerance
    max_position_error_m: float
    max_orientation_error_rad: float
    min_limit_margin_rad: float  # closest approach to a joint limit along the path
    seed_rad: np.ndarray


def follow_path_ik(
    model: ArmModel, T_world_ee: np.ndarray, seed: np.ndarray, *, p_world_elbow: np.ndarray | None = None, ee_frame: str = "flange", **kw
) -> PathIkResult:
    """IK at each waypoint (T_world_ee (K, 4, 4)), each seeded by the previous solution."""
    qs, pos, rot, ok = [], 0.0, 0.0, True
    q = np.asarray(seed, dtype=float)
    for k in range(len(T_world_ee)):
        r = solve_ik(model, T_world_ee[k], q, ee_frame=ee_frame, p_world_elbow=None if p_world_elbow is None else p_world_elbow[k], **kw)
        q = r.q_rad
        qs.append(q)
        pos, rot, ok = max(pos, r.position_error_m), max(rot, r.orientation_error_rad), ok and r.success
    Q = np.array(qs)
    margin = float(np.minimum(Q - model.limits.q_min_rad, model.limits.q_max_rad - Q).min())
    return PathIkResult(Q, ok, pos, rot, margin, np.asarray(seed, dtype=float))


def best_start_posture(
    model: ArmModel, T_world_ee: np.ndarray, q_now: np.ndarray, *, p_world_elbow: np.ndarray | None = None, ee_frame: str = "flange",
    extra_seeds: list[np.ndarray] | None = None,
) -> PathIkResult:
    """The start posture whose IK branch stays farthest from the joint limits along the path.

    A redundant arm reaches the first pose in many ways; the one nearest the current posture may
    run a joint into its limit later (e.g. the forearm roll A4 on a lateral sweep). Seeds: the
    current posture, ``extra_seeds``, and their variants with the roll joints (A1, E1, A4, A6)
    turned by +-pi/2;
    each seed that reaches the first pose is followed along the waypoints; reachable paths win,
    then the larger limit margin. When no seed reaches the first pose the result says so
    (``reachable`` False, one posture: the closest attempt).
    """
    seeds = []
    for base in [np.asarray(q_now, dtype=float)] + [np.asarray(e, dtype=float) for e in (extra_seeds or [])]:
        seeds.append(base)
        for j in (0, 2, 4, 6):
            for d in (-np.pi / 2, np.pi / 2):
                s = base.copy()
                s[j] += d
                seeds.append(np.clip(s, model.limits.q_min_rad, model.limits.q_max_rad))
    # seeds that cannot even reach the first pose are dropped before following the whole path
    el0 = None if p_world_elbow is None else p_world_elbow[0]
    starts = [solve_ik(model, T_world_ee[0], s, ee_frame=ee_frame, p_world_elbow=el0) for s in seeds]
    reaching = [s for s, r in zip(seeds, starts) if r.success]
    if not reaching:
        i0 = min(range(len(starts)), key=lambda i: starts[i].position_error_m)
        r0 = starts[i0]
        return PathIkResult(r0.q_rad[None, :], False, r0.position_error_m, r0.orientation_error_rad, -np.inf, seeds[i0])
    best = None
    for s in reaching:
        r = follow_path_ik(model, T_world_ee, s, p_world_elbow=p_world_elbow, ee_frame=ee_frame)
        # reachable first; then the margin to the limits, counted up to 20 deg (beyond that, a
        # branch is as good as another, and the one nearer the current posture was tried first)
        key = (r.reachable, min(r.min_limit_margin_rad, 0.35) if r.reachable else -r.max_position_error_m)
        if best is None or key > best[0]:
            best = (key, r)
    return best[1]
