"""Can a round of Alg. 1 clear the obstacles without missing the goal? An exact bound.

With M = 1, Eq. 1 has two numbers per joint (q_bar_j, alpha_1j) and the two endpoint values
q_j(0), q_j(1) fix them: every motion of the family is determined by where it starts and
ends. Eq. 3's motion is the one that ends exactly at q0 and q_fin, and any other one that
ends within ``tol`` of them differs from it at sample k, joint j, by at most

    beta_kj = tol * sum_i |(d_kj^T E_j^-1)_i|        (E_j: joint j's 2 x 2 endpoint map,
                                                      d_kj: its row at sample k)

A joint step moves a link end at most its reach bound per radian
(:meth:`~hlrobot.planning.avoidance.arm_geometry.ArmClearance.link_reach_bounds_m`), so a
link's clearance at sample k can rise at most D_kl = max over its ends of sum_j R_j beta_kj
above Eq. 3's. If for some obstacle, sample and link Eq. 3's clearance plus D_kl stays below
the margin, no motion of the family within ``tol`` of the goal meets the clearance
constraint (which holds the soft minimum over samples, itself below every sample): the
round's optimum would miss the goal by more than ``tol`` or violate the constraint, and
Alg. 1 would not continue from it either way (:mod:`~hlrobot.planning.avoidance.algorithm1`).

Families with more numbers per joint than endpoint values have directions that leave the
endpoints alone: no bound, the round is solved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hlrobot.planning.avoidance.problem import AvoidanceProblem

#: distance error [m] allowed for the golden-section search of box and cylinder distances
SEARCH_TOL_M = 1e-6


@dataclass(frozen=True)
class GoalBound:
    """The most clearance a round's family can have within ``tol_rad`` of the goal.

    Attributes:
        clearance_bound_m: an upper bound of the smallest sampled clearance of every motion of
            the family that ends within ``tol_rad`` of q0 and q_fin [m].
        tol_rad: the endpoint tolerance it holds for [rad].
    """

    clearance_bound_m: float
    tol_rad: float

    def rules_out(self, margin_m: float) -> bool:
        """True when no such motion can keep ``margin_m`` at every sample."""
        return self.clearance_bound_m + SEARCH_TOL_M < margin_m


def goal_bound(problem: AvoidanceProblem, tol_rad: float) -> GoalBound | None:
    """The bound for ``problem``'s family (see module docs), or None when the endpoints do not
    determine its motions (more than two numbers per joint, or a singular endpoint map)."""
    if not (np.isfinite(tol_rad) and tol_rad >= 0.0):
        raise ValueError(f"tol_rad {tol_rad!r} not allowed; allowed: a number >= 0 [rad]")
    ends, samples = problem.ends, problem.samples
    if ends.design.shape[0] != 2 or problem.n_clearance_constraints == 0:
        return None
    E = ends.design.transpose(2, 1, 0)  # (7, 2 ends, 2 vars)
    if np.any(np.abs(np.linalg.det(E)) < 1e-9 * np.abs(E).max(axis=(1, 2)) ** 2):
        return None
    Einv = np.linalg.inv(E)  # (7, vars, ends)
    rhs = (np.stack([problem.q0, problem.q_fin]) - ends.offset).T  # (7, 2): the endpoint values the variables must produce
    X = np.einsum("jve,je->vj", Einv, rhs)  # the family's motion that ends exactly at the goal
    q = samples.values(X.ravel())
    sens = np.einsum("vkj,jve->kje", samples.design, Einv)  # (N, 7, ends): d q_kj / d endpoint value
    beta = tol_rad * np.abs(sens).sum(axis=2)  # (N, 7) [rad]
    reach = problem.clearance.link_reach_bounds_m()  # (L, 2, 7) [m/rad]
    rise = np.einsum("lej,kj->kle", reach, beta).max(axis=2)  # (N, L) [m]
    d = problem.clearance.evaluate(q, jacobian=False).distance_m  # (O, N, L) exact
    return GoalBound(float((d + rise[None]).min()), float(tol_rad))
