"""Alg. 1 on a stand-in arm: gradients of the program, stop rules, warm starts, typed failures.

The arm is the LWR 4+ (any ArmModel with named frames works); the paper's human-arm scene is
tested in test_paper_scene.py.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hlrobot.config.planner import PlannerConfig
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.planning.avoidance import interior_point
from hlrobot.planning.avoidance.arm_geometry import ArmClearance, LinkCapsule
from hlrobot.planning.avoidance.problem import AvoidanceProblem, AvoidanceSettings
from hlrobot.planning.basis.basis_io import default_basis
from hlrobot.planning.avoidance.obstacles import Box, Cylinder, Sphere
from hlrobot.planning.motion.parameterization import bspline_parameterization, fpc_parameterization
from hlrobot.planning.planner import plan_task
from hlrobot.planning.motion.point_to_point import plan_point_to_point
from hlrobot.planning.motion.rest_boundary import RestBoundary
from hlrobot.planning.basis.spline_space import SplineSpace
from stand_in_arm import LINKS, Q0, QF, TASK

FAST = PlannerConfig(n_samples=41)


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("industrial")


@pytest.fixture(scope="module")
def basis():
    return default_basis()


@pytest.fixture(scope="module")
def obstacles(arm, basis):
    """A can across the wrist's free path at mid-motion and a crate under its first third."""
    free = plan_point_to_point(basis, Q0, QF, 2.0, boundary="rest").trajectory
    _, b = ArmClearance(arm, LINKS, []).segments(free.q(np.array([0.6, 1.0])))
    return [
        Cylinder(b[1, 2] + np.array([0.0, 0.0, -0.05]), np.eye(3), "can", radius_m=0.1, length_m=0.2),
        Box(b[0, 2] + np.array([0.0, 0.0, -0.25]), np.eye(3), "crate", size_m=(0.2, 0.3, 0.4)),
    ]


@pytest.mark.parametrize("which", ["fpc_rest", "bspline"])
def test_cost_and_constraint_gradients_match_finite_differences(arm, basis, which):
    # obstacles a few cm off the free path (inside a box or cylinder the sdf has kinks: subgradients only)
    free = plan_point_to_point(basis, Q0, QF, 2.0, boundary="rest").trajectory
    _, b = ArmClearance(arm, LINKS, []).segments(free.q(np.array([0.6, 1.0])))
    obstacles = [
        Cylinder(b[1, 2] + np.array([0.0, 0.0, 0.3]), np.eye(3), "can", radius_m=0.1, length_m=0.2),
        Box(b[0, 2] + np.array([0.0, 0.0, -0.4]), np.eye(3), "crate", size_m=(0.2, 0.3, 0.4)),
    ]
    if which == "fpc_rest":
        param = fpc_parameterization(basis, 2).with_rest(RestBoundary(basis.space))
        p2p = plan_point_to_point(basis, Q0, QF, 2.0)
        x = np.concatenate([p2p.q_bar_rad, p2p.alpha[0], 0.05 * np.ones(7)])
    else:
        space = SplineSpace(5, 12)
        param = bspline_parameterization(space)
        x = space.represent(lambda s: free.q(2.0 * s)).ravel()  # near the fPC plan's path
    prob = AvoidanceProblem(param, ArmClearance(arm, LINKS, obstacles), Q0, QF, AvoidanceSettings(rho=1e-3, n_samples=31))
    ev = prob.evaluate(x)
    assert 0.0 < ev.clearances.distance_m.min() < 0.2
    assert ev.constraint.shape == (len(obstacles) * len(LINKS),)
    eps = 1e-6
    g = np.empty_like(x)
    cj = np.empty_like(ev.constraint_jacobian)
    for i in range(len(x)):
        dx = np.zeros_like(x)
        dx[i] = eps
        plus, minus = prob.evaluate(x + dx), prob.evaluate(x - dx)
        g[i] = (plus.cost - minus.cost) / (2 * eps)
        cj[:, i] = (plus.constraint - minus.constraint) / (2 * eps)
    np.testing.assert_allclose(ev.gradient, g, rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(ev.constraint_jacobian, cj, rtol=1e-4, atol=1e-6)


def test_free_motion_collides_and_alg1_clears_it_stopping_by_r_tol(arm, basis, obstacles):
    res = plan_task(TASK, obstacles, basis, arm, FAST, LINKS)
    assert res.free_clearance_m < 0.0  # the free motion goes through the can
    assert res.status == "ok", res.message
    assert res.min_clearance_m >= FAST.clearance_margin_m
    assert res.stop_rule == "r_tol"
    r = [x.solve.residual for x in res.rounds]
    # M = 1 clears only by missing the goal (goal_bound rules it out): enrollment solves from M = 2, from Eq. 3
    assert [x.n_components for x in res.skipped_rounds] == [1] and res.rounds[0].warm_start == "eq3"
    assert [x.n_components for x in res.rounds] == list(range(2, len(r) + 2))
    # a round that starts at the previous optimum (which reached the goal) is never worse
    assert all(b.solve.residual <= a.solve.residual + 1e-12 for a, b in zip(res.rounds, res.rounds[1:]) if b.warm_start == "previous")
    assert res.rounds[-1].improvement <= FAST.r_tol < res.rounds[-2].improvement
    # the last enrollment did not pay for itself: the plan is the round before it
    assert res.n_components == res.rounds[-2].n_components
    assert res.endpoint_error_rad <= FAST.endpoint_tol_rad
    t = np.array([0.0, 2.0])
    np.testing.assert_allclose(res.trajectory.qd(t), 0.0, atol=1e-9)  # rest boundaries by construction
    s = res.summary()
    assert s["components_enrolled"] == res.n_components and len(s["rounds"]) == len(res.rounds)
    assert [x["components"] for x in s["skipped_rounds"]] == [1]


def test_alg1_stops_at_s_max(arm, basis, obstacles):
    res = plan_task(TASK, obstacles, basis, arm, dataclasses.replace(FAST, max_components=2, r_tol=0.0), LINKS)
    assert res.stop_rule == "s_max" and [x.n_components for x in res.skipped_rounds] == [1] and [x.n_components for x in res.rounds] == [2]
    assert res.n_components == 2 and res.alpha.shape == (2, 7)


def test_one_component_cannot_clear_without_missing_the_goal(arm, basis, obstacles):
    """M = 1 is Eq. 3's family: its 14 numbers are fixed by the endpoints, so clearing costs goal accuracy."""
    res = plan_task(TASK, obstacles, basis, arm, dataclasses.replace(FAST, max_components=1), LINKS)
    assert res.stop_rule == "s_max" and res.status == "infeasible"
    assert "endpoint error" in res.message and res.trajectory is not None
    assert np.isfinite(res.trajectory.coef).all()


def test_unclearable_obstacle_is_infeasible_with_the_trajectory_attached(arm, basis):
    # a ball around the shoulder: every posture penetrates it
    shoulder = arm.fk(Q0, "shoulder")[:3, 3]
    res = plan_task(TASK, [Sphere(shoulder, np.eye(3), "ball", radius_m=0.1)], basis, arm, dataclasses.replace(FAST, max_components=2), LINKS)
    assert res.status == "infeasible" and "clearance" in res.message
    assert res.trajectory is not None and res.min_clearance_m < 0.0


def test_invalid_inputs_are_typed(arm, basis, obstacles):
    bad = dataclasses.replace(TASK, q0_rad=(4.0, 0.6, 0.0, -1.2, 0.0, 0.5, 0.0))
    res = plan_task(bad, obstacles, basis, arm, FAST, LINKS)
    assert res.status == "invalid_input" and "outside" in res.message and res.trajectory is None
    res = plan_task(dataclasses.replace(TASK, q0_rad=(np.nan,) * 7), obstacles, basis, arm, FAST, LINKS)
    assert res.status == "invalid_input" and "finite" in res.message
    res = plan_task(TASK, obstacles, basis, arm, FAST, (LinkCapsule("shoulder", "hand", 0.05),))
    assert res.status == "invalid_input" and "unknown frame 'hand'" in res.message


def test_solver_exceptions_become_solver_failed(arm, basis, obstacles, monkeypatch):
    def broken(*args, **kwargs):
        raise np.linalg.LinAlgError("singular KKT matrix")

    monkeypatch.setattr(interior_point, "minimize", broken)
    res = plan_task(TASK, obstacles, basis, arm, FAST, LINKS)
    assert res.status == "solver_failed" and "singular KKT" in res.message
    assert res.trajectory is None and res.stop_rule == "solver_failed"


def test_without_obstacles_the_free_plan_is_returned(arm, basis):
    res = plan_task(TASK, [], basis, arm, FAST, LINKS)
    assert res.status == "ok" and res.stop_rule == "free" and res.rounds == ()
    ref = plan_point_to_point(basis, Q0, QF, 2.0, boundary="rest")
    np.testing.assert_allclose(res.trajectory.coef, ref.trajectory.coef)


def test_joint_limits_are_added_when_a_solve_leaves_them(arm, basis):
    param = fpc_parameterization(basis, 2).with_rest(RestBoundary(basis.space))
    p2p = plan_point_to_point(basis, Q0, QF, 2.0)
    x0 = np.concatenate([p2p.q_bar_rad, p2p.alpha[0], np.full(7, 0.4)])  # S2 adds overshoots
    clearance = ArmClearance(arm, LINKS, [])
    free = AvoidanceProblem(param, clearance, Q0, QF, AvoidanceSettings(n_samples=31))
    x_free = interior_point.solve(free, x0, interior_point.SolverOptions()).x
    q_free = free.samples.values(x_free)
    # a limit that the unconstrained optimum leaves, on the joint that overshoots its end postures most
    ends_hi, ends_lo = np.maximum(Q0, QF), np.minimum(Q0, QF)
    over_hi, over_lo = q_free.max(axis=0) - ends_hi, ends_lo - q_free.min(axis=0)
    j = int(np.argmax(np.maximum(over_hi, over_lo)))
    upper = over_hi[j] >= over_lo[j]
    lo, hi = arm.limits.q_min_rad.copy(), arm.limits.q_max_rad.copy()
    if upper:
        hi[j] = ends_hi[j] + 0.5 * over_hi[j]
    else:
        lo[j] = ends_lo[j] - 0.5 * over_lo[j]
    assert max(over_hi[j], over_lo[j]) > 0.02
    prob = AvoidanceProblem(param, clearance, Q0, QF, AvoidanceSettings(n_samples=31), (lo, hi))
    # the soft-min limit rows: values below the true margins, Jacobian by finite differences
    vals, rows = prob.limit_values(x_free, [j])
    assert vals[1] <= (hi[j] - q_free[:, j]).min() and vals[0] <= (q_free[:, j] - lo[j]).min()
    eps = 1e-6
    fd = np.stack([(prob.limit_values(x_free + eps * e, [j])[0] - prob.limit_values(x_free - eps * e, [j])[0]) / (2 * eps) for e in np.eye(len(x_free))], 1)
    np.testing.assert_allclose(rows, fd, atol=1e-6)
    rep = interior_point.solve(prob, x0, interior_point.SolverOptions())
    assert j in rep.limit_joints and not rep.raised and rep.status in (1, 2)
    q = prob.samples.values(rep.x)
    assert (q >= lo).all() and (q <= hi).all()
    assert rep.endpoint_error_rad < 1e-3



def test_a_warm_round_never_ends_above_its_start(arm, basis, obstacles):
    # the start of a warm round is the previous optimum: a solve that ends above it is replaced
    # by it (feasible, same cost), a better one is kept, an infeasible start keeps the solve
    res = plan_task(TASK, obstacles, basis, arm, FAST, LINKS)
    k = next(i for i, r in enumerate(res.rounds) if r.warm_start == "previous")
    param = fpc_parameterization(basis, res.rounds[k].n_components).with_rest(RestBoundary(basis.space, FAST.rest_blend))
    settings = AvoidanceSettings(FAST.rho, FAST.clearance_margin_m, FAST.softmin_temperature_m, FAST.potential_floor_m, FAST.n_samples)
    problem = AvoidanceProblem(param, ArmClearance(arm, LINKS, obstacles), Q0, QF, settings)
    start = np.concatenate([res.rounds[k - 1].solve.x, np.zeros(7)])
    r0 = problem.evaluate(start).cost
    done = res.rounds[k].solve
    worse = dataclasses.replace(done, residual=r0 * 2.0 + 1.0, x=done.x + 0.1)
    kept = interior_point.keep_start_if_worse(problem, start, worse, FAST.clearance_margin_m, 1e-6)
    np.testing.assert_array_equal(kept.x, start)
    assert kept.residual == pytest.approx(r0) and "kept the start" in kept.message
    better = dataclasses.replace(done, residual=r0 * 0.5)
    assert interior_point.keep_start_if_worse(problem, start, better, FAST.clearance_margin_m, 1e-6) is better
    inside = np.concatenate([plan_point_to_point(basis, Q0, QF, 2.0).q_bar_rad, np.zeros(7 * res.rounds[k].n_components)])
    assert problem.evaluate(inside).constraint.min() < FAST.clearance_margin_m  # a start through the can
    assert interior_point.keep_start_if_worse(problem, inside, worse, FAST.clearance_margin_m, 1e-6) is worse


def test_warm_options_start_with_a_small_barrier_and_trust_region():
    o = interior_point.SolverOptions()
    w = o.warm()
    assert w.initial_barrier_parameter == o.warm_barrier_parameter < o.initial_barrier_parameter
    assert w.initial_tr_radius == o.warm_tr_radius < o.initial_tr_radius
    with pytest.raises(ValueError, match="warm_tr_radius.*allowed"):
        interior_point.SolverOptions(warm_tr_radius=0.0)


def _report(residual: float, endpoint_error_rad: float, clearance_m: float, status: int = 1) -> interior_point.SolveReport:
    return interior_point.SolveReport(np.zeros(14), residual, endpoint_error_rad, clearance_m, clearance_m, status, "", 10, 10, 0.01, 0.0, ())


def test_a_chosen_round_that_misses_the_goal_counts_as_failed():
    """R_tol points at the round before the last; when that one misses the goal by more than endpoint_tol
    (the final checks would refuse it) and the last reaches it, the last is returned."""
    from hlrobot.planning.avoidance.algorithm1 import RoundResult, _choose

    rounds = [RoundResult(2, _report(3.5e-5, 2.4e-3, 0.0303), np.inf), RoundResult(3, _report(1.8e-5, 5.8e-4, 0.0317), 1.7e-5)]
    assert _choose(rounds, "r_tol", 0.03, 1e-3) == 1
    assert _choose(rounds, "r_tol", 0.03, np.inf) == 0  # no endpoint tolerance: Alg. 1's rule as printed
    assert _choose(rounds, "r_tol", 0.03, 3e-3) == 0  # both reach the goal: the round before the stop
    # neither reaches it: the lowest residual among those that clear (the final checks will say why)
    rounds[1] = RoundResult(3, _report(1.8e-5, 2.0e-3, 0.0317), 1.7e-5)
    assert _choose(rounds, "r_tol", 0.03, 1e-3) == 1
    rounds[1] = RoundResult(3, _report(1.8e-5, 5.8e-4, 0.0100), 1.7e-5)  # reaches the goal but not clear
    assert _choose(rounds, "r_tol", 0.03, 1e-3) == 0
