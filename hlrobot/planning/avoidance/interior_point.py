"""One interior-point solve of an :class:`~hlrobot.planning.avoidance.problem.AvoidanceProblem`.

The solver is scipy's ``trust-constr`` (a trust-region interior-point method for the
inequalities, Byrd-Omojokun SQP inside), with the analytic gradient and constraint
Jacobian and BFGS approximations of the Hessians.

Joint limits are enforced lazily: the human tasks rarely come near most limits, and every
constraint costs the interior-point method slack variables and work. So a solve starts with
the limit constraints (:meth:`~hlrobot.planning.avoidance.problem.AvoidanceProblem.limit_constraint`)
of the joints whose start trajectory comes within ``limit_band_rad`` of a limit only; if
its result leaves another joint's range at any sample, that joint's limits are added and
the solve is repeated (at most ``MAX_LIMIT_PASSES`` passes). A pass whose iterate leaves the
range of a joint without limit constraints by more than ``early_limit_excess_rad`` stops
there, as its result would (on the paper's T.1 the shoulder's first joint leaves its range at
the third iteration and ends 0.23 rad outside it at the 48th), unless it is the last pass.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import BFGS, minimize

from hlrobot.planning.avoidance.problem import AvoidanceProblem

MAX_LIMIT_PASSES = 3
#: how trust-constr factors the constraint Jacobian for its projections: scipy picks QR with
#: column pivoting for dense Jacobians and iteratively refines its projections; the SVD is as
#: exact for these dozen rows and cheaper (paper's T.1: 121 -> 107 ms, the same plan to 1e-12)
FACTORIZATION = "SVDFactorization"
#: joint-limit excess [rad] that counts as a violation (solver tolerance)
LIMIT_TOL_RAD = 1e-6


@dataclass(frozen=True)
class SolverOptions:
    """trust-constr's stopping rules (see scipy's documentation of ``gtol``, ``xtol``, ``barrier_tol``)."""

    max_iterations: int = 300
    gtol: float = 1e-5
    xtol: float = 1e-8
    barrier_tol: float = 1e-5
    #: scipy's default is 0.1; Eq. 4's cost is 1e-6..1e-1, and a barrier that large makes the
    #: method walk down many barrier subproblems (measured: 3-8x the iterations on the paper's T.1)
    initial_barrier_parameter: float = 0.01
    initial_tr_radius: float = 1.0
    #: joints whose start comes within this of a limit [rad] get their limit constraints from the first pass
    limit_band_rad: float = 0.2
    #: a warm start (Alg. 1's line 17: the previous round's optimum, the new component at zero) is
    #: a KKT point of the previous program already: a large barrier pulls it back into the interior
    #: and a unit trust region lets the first steps jump away from it, and the round then re-solves
    #: from scratch (measured on the paper's T.1: 77 iterations; with these, 23-27 and the same plan;
    #: on 50 random scenes 8 % fewer warm-round iterations, the same plans)
    warm_barrier_parameter: float = 1e-4
    warm_tr_radius: float = 0.1
    #: a pass stops early once an iterate leaves a joint's range by more than this [rad] (its limits
    #: are added and the solve restarted; see module docs)
    early_limit_excess_rad: float = 0.3

    def __post_init__(self) -> None:
        if not isinstance(self.max_iterations, (int, np.integer)) or self.max_iterations < 1:
            raise ValueError(f"max_iterations {self.max_iterations!r} not allowed; allowed: an integer >= 1")
        for key in ("gtol", "xtol", "barrier_tol", "initial_barrier_parameter", "initial_tr_radius", "limit_band_rad",
                    "warm_barrier_parameter", "warm_tr_radius", "early_limit_excess_rad"):
            v = getattr(self, key)
            if not (np.isfinite(v) and v > 0.0):
                raise ValueError(f"SolverOptions.{key} {v!r} not allowed; allowed: a number > 0")

    def warm(self) -> "SolverOptions":
        """These options for a solve that starts at the previous round's optimum."""
        return dataclasses.replace(self, initial_barrier_parameter=self.warm_barrier_parameter, initial_tr_radius=self.warm_tr_radius)


@dataclass(frozen=True)
class SolveReport:
    """What one solve did.

    Attributes:
        x: the solution (flat decision vector), or the start when the solver raised.
        residual: Eq. 4's cost at x.
        endpoint_error_rad: max |q(0) - q0|, |q(T) - q_fin| over joints at x [rad].
        clearance_m: smallest per-(obstacle, link) soft-min clearance at x [m] (inf without obstacles).
        sampled_clearance_m: smallest clearance over the solver's samples at x [m] (inf without obstacles).
        status: trust-constr's status (0 max iterations, 1 gtol, 2 xtol, 3 callback, 4 infeasible
            at termination), or -1 when it raised.
        message: its message (or the exception's).
        iterations, evaluations: solver iterations and distinct evaluations of the problem.
        time_s: wall time of the solve [s].
        constraint_violation: trust-constr's final constraint violation.
        limit_joints: the joints whose limits had to be added (0-based).
    """

    x: np.ndarray
    residual: float
    endpoint_error_rad: float
    clearance_m: float
    sampled_clearance_m: float
    status: int
    message: str
    iterations: int
    evaluations: int
    time_s: float
    constraint_violation: float
    limit_joints: tuple[int, ...]

    @property
    def raised(self) -> bool:
        return self.status < 0


def solve(problem: AvoidanceProblem, x0: np.ndarray, options: SolverOptions) -> SolveReport:
    """Minimize ``problem`` from ``x0`` (see module docs); never raises for a numerical failure."""
    t0 = time.perf_counter()
    start = np.asarray(x0, dtype=float).copy()
    x = start
    active = _near_limits(problem, start, options.limit_band_rad)
    status, message, nit, viol = -1, "", 0, np.nan
    for attempt in range(MAX_LIMIT_PASSES):
        cons = []
        if problem.n_clearance_constraints:
            cons.append(problem.clearance_constraint())
        lim = problem.limit_constraint(sorted(active))
        if lim is not None:
            cons.append(lim)
        try:
            # scipy's notes (SVD fallback for a rank-deficient constraint Jacobian, zero BFGS
            # updates on linear pieces) are expected here; the outcome is judged by the report
            with np.errstate(over="ignore", under="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                # every pass starts from x0: the previous pass's optimum lies outside the limits
                # just added, and the interior-point iterations recover poorly from there
                watch = None if attempt == MAX_LIMIT_PASSES - 1 else _LimitWatch(problem, active, options.early_limit_excess_rad)
                res = minimize(
                    problem.cost, start, jac=True, method="trust-constr", hess=BFGS(), constraints=cons, callback=watch,
                    options={"maxiter": int(options.max_iterations), "gtol": options.gtol, "xtol": options.xtol,
                             "barrier_tol": options.barrier_tol, "sparse_jacobian": False,
                             "initial_barrier_parameter": options.initial_barrier_parameter,
                             "initial_tr_radius": options.initial_tr_radius, "factorization_method": FACTORIZATION},
                )
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            status, message = -1, f"trust-constr raised {type(exc).__name__}: {exc}"
            break
        if not np.isfinite(res.x).all():
            status, message = -1, "trust-constr returned non-finite variables"
            break
        x, status, message = np.array(res.x), int(res.status), str(res.message)
        nit += int(res.nit)
        viol = float(res.constr_violation)
        over = _limit_violations(problem, x)
        if not over - active:
            break
        active |= over
    ev = problem.evaluate(x)
    return SolveReport(
        x=x,
        residual=ev.cost,
        endpoint_error_rad=float(np.abs(ev.endpoint_error).max()),
        clearance_m=float(ev.constraint.min()) if ev.constraint.size else float("inf"),
        sampled_clearance_m=float(ev.clearances.distance_m.min()) if ev.clearances.distance_m.size else float("inf"),
        status=status,
        message=message,
        iterations=nit,
        evaluations=problem.n_evaluations,
        time_s=time.perf_counter() - t0,
        constraint_violation=viol,
        limit_joints=tuple(sorted(active)),
    )


def keep_start_if_worse(problem: AvoidanceProblem, x0: np.ndarray, report: SolveReport, margin_m: float, tol_m: float) -> SolveReport:
    """``report``, or one at the start ``x0`` when x0 satisfies the clearance constraint and the
    solve ended above x0's cost (a warm start that the barrier pulled back into the interior and
    that converged there, at the barrier's optimum rather than below where it began)."""
    ev0 = problem.evaluate(np.asarray(x0, dtype=float))
    feasible0 = not ev0.constraint.size or float(ev0.constraint.min()) >= margin_m - tol_m
    if report.raised or not feasible0 or report.residual <= ev0.cost:
        return report
    return dataclasses.replace(
        report, x=np.array(x0, dtype=float), residual=ev0.cost, endpoint_error_rad=float(np.abs(ev0.endpoint_error).max()),
        clearance_m=float(ev0.constraint.min()) if ev0.constraint.size else float("inf"),
        sampled_clearance_m=float(ev0.clearances.distance_m.min()) if ev0.clearances.distance_m.size else float("inf"),
        message=report.message + f"; kept the start (the solve ended at {report.residual:.3e}, above its start)",
    )


class _LimitWatch:
    """trust-constr's callback: stop the pass once an iterate leaves the range of a joint outside
    ``active`` by more than ``excess_rad``."""

    def __init__(self, problem: AvoidanceProblem, active: set[int], excess_rad: float) -> None:
        self.problem, self.excess_rad = problem, excess_rad
        self.watched = None if problem.q_limits is None else np.array([j not in active for j in range(problem.q_limits[0].size)])

    def __call__(self, intermediate_result) -> None:  # type: ignore[no-untyped-def]
        if self.watched is None or not self.watched.any():
            return
        lo, hi = (np.asarray(v, dtype=float) for v in self.problem.q_limits)  # type: ignore[union-attr]
        q = self.problem.samples.values(np.asarray(intermediate_result.x, dtype=float))
        excess = np.maximum(q - hi, lo - q).max(axis=0)
        if (excess[self.watched] > self.excess_rad).any():
            raise StopIteration


def _near_limits(problem: AvoidanceProblem, x: np.ndarray, band_rad: float) -> set[int]:
    if problem.q_limits is None:
        return set()
    lo, hi = problem.q_limits
    q = problem.samples.values(x)
    near = (q < np.asarray(lo) + band_rad) | (q > np.asarray(hi) - band_rad)
    return set(np.flatnonzero(near.any(axis=0)).tolist())


def _limit_violations(problem: AvoidanceProblem, x: np.ndarray) -> set[int]:
    if problem.q_limits is None:
        return set()
    lo, hi = problem.q_limits
    q = problem.samples.values(x)
    bad = (q < np.asarray(lo) - LIMIT_TOL_RAD) | (q > np.asarray(hi) + LIMIT_TOL_RAD)
    return set(np.flatnonzero(bad.any(axis=0)).tolist())
