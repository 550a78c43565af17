"""goal_bound: the most clearance Eq. 3's family (M = 1) can have near the goal, an upper bound that rules out Alg. 1's first round."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hlrobot.config.planner import PlannerConfig
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.planning.avoidance.algorithm1 import incremental_plan
from hlrobot.planning.avoidance.arm_geometry import ArmClearance
from hlrobot.planning.avoidance.goal_bound import goal_bound
from hlrobot.planning.avoidance.interior_point import SolverOptions
from hlrobot.planning.avoidance.obstacles import Cylinder
from hlrobot.planning.avoidance.problem import AvoidanceProblem, AvoidanceSettings
from hlrobot.planning.basis.basis_io import default_basis
from hlrobot.planning.motion.parameterization import fpc_parameterization
from hlrobot.planning.motion.point_to_point import plan_point_to_point
from hlrobot.planning.motion.rest_boundary import RestBoundary
from hlrobot.planning.planner import plan_task
from stand_in_arm import LINKS, Q0, QF, TASK

SETTINGS = AvoidanceSettings(n_samples=41)


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("industrial")


@pytest.fixture(scope="module")
def basis():
    return default_basis()


def _scene(arm, basis, depth_m: float):
    """A can whose top is ``depth_m`` below the wrist's free path at mid-motion (negative: the path goes through it)."""
    free = plan_point_to_point(basis, Q0, QF, 2.0, boundary="rest").trajectory
    _, b = ArmClearance(arm, LINKS, []).segments(free.q(np.array([1.0])))
    return [Cylinder(b[0, 1] + np.array([0.0, 0.0, -0.1 - 0.05 - depth_m]), np.eye(3), "can", radius_m=0.1, length_m=0.2)]


def _problem(arm, basis, obstacles, m: int) -> AvoidanceProblem:
    param = fpc_parameterization(basis, m).with_rest(RestBoundary(basis.space))
    return AvoidanceProblem(param, ArmClearance(arm, LINKS, obstacles), Q0, QF, SETTINGS)


@pytest.mark.parametrize("depth_m", [-0.05, 0.0, 0.02, 0.1])
def test_no_motion_of_the_family_within_tol_of_the_goal_beats_the_bound(arm, basis, depth_m):
    prob = _problem(arm, basis, _scene(arm, basis, depth_m), 1)
    tol = 2e-3
    bound = goal_bound(prob, tol)
    assert bound is not None and bound.tol_rad == tol
    # the motions that end exactly at the goal +- tol: every vertex of the endpoint box and random points in it
    E = prob.ends.design.transpose(2, 1, 0)
    rhs = (np.stack([Q0, QF]) - prob.ends.offset).T
    rng = np.random.default_rng(7)
    best = -np.inf
    for k in range(300):
        e = tol * (rng.choice([-1.0, 1.0], (7, 2)) if k % 2 else rng.uniform(-1.0, 1.0, (7, 2)))
        x = np.einsum("jve,je->vj", np.linalg.inv(E), rhs + e).ravel()
        assert np.abs(prob.ends.values(x) - np.stack([Q0, QF])).max() <= tol * (1 + 1e-9)
        best = max(best, float(prob.evaluate(x).clearances.distance_m.min()))
    assert best <= bound.clearance_bound_m
    assert bound.clearance_bound_m - best < 0.02  # an upper bound that says something
    # tol = 0: the bound is Eq. 3's own sampled clearance
    x_goal = np.einsum("jve,je->vj", np.linalg.inv(E), rhs).ravel()
    d_goal = prob.clearance.evaluate(prob.samples.values(x_goal), jacobian=False).distance_m.min()
    assert goal_bound(prob, 0.0).clearance_bound_m == pytest.approx(d_goal, abs=1e-12)


def test_families_the_endpoints_do_not_fix_have_no_bound(arm, basis):
    obstacles = _scene(arm, basis, -0.05)
    assert goal_bound(_problem(arm, basis, obstacles, 2), 1e-3) is None
    assert goal_bound(_problem(arm, basis, [], 1), 1e-3) is None  # nothing to clear
    with pytest.raises(ValueError, match="tol_rad.*allowed"):
        goal_bound(_problem(arm, basis, obstacles, 1), -1.0)


def test_alg1_skips_the_ruled_out_round_and_returns_the_same_plan(arm, basis):
    """Through the can: M = 1 cannot clear it near the goal. Solving it anyway only hands round 2 Eq. 3 again."""
    obstacles = _scene(arm, basis, -0.05)
    cl = ArmClearance(arm, LINKS, obstacles)
    p2p = plan_point_to_point(basis, Q0, QF, 2.0, boundary="rest")
    x_init = np.concatenate([p2p.q_bar_rad, p2p.alpha[0]])
    rest = RestBoundary(basis.space)
    args = (basis, cl, Q0, QF, x_init, 1, 4, 1e-4, SETTINGS, SolverOptions(), rest, None, 1e-3)
    skipped = incremental_plan(*args)
    solved = incremental_plan(*args, skip_unreachable=False)
    assert [r.n_components for r in skipped.skipped] == [1] and skipped.skipped[0].bound.rules_out(SETTINGS.margin_m)
    assert solved.skipped == () and solved.rounds[0].n_components == 1
    assert solved.rounds[0].solve.endpoint_error_rad > 1e-3 and solved.rounds[1].warm_start == "eq3"  # what skipping spares
    assert [r.n_components for r in skipped.rounds] == [r.n_components for r in solved.rounds[1:]]
    np.testing.assert_allclose(skipped.x, solved.x, atol=1e-12)
    assert skipped.n_components == solved.n_components and skipped.stop_rule == solved.stop_rule


def test_the_last_round_is_solved_even_when_ruled_out(arm, basis):
    obstacles = _scene(arm, basis, -0.05)
    res = plan_task(TASK, obstacles, basis, arm, PlannerConfig(n_samples=41, max_components=1), LINKS)
    assert res.skipped_rounds == () and [r.n_components for r in res.rounds] == [1]
    assert res.status == "infeasible" and "endpoint error" in res.message
    res = plan_task(TASK, obstacles, basis, arm, dataclasses.replace(PlannerConfig(n_samples=41), max_components=3), LINKS)
    assert [r.n_components for r in res.skipped_rounds] == [1] and res.rounds[0].n_components == 2
    s = res.summary()["skipped_rounds"]
    assert s[0]["components"] == 1 and s[0]["clearance_bound_m"] < 0.03 and s[0]["endpoint_tol_rad"] == 1e-3
