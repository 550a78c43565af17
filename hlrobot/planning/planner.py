"""The planner facade: from a task, obstacles, the fPC basis and the human arm to a checked plan.

``plan_task`` runs Alg. 1 (:mod:`~hlrobot.planning.avoidance.algorithm1`) from Eq. 3's free motion and
returns a :class:`PlanResult` whose ``status`` says what the trajectory is worth:

- ``ok``: clear of every obstacle by the margin, within the joint limits, at q0 and q_fin
  within ``endpoint_tol_rad`` -- all checked on a 1 kHz grid with the exact (hard) minimum
  distance, not the solver's soft minimum on its coarser samples;
- ``infeasible``: the best plan found misses one of those (the trajectory is attached for
  inspection; ``message`` says which check failed and by how much);
- ``solver_failed``: the interior-point solver raised in every round (no trajectory);
- ``invalid_input``: the task or the settings are unusable (no trajectory).
The planner never returns a non-finite trajectory and never raises for these outcomes.

Without obstacles, the free motion of the configured point-to-point method is the plan
(when it is within the joint limits; otherwise Alg. 1 runs with the limits alone). With
obstacles and ``free_if_clear`` (the default), so is a free motion that already passes every
check: Alg. 1 would only trade goal accuracy for distance through rho * P. The paper runs
Alg. 1 regardless: ``free_if_clear: false``.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any, Literal, Sequence

import numpy as np

from hlrobot.config.planner import PlannerConfig
from hlrobot.config.tasks import ObstacleConfig, TaskConfig
from hlrobot.model.arm_model import ArmModel, UnknownFrameError
from hlrobot.planning.avoidance.arm_geometry import ArmClearance, LinkCapsule, human_link_capsules
from hlrobot.planning.avoidance.problem import AvoidanceProblem, AvoidanceSettings
from hlrobot.planning.basis.fpca import FpcBasis
from hlrobot.planning.avoidance.algorithm1 import RoundResult, SkippedRound, incremental_plan
from hlrobot.planning.avoidance.interior_point import SolveReport, SolverOptions, solve
from hlrobot.planning.basis.joint_convention import N_JOINTS
from hlrobot.planning.avoidance.obstacles import Obstacle, obstacle_from_config
from hlrobot.planning.motion.parameterization import SplineParameterization, fpc_parameterization
from hlrobot.planning.motion.point_to_point import plan_point_to_point, plan_with_config
from hlrobot.planning.motion.rest_boundary import RestBoundary
from hlrobot.planning.motion.synthesis import JointTrajectory

PlanStatus = Literal["ok", "infeasible", "solver_failed", "invalid_input"]
#: rate of the final checks (the controller's rate) [Hz]
CHECK_RATE_HZ = 1000.0
#: the final checks search closest points on the segments that may come within this of an obstacle [m] (PlanChecker)
CHECK_EXACT_WITHIN_M = 0.1
#: slack of the final joint-limit check [rad]
LIMIT_CHECK_TOL_RAD = 1e-4
#: at most this many re-solves lift an inter-sample dip below the margin (refine_margin)
MARGIN_REFINEMENTS = 2
#: a dip below the margin up to this [m] is always refined; a larger one only when the motion
#: between the solver's samples can explain it (:func:`sampling_dip_m`)
MAX_REFINED_DIP_M = 0.01
#: what a re-solve adds to the dip [m]
REFINE_EXTRA_M = 0.001


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A plan and how it was obtained (see module docs for ``status``).

    Attributes:
        status, message: the outcome and, unless ok, what was wrong.
        trajectory: the human-arm joint trajectory (None for solver_failed / invalid_input).
        q_bar_rad, alpha: Eq. 1's posture (7,) and weights (M, 7) of the plan [rad].
        n_components: M.
        rounds: Alg. 1's rounds (empty for a free plan).
        stop_rule: "r_tol", "s_max", "solver_failed", or "free" (the free motion passed the checks: no optimization).
        min_clearance_m: smallest link-obstacle distance on the 1 kHz check grid [m] (None without obstacles).
        clearance_per_obstacle_m: the same per obstacle, by name (or "obstacle_<i>").
        free_clearance_m: the same for Eq. 3's free motion (None without obstacles).
        endpoint_error_rad: max joint error at q0 and q_fin [rad].
        limit_excess_rad: how far the plan leaves the joint limits (0 when within) [rad].
        solve_time_s: wall time of the whole plan [s].
        boundary: "rest" or "free".
        refinements: extra solves that lifted a dip below the margin between the solver's samples
            (see :func:`refine_margin`).
        skipped_rounds: Alg. 1's rounds ruled out before solving (their family cannot clear the
            obstacles near the goal; :mod:`~hlrobot.planning.avoidance.goal_bound`).
    """

    status: PlanStatus
    message: str
    trajectory: JointTrajectory | None = None
    q_bar_rad: np.ndarray | None = None
    alpha: np.ndarray | None = None
    n_components: int = 0
    rounds: tuple[RoundResult, ...] = ()
    stop_rule: str = ""
    min_clearance_m: float | None = None
    clearance_per_obstacle_m: dict[str, float] = field(default_factory=dict)
    free_clearance_m: float | None = None
    endpoint_error_rad: float | None = None
    limit_excess_rad: float | None = None
    solve_time_s: float = 0.0
    boundary: str = ""
    refinements: tuple[SolveReport, ...] = ()
    skipped_rounds: tuple[SkippedRound, ...] = ()

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def summary(self) -> dict[str, Any]:
        """JSON-able diagnostics (no trajectory samples)."""
        return {
            "status": self.status,
            "message": self.message,
            "boundary": self.boundary,
            "components_enrolled": self.n_components,
            "stop_rule": self.stop_rule,
            "rounds": [
                {
                    "components": r.n_components,
                    "residual": r.solve.residual,
                    "improvement": None if not np.isfinite(r.improvement) else r.improvement,
                    "endpoint_error_rad": r.solve.endpoint_error_rad,
                    "clearance_m": _finite_or_none(r.solve.sampled_clearance_m),
                    "solver_status": r.solve.status,
                    "solver_message": r.solve.message,
                    "iterations": r.solve.iterations,
                    "evaluations": r.solve.evaluations,
                    "time_s": r.solve.time_s,
                    "limit_joints": list(r.solve.limit_joints),
                    "warm_start": r.warm_start,
                }
                for r in self.rounds
            ],
            "min_clearance_m": self.min_clearance_m,
            "clearance_per_obstacle_m": self.clearance_per_obstacle_m,
            "free_clearance_m": self.free_clearance_m,
            "endpoint_error_rad": self.endpoint_error_rad,
            "limit_excess_rad": self.limit_excess_rad,
            "solve_time_s": self.solve_time_s,
            "skipped_rounds": [
                {"components": r.n_components, "clearance_bound_m": r.bound.clearance_bound_m, "endpoint_tol_rad": r.bound.tol_rad}
                for r in self.skipped_rounds
            ],
            "margin_refinements": [
                {"clearance_m": _finite_or_none(r.sampled_clearance_m), "iterations": r.iterations, "time_s": r.time_s, "solver_status": r.status}
                for r in self.refinements
            ],
        }


def _finite_or_none(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def plan_task(
    task: TaskConfig,
    obstacles: Sequence[ObstacleConfig | Obstacle],
    basis: FpcBasis,
    human_model: ArmModel,
    cfg: PlannerConfig | None = None,
    links: Sequence[LinkCapsule] | None = None,
) -> PlanResult:
    """Plan ``task`` (postures in the human model's joint convention) around ``obstacles``.

    Args:
        task: q0, q_fin [rad] and duration [s].
        obstacles: obstacle configs or primitives, in the planning (= human model world) frame.
        basis: the fPC basis.
        human_model: the human arm (FK of the link frames, joint limits).
        cfg: planner settings (default ``PlannerConfig()``).
        links: the arm's capsules (default :func:`~hlrobot.planning.avoidance.arm_geometry.human_link_capsules`
            with ``cfg.link_radii_m``).
    """
    t0 = time.perf_counter()
    cfg = cfg or PlannerConfig()
    try:
        ctx = planning_context(task, obstacles, human_model, cfg, links)
        rest = RestBoundary(basis.space, cfg.rest_blend, cfg.rest_zero_acceleration) if cfg.boundary == "rest" else None
    except (ValueError, UnknownFrameError) as exc:
        return PlanResult("invalid_input", str(exc), solve_time_s=time.perf_counter() - t0, boundary=cfg.boundary)
    q0, qf, duration, obs, checker = ctx.q0, ctx.q_fin, ctx.duration_s, ctx.obstacles, ctx.checker
    clearance, settings, options, limits = ctx.clearance, ctx.settings, ctx.options, ctx.limits
    eq3 = plan_point_to_point(basis, q0, qf, duration, "closed_form", degenerate_tol=cfg.degenerate_tol,
                              boundary=cfg.boundary, rest_blend=cfg.rest_blend, rest_zero_acceleration=cfg.rest_zero_acceleration)
    free_check = checker.check(eq3.trajectory)
    if not obs or cfg.free_if_clear:
        free = plan_with_config(q0, qf, duration, cfg, basis)
        chk = free_check if cfg.point_to_point == "closed_form" else checker.check(free.trajectory)
        if chk.status == "ok":
            used = max((max(c) for c in free.components if c), default=0)
            return PlanResult(
                "ok", "", free.trajectory, free.q_bar_rad, free.alpha[:used], used, (), "free", chk.min_clearance_m, chk.per_obstacle_m,
                free_check.min_clearance_m, chk.endpoint_error_rad, chk.limit_excess_rad, time.perf_counter() - t0, cfg.boundary,
            )

    # Alg. 1 lines 5-9: M = 1 (or the component Eq. 3's fallback enrolled), weights from Eq. 3
    m_init = max(1, max((max(c) for c in eq3.components if c), default=1))
    s_max = max(m_init, min(cfg.max_components, basis.n_components))
    if any(not c for c in eq3.components):  # minimum-jerk fallback: not in Eq. 1's span, start from its projection
        param0 = fpc_parameterization(basis, m_init)
        x_init = (param0.with_rest(rest) if rest is not None else param0).fit(eq3.trajectory.coef)
    else:
        x_init = np.concatenate([eq3.q_bar_rad, eq3.alpha[:m_init].ravel()])
    inc = incremental_plan(basis, clearance, q0, qf, x_init, m_init, s_max, cfg.r_tol, settings, options, rest, limits, cfg.endpoint_tol_rad)
    elapsed = time.perf_counter() - t0
    chosen = inc.rounds[inc.chosen_round].solve
    if chosen.raised:
        return PlanResult(
            "solver_failed", chosen.message, None, None, None, inc.n_components, inc.rounds, inc.stop_rule,
            free_clearance_m=free_check.min_clearance_m, solve_time_s=elapsed, boundary=cfg.boundary, skipped_rounds=inc.skipped,
        )
    x, traj, chk, refinements = refine_margin(ctx, inc.param, inc.x)
    X = x.reshape(-1, N_JOINTS)
    return PlanResult(
        chk.status, chk.message, traj, X[0].copy(), X[1:].copy(), inc.n_components, inc.rounds, inc.stop_rule,
        chk.min_clearance_m, chk.per_obstacle_m, free_check.min_clearance_m, chk.endpoint_error_rad, chk.limit_excess_rad,
        time.perf_counter() - t0, cfg.boundary, refinements, inc.skipped,
    )


def refine_margin(
    ctx: "PlanningContext", param: SplineParameterization, x: np.ndarray
) -> tuple[np.ndarray, JointTrajectory, "TrajectoryCheck", tuple[SolveReport, ...]]:
    """Check the optimum ``x`` on the 1 kHz grid; if it dips below the margin between the
    solver's samples, solve again from ``x`` with the constraint raised by the dip (+1 mm).

    The solver's constraint is on a soft minimum over ``n_samples`` times, which is below the
    hard minimum there; between two samples the distance can still dip lower, by at most
    :func:`sampling_dip_m`. A dip larger than that and than ``MAX_REFINED_DIP_M`` is not a
    sampling effect, and is left to the checks.
    """
    traj = param.trajectory(x, ctx.duration_s)
    chk = ctx.checker.check(traj)
    reports: list[SolveReport] = []
    settings = ctx.settings
    for _ in range(MARGIN_REFINEMENTS):
        if chk.min_clearance_m is None:
            break
        dip = ctx.settings.margin_m - chk.min_clearance_m  # below the configured margin on the check grid
        if dip <= 0.0 or dip > max(MAX_REFINED_DIP_M, sampling_dip_m(ctx.clearance, traj, settings.n_samples)):
            break
        settings = dataclasses.replace(settings, margin_m=settings.margin_m + dip + REFINE_EXTRA_M)
        problem = AvoidanceProblem(param, ctx.clearance, ctx.q0, ctx.q_fin, settings, ctx.limits)
        rep = solve(problem, x, ctx.options)
        reports.append(rep)
        if rep.raised:
            break
        cand = param.trajectory(rep.x, ctx.duration_s)
        cand_chk = ctx.checker.check(cand)
        if cand_chk.status == "ok" or (cand_chk.min_clearance_m or -np.inf) > chk.min_clearance_m:
            x, traj, chk = rep.x, cand, cand_chk
    return x, traj, chk, tuple(reports)


def sampling_dip_m(clearance: ArmClearance, traj: JointTrajectory, n_samples: int) -> float:
    """How far the clearance of ``traj`` can dip between two neighbouring of ``n_samples``
    equally spaced times below the lower of their two values [m].

    A link's clearance to a convex obstacle changes by no more than its farther end moves, so
    between samples t_k and t_k+1 it stays above min(d_k, d_k+1) - L / 2, with L the longest
    path any link end travels from t_k to t_k+1 (measured on the 1 kHz check grid).
    """
    n = max(int(round(traj.duration_s * CHECK_RATE_HZ)) + 1, 201)
    a, b = clearance.segments(traj.q(np.linspace(0.0, traj.duration_s, n)))
    ends = np.concatenate([a, b], axis=1)  # (n, 2L, 3)
    path = np.concatenate([np.zeros((1, ends.shape[1])), np.cumsum(np.linalg.norm(np.diff(ends, axis=0), axis=2), axis=0)])
    idx = np.linspace(0.0, n - 1.0, n_samples)
    marks = np.stack([np.interp(idx, np.arange(n), path[:, e]) for e in range(ends.shape[1])])  # (2L, n_samples)
    return float(0.5 * np.diff(marks, axis=1).max())


@dataclass(frozen=True, eq=False)
class PlanningContext:
    """What every planner of a task needs: postures, obstacles, clearance model, settings, limits, checks."""

    q0: np.ndarray
    q_fin: np.ndarray
    duration_s: float
    obstacles: tuple[Obstacle, ...]
    clearance: ArmClearance
    settings: AvoidanceSettings
    options: SolverOptions
    limits: tuple[np.ndarray, np.ndarray]
    checker: "PlanChecker"


def planning_context(
    task: TaskConfig,
    obstacles: Sequence[ObstacleConfig | Obstacle],
    human_model: ArmModel,
    cfg: PlannerConfig,
    links: Sequence[LinkCapsule] | None = None,
) -> PlanningContext:
    """Validate the inputs and build the pieces; raises ValueError or UnknownFrameError naming the problem."""
    q0, qf, duration = _task_postures(task)
    if human_model.nq != N_JOINTS:
        raise ValueError(f"the human model has {human_model.nq} joints; the planner needs {N_JOINTS}")
    obs = tuple(o if isinstance(o, Obstacle) else obstacle_from_config(o) for o in obstacles)
    caps = tuple(links) if links is not None else human_link_capsules(human_model, cfg.link_radii_m)
    clearance = ArmClearance(human_model, caps, obs)
    settings = AvoidanceSettings(cfg.rho, cfg.clearance_margin_m, cfg.softmin_temperature_m, cfg.potential_floor_m, cfg.n_samples)
    options = SolverOptions(cfg.max_iterations, cfg.solver_tol, 1e-8, cfg.solver_tol)
    limits = (human_model.limits.q_min_rad, human_model.limits.q_max_rad)
    _check_in_limits(q0, "q0_rad", limits)
    _check_in_limits(qf, "q_fin_rad", limits)
    checker = PlanChecker(clearance, obs, limits, q0, qf, cfg.clearance_margin_m, cfg.endpoint_tol_rad)
    return PlanningContext(q0, qf, duration, obs, clearance, settings, options, limits, checker)


def _task_postures(task: TaskConfig) -> tuple[np.ndarray, np.ndarray, float]:
    q0 = np.asarray(task.q0_rad, dtype=float)
    qf = np.asarray(task.q_fin_rad, dtype=float)
    for name, q in (("q0_rad", q0), ("q_fin_rad", qf)):
        if q.shape != (N_JOINTS,) or not np.isfinite(q).all():
            raise ValueError(f"task {name}: expected {N_JOINTS} finite joint angles [rad]; got {q.tolist()}")
    if not (np.isfinite(task.duration_s) and task.duration_s > 0.0):
        raise ValueError(f"task duration_s {task.duration_s!r} not allowed; allowed: a finite number > 0 [s]")
    return q0, qf, float(task.duration_s)


def _check_in_limits(q: np.ndarray, name: str, limits: tuple[np.ndarray, np.ndarray]) -> None:
    lo, hi = limits
    bad = np.flatnonzero((q < lo - LIMIT_CHECK_TOL_RAD) | (q > hi + LIMIT_CHECK_TOL_RAD))
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"task {name}: joint {j + 1} at {q[j]:.4f} rad is outside the human arm's limits "
            f"[{lo[j]:.4f}, {hi[j]:.4f}] rad (is the task in the model's joint convention?)"
        )


@dataclass(frozen=True)
class TrajectoryCheck:
    """What :class:`PlanChecker` found: status ok or infeasible, and the numbers behind it."""

    status: PlanStatus
    message: str
    min_clearance_m: float | None
    per_obstacle_m: dict[str, float]
    endpoint_error_rad: float
    limit_excess_rad: float


class PlanChecker:
    """The final checks of a trajectory on the 1 kHz grid (exact distances, limits, endpoints).

    Only the smallest distance to each obstacle matters, so the closest points are searched
    only on the link segments that may come within ``CHECK_EXACT_WITHIN_M`` of it (a bounding
    sphere test; the others take an upper bound, see
    :meth:`~hlrobot.planning.avoidance.obstacles.Obstacle.segment_distance`). Every one of those
    is at least that far, so a minimum below it is exact; an obstacle whose minimum is not is
    searched again within that minimum, which makes it exact too.
    """

    def __init__(
        self,
        clearance: ArmClearance,
        obstacles: Sequence[Obstacle],
        limits: tuple[np.ndarray, np.ndarray],
        q0: np.ndarray,
        qf: np.ndarray,
        margin_m: float,
        endpoint_tol_rad: float,
    ) -> None:
        self.clearance, self.obstacles, self.limits = clearance, list(obstacles), limits
        self.q0, self.qf, self.margin_m, self.endpoint_tol_rad = q0, qf, margin_m, endpoint_tol_rad

    def _distances(self, q: np.ndarray) -> np.ndarray:
        d = self.clearance.evaluate(q, jacobian=False, exact_within_m=CHECK_EXACT_WITHIN_M).distance_m
        for i, far in enumerate(d.reshape(len(d), -1).min(axis=1) >= CHECK_EXACT_WITHIN_M):
            if far:  # the bound may be attained by a segment that was not searched: search within it
                d[i] = self.clearance.evaluate(q, jacobian=False, exact_within_m=float(d[i].min()), only=(i,)).distance_m[0]
        return d

    def check(self, traj: JointTrajectory) -> TrajectoryCheck:
        n = max(int(round(traj.duration_s * CHECK_RATE_HZ)) + 1, 201)
        t = np.linspace(0.0, traj.duration_s, n)
        q = traj.q(t)
        lo, hi = self.limits
        excess = float(max(0.0, np.max(lo - q), np.max(q - hi)))
        end_err = float(max(np.abs(q[0] - self.q0).max(), np.abs(q[-1] - self.qf).max()))
        problems = []
        per: dict[str, float] = {}
        dmin = None
        if self.obstacles:
            d = self._distances(q)  # (O, N, L), each obstacle's minimum exact
            for i, o in enumerate(self.obstacles):
                per[o.name or f"obstacle_{i}"] = float(d[i].min())
            dmin = float(d.min())
            if dmin < self.margin_m:
                o = int(np.argmin(d.reshape(len(self.obstacles), -1).min(axis=1)))
                k = int(np.unravel_index(np.argmin(d[o]), d[o].shape)[0])
                problems.append(f"clearance {dmin:.4f} m < margin {self.margin_m:.4f} m (obstacle {self.obstacles[o].name or o!r} at t = {t[k]:.3f} s)")
        if excess > LIMIT_CHECK_TOL_RAD:
            problems.append(f"joint limits exceeded by {excess:.4f} rad")
        if end_err > self.endpoint_tol_rad:
            problems.append(f"endpoint error {end_err:.2e} rad > endpoint_tol_rad {self.endpoint_tol_rad:.2e}")
        if not np.isfinite(q).all():  # JointTrajectory refuses non-finite coefficients; belt and braces
            problems.append("non-finite joint angles")
        return TrajectoryCheck("infeasible" if problems else "ok", "; ".join(problems), dmin, per, end_err, excess)
