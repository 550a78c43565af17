"""Alg. 1: incremental enrollment of functional components with an interior-point solve per round.

    M <- M0 (1, or the highest component Eq. 3's degenerate-joint fallback used); r_0 <- inf
    x_in <- Eq. 3 (q_bar, alpha_1)                                    (lines 5-9)
    repeat:  x_opt <- InteriorPoint(x_in)                             (line 12)
             r_i <- Eq. 4's cost at x_opt                             (line 13)
             stop if r_{i-1} - r_i <= R_tol or M = S_max              (line 14)
             x_in <- [x_opt; alpha_{M+1} = 0]; M <- M + 1             (lines 17-19)

Line 14 as printed (r_i - r_{i-1} <= R_tol) would hold whenever a round improves the
residual, so it would always stop after the first round; what it means is "the last
enrollment improved the residual by no more than R_tol", implemented as r_{i-1} - r_i <= R_tol.
A new component enters with zero weight, so each round starts at the previous optimum
(same trajectory, same cost) and can only improve on it: the solve starts with a small barrier
and trust region (``SolverOptions.warm``), and should it still end above its start, the start is
the round's result (improvement 0, so R_tol stops the enrollment there).

One departure from line 17: the paper's cost has no hard clearance constraint, so its first
rounds stay close to Eq. 3's motion. Here the clearance is a constraint, and with few
components the only way to meet it may be to move the endpoints (M = 1 has exactly the 14
numbers the endpoints fix): such an optimum misses the goal by far more than
``endpoint_tol_rad`` and is a distorted motion to continue from (on the paper's T.1 it more
than doubles the hand's path). So a round whose optimum misses the goal hands the next
round Eq. 3's weights (lines 8-9) instead, the new component again at zero; a round that
reaches the goal hands on its optimum, as line 17 says. ``RoundResult.warm_start`` records
which.

The result: when R_tol stops the enrollment, the last component did not pay for itself, so
the round before it is returned (fewer components, the paper's reason to enroll
incrementally); at S_max, the last round. If the round so chosen failed (the solver raised,
its optimum violates the clearance constraint, or misses q0 or q_fin by more than
``endpoint_tol_rad``: the planner's final checks would refuse it), the best round is returned
instead: rounds that did not fail first, then the lowest residual. (On 100 random scenes, seed
0, three plans were refused for a goal missed by 2-4e-3 rad at M = 2 while the round with M = 3,
which R_tol judged not worth its component, reached the goal within 6e-4 rad.)

A round that would start from Eq. 3's weights is skipped when it provably cannot clear the
obstacles within ``endpoint_tol_rad`` of the goal (:mod:`~hlrobot.planning.avoidance.goal_bound`:
with M = 1 the endpoints fix the motion): its optimum would miss the goal or violate the
clearance, and the next round would start from Eq. 3 again, which it now does at once. On the
paper's T.1 that is the first round (Eq. 3 is 34 mm inside the can; within 1e-3 rad of the goal
the family keeps at best -28 mm): a third of the planning time. The last round Alg. 1 may run
(S_max) is never skipped, so the enrollment always solves at least one round.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from hlrobot.planning.avoidance.arm_geometry import ArmClearance
from hlrobot.planning.avoidance.goal_bound import GoalBound, goal_bound
from hlrobot.planning.avoidance.problem import AvoidanceProblem, AvoidanceSettings
from hlrobot.planning.basis.fpca import FpcBasis
from hlrobot.planning.avoidance.interior_point import SolveReport, SolverOptions, keep_start_if_worse, solve
from hlrobot.planning.basis.joint_convention import N_JOINTS
from hlrobot.planning.motion.parameterization import SplineParameterization, fpc_parameterization
from hlrobot.planning.motion.rest_boundary import RestBoundary

StopRule = Literal["r_tol", "s_max", "solver_failed"]
#: clearance constraint slack [m] within which a round counts as satisfying it (solver tolerance)
CONSTRAINT_TOL_M = 1e-6


@dataclass(frozen=True)
class RoundResult:
    """One round of Alg. 1: M components, the solve, and the residual improvement."""

    n_components: int
    solve: SolveReport
    improvement: float  # r_{i-1} - r_i (inf in the first round)
    warm_start: str = "eq3"  # "eq3" (lines 8-9) or "previous" (the previous round's optimum, line 17)


@dataclass(frozen=True)
class SkippedRound:
    """A round with M components not solved: its family cannot clear the obstacles near the goal."""

    n_components: int
    bound: GoalBound


@dataclass(frozen=True)
class IncrementalResult:
    """Alg. 1's outcome.

    Attributes:
        param: the parameterization (M components) of the chosen round.
        x: its optimum (flat [q_bar; alpha_1..alpha_M]).
        chosen_round: 0-based index into ``rounds``.
        rounds: every round.
        stop_rule: "r_tol", "s_max" or "solver_failed" (the solver raised in the last round).
        skipped: the rounds ruled out before solving (see module docs).
    """

    param: SplineParameterization
    x: np.ndarray
    chosen_round: int
    rounds: tuple[RoundResult, ...]
    stop_rule: StopRule
    skipped: tuple[SkippedRound, ...] = ()

    @property
    def n_components(self) -> int:
        return self.rounds[self.chosen_round].n_components

    @property
    def q_bar_rad(self) -> np.ndarray:
        return self.x.reshape(-1, N_JOINTS)[0]

    @property
    def alpha(self) -> np.ndarray:
        """(M, 7) weights of S_1..S_M [rad]."""
        return self.x.reshape(-1, N_JOINTS)[1:]


def incremental_plan(
    basis: FpcBasis,
    clearance: ArmClearance,
    q0_rad: np.ndarray,
    q_fin_rad: np.ndarray,
    x_init: np.ndarray,
    m_init: int,
    s_max: int,
    r_tol: float,
    settings: AvoidanceSettings,
    options: SolverOptions,
    rest: RestBoundary | None = None,
    q_limits_rad: tuple[np.ndarray, np.ndarray] | None = None,
    endpoint_tol_rad: float = np.inf,
    skip_unreachable: bool = True,
) -> IncrementalResult:
    """Run Alg. 1 from ``x_init`` (flat, ``m_init`` components) up to ``s_max`` components.

    ``rest`` composes every round's Eq. 1 with the rest correction; ``q_limits_rad`` are the
    (lower, upper) joint limits [rad]; a round whose optimum misses q0 or q_fin by more than
    ``endpoint_tol_rad`` hands the next round ``x_init`` (see module docs); ``skip_unreachable``
    skips the rounds from ``x_init`` that cannot reach the goal within it (False: solve them).
    """
    if not 1 <= m_init <= s_max <= basis.n_components:
        raise ValueError(f"need 1 <= m_init ({m_init}) <= s_max ({s_max}) <= the basis's K ({basis.n_components})")
    if not r_tol >= 0.0:
        raise ValueError(f"r_tol {r_tol!r} not allowed; allowed: >= 0")
    x_init = np.asarray(x_init, dtype=float)
    x = x_init
    if x.shape != ((m_init + 1) * N_JOINTS,):
        raise ValueError(f"x_init: shape {x.shape}, expected ({(m_init + 1) * N_JOINTS},) for {m_init} components")
    rounds: list[RoundResult] = []
    skipped: list[SkippedRound] = []
    params: list[SplineParameterization] = []
    r_prev = np.inf
    m = m_init
    stop: StopRule = "s_max"
    warm = "eq3"
    while True:
        param = fpc_parameterization(basis, m)
        if rest is not None:
            param = param.with_rest(rest)
        problem = AvoidanceProblem(param, clearance, q0_rad, q_fin_rad, settings, q_limits_rad)
        if warm == "eq3" and skip_unreachable and m < s_max and np.isfinite(endpoint_tol_rad):
            bound = goal_bound(problem, endpoint_tol_rad)
            if bound is not None and bound.rules_out(settings.margin_m):
                skipped.append(SkippedRound(m, bound))
                x = np.concatenate([x_init, np.zeros((m + 1 - m_init) * N_JOINTS)])
                m += 1
                continue
        if warm == "previous":
            rep = keep_start_if_worse(problem, x, solve(problem, x, options.warm()), settings.margin_m, CONSTRAINT_TOL_M)
        else:
            rep = solve(problem, x, options)
        improvement = r_prev - rep.residual
        rounds.append(RoundResult(m, rep, improvement, warm))
        params.append(param)
        if rep.raised:
            stop = "solver_failed"
            break
        if improvement <= r_tol:
            stop = "r_tol"
            break
        if m >= s_max:
            stop = "s_max"
            break
        r_prev = rep.residual
        warm = "previous" if rep.endpoint_error_rad <= endpoint_tol_rad else "eq3"
        base = rep.x if warm == "previous" else np.concatenate([x_init, np.zeros((m - m_init) * N_JOINTS)])
        x = np.concatenate([base, np.zeros(N_JOINTS)])  # alpha_{M+1} enters with zero weight
        m += 1
    k = _choose(rounds, stop, settings.margin_m, endpoint_tol_rad)
    return IncrementalResult(params[k], rounds[k].solve.x, k, tuple(rounds), stop, tuple(skipped))


def _choose(rounds: list[RoundResult], stop: StopRule, margin_m: float, endpoint_tol_rad: float) -> int:
    """The round before an R_tol stop, else the last; the best one if that one failed (see module docs)."""
    def ok(i: int) -> bool:
        s = rounds[i].solve
        return not s.raised and s.clearance_m >= margin_m - CONSTRAINT_TOL_M and s.endpoint_error_rad <= endpoint_tol_rad

    k = len(rounds) - 2 if stop == "r_tol" and len(rounds) > 1 else len(rounds) - 1
    if ok(k):
        return k

    def key(i: int) -> tuple[bool, float, int]:
        s = rounds[i].solve
        return (not ok(i), s.residual if ok(i) else -s.clearance_m, -i)

    return min(range(len(rounds)), key=key)
