"""The paper's tasks (Table I) and its two-obstacle scene (Sec. IV) with the human arm model.

- the free closed-form motion of T.1 runs into the obstacles (so the obstacle term matters);
- T.1-T.4 all plan clear of both obstacles by the margin, at rest at both ends, reaching the goal;
- Alg. 1 stops by R_tol or at S_max, as specified.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import REPO

human_arm = pytest.importorskip("hlrobot.model.human_arm", reason="the human arm model is not in this checkout yet")

from hlrobot.planning.avoidance.obstacles import Box, Cylinder, obstacle_from_config  # noqa: E402
from hlrobot.planning.planner import CHECK_RATE_HZ, plan_task, planning_context, sampling_dip_m  # noqa: E402
from hlrobot.planning.motion.point_to_point import plan_point_to_point  # noqa: E402
from hlrobot.planning.task_setup import load_planning_inputs  # noqa: E402

TASKS = ("T1", "T2", "T3", "T4")


@pytest.fixture(scope="module")
def inputs():
    inp = load_planning_inputs(REPO / "configs" / "sim.yaml")
    # modest sample counts keep the test fast; the final checks still run on the 1 kHz grid
    return dataclasses.replace(inp, planner=dataclasses.replace(inp.planner, n_samples=61))


@pytest.fixture(scope="module")
def plans(inputs):
    return {name: plan_task(inputs.task(name), inputs.scene("paper"), inputs.basis, inputs.human_model, inputs.planner) for name in TASKS}


@pytest.fixture(scope="module")
def alg1_plans(inputs):
    """The paper's procedure: Alg. 1 even where the free motion is clear already."""
    cfg = dataclasses.replace(inputs.planner, free_if_clear=False)
    return {name: plan_task(inputs.task(name), inputs.scene("paper"), inputs.basis, inputs.human_model, cfg) for name in TASKS}


def test_scene_is_the_papers_two_obstacles(inputs):
    obs = [obstacle_from_config(o) for o in inputs.scene("paper")]
    kinds = sorted(type(o).__name__ for o in obs)
    assert kinds == ["Box", "Cylinder"]
    cyl = next(o for o in obs if isinstance(o, Cylinder))
    box = next(o for o in obs if isinstance(o, Box))
    # "20x30 cm cylinder - height equal to 20": diameter 0.30, height 0.20; box 0.20 x 0.30 footprint, 0.40 high
    assert cyl.radius_m == pytest.approx(0.15) and cyl.length_m == pytest.approx(0.20)
    assert sorted(box.size_m) == pytest.approx([0.20, 0.30, 0.40]) and box.size_m[2] == pytest.approx(0.40)
    # both stand on one table top
    assert cyl.center_m[2] - cyl.length_m / 2 == pytest.approx(box.center_m[2] - box.size_m[2] / 2)
    # 10 cm between their facing sides (the text's "approx. 10 cm"): from the cylinder's axis to
    # the box's side, less the radius; the centres 40 cm apart
    axis_point = np.array([cyl.center_m[0], cyl.center_m[1], box.center_m[2]])
    gap = float(box.signed_distance(axis_point)[0]) - cyl.radius_m
    assert gap == pytest.approx(0.10, abs=0.005)
    assert np.linalg.norm(box.center_m[:2] - cyl.center_m[:2]) == pytest.approx(0.40, abs=0.005)


def test_free_t1_collides(inputs):
    task = inputs.task("T1")
    ctx = planning_context(task, inputs.scene("paper"), inputs.human_model, inputs.planner)
    for boundary in ("free", "rest"):
        free = plan_point_to_point(inputs.basis, ctx.q0, ctx.q_fin, ctx.duration_s, boundary=boundary).trajectory
        check = ctx.checker.check(free)
        assert check.min_clearance_m < 0.0, f"free T.1 ({boundary}) clears the scene by {check.min_clearance_m:.3f} m"


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("procedure", ["default", "always_alg1"])
def test_paper_tasks_plan_clear(plans, alg1_plans, inputs, name, procedure):
    res = (plans if procedure == "default" else alg1_plans)[name]
    cfg = inputs.planner
    assert res.status == "ok", f"{name}: {res.message}"
    assert res.min_clearance_m >= cfg.clearance_margin_m
    assert res.endpoint_error_rad <= cfg.endpoint_tol_rad
    assert res.limit_excess_rad == 0.0
    np.testing.assert_allclose(res.trajectory.qd(np.array([0.0, res.trajectory.duration_s])), 0.0, atol=1e-9)
    if res.stop_rule == "free":  # the free motion passed every check (free_if_clear)
        assert procedure == "default" and res.free_clearance_m >= cfg.clearance_margin_m and res.rounds == ()
        return
    # Alg. 1's stop rules: R_tol (the last enrollment improved the residual by <= R_tol) or M = S_max
    assert res.stop_rule in ("r_tol", "s_max")
    last = res.rounds[-1]
    if res.stop_rule == "r_tol":
        assert last.improvement <= cfg.r_tol
        assert all(r.improvement > cfg.r_tol for r in res.rounds[:-1])
        assert res.n_components == max(1, last.n_components - 1)  # the round before the insignificant one
    else:
        assert last.n_components == min(cfg.max_components, inputs.basis.n_components)
        assert all(r.improvement > cfg.r_tol for r in res.rounds)


def test_t1_needs_more_than_one_component(plans):
    res = plans["T1"]
    assert res.free_clearance_m < 0.0 and res.n_components >= 2 and len(res.rounds) >= 2


@pytest.mark.parametrize("n_samples", [21, 41])
def test_coarse_samples_still_give_clear_plans(inputs, n_samples):
    """The solver constrains a soft minimum over its samples; between them the distance can dip
    below the margin: the 1 kHz check catches it and a re-solve lifts it (refine_margin)."""
    cfg = dataclasses.replace(inputs.planner, n_samples=n_samples)
    res = plan_task(inputs.task("T1"), inputs.scene("paper"), inputs.basis, inputs.human_model, cfg)
    assert res.status == "ok", res.message
    assert res.min_clearance_m >= cfg.clearance_margin_m
    for r in res.refinements:
        assert not r.raised


@pytest.mark.parametrize("n_samples", [11, 21, 101])
def test_between_samples_the_clearance_dips_no_further_than_sampling_dip_m(inputs, n_samples):
    """What refine_margin relies on to tell a sampling dip from a violation: on the 1 kHz grid, between
    two neighbouring solver samples the clearance stays above the lower of their two values minus the bound."""
    for name in inputs.tasks:
        ctx = planning_context(inputs.task(name), inputs.scene("paper"), inputs.human_model, inputs.planner)
        traj = plan_point_to_point(inputs.basis, ctx.q0, ctx.q_fin, ctx.duration_s, boundary="rest").trajectory
        dip = sampling_dip_m(ctx.clearance, traj, n_samples)
        assert 0.0 < dip < 0.5
        n = max(int(round(traj.duration_s * CHECK_RATE_HZ)) + 1, 201)
        d = ctx.clearance.evaluate(traj.q(np.linspace(0.0, traj.duration_s, n)), jacobian=False).distance_m  # (O, n, L)
        k = np.round(np.linspace(0.0, n - 1.0, n_samples)).astype(int)
        worst = 0.0
        for lo, hi in zip(k[:-1], k[1:]):
            ends = np.minimum(d[:, lo], d[:, hi])  # (O, L)
            between = d[:, lo : hi + 1].min(axis=1)
            worst = max(worst, float((ends - between).max()))
        assert worst <= dip + 1e-9, name
        if n_samples == 11 and name == "T1":  # T.1's free motion crosses both obstacles: 42 of at most 70 mm
            assert worst > 0.3 * dip


def test_a_pass_that_leaves_a_joint_range_stops_early_and_ends_with_the_same_plan(inputs):
    """T.1's first solved round: the shoulder's first joint leaves its range at the third iteration
    and ends 0.23 rad outside it; stopping that pass there and restarting with its limits gives the
    same optimum as running the pass out (the restarted pass is the same solve)."""
    from hlrobot.planning.avoidance import interior_point
    from hlrobot.planning import planner as planner_module

    task, scene = inputs.task("T1"), inputs.scene("paper")
    cfg = dataclasses.replace(inputs.planner, n_samples=101)  # the shipped setting
    original = planner_module.planning_context
    results = {}
    for excess in (interior_point.SolverOptions().early_limit_excess_rad, 1e9):
        def context(*a, excess=excess, **k):  # type: ignore[no-untyped-def]
            ctx = original(*a, **k)
            return dataclasses.replace(ctx, options=dataclasses.replace(ctx.options, early_limit_excess_rad=excess))
        planner_module.planning_context = context
        try:
            results[excess] = plan_task(task, scene, inputs.basis, inputs.human_model, cfg)
        finally:
            planner_module.planning_context = original
    early, full = results.values()
    assert early.status == full.status == "ok"
    assert early.rounds[0].solve.limit_joints == full.rounds[0].solve.limit_joints == (0,)
    assert early.rounds[0].solve.iterations < full.rounds[0].solve.iterations - 20
    np.testing.assert_allclose(early.trajectory.coef, full.trajectory.coef, atol=1e-9)
    with pytest.raises(ValueError, match="early_limit_excess_rad.*allowed"):
        interior_point.SolverOptions(early_limit_excess_rad=0.0)


def test_the_final_check_reports_each_obstacles_exact_minimum(inputs):
    """PlanChecker searches closest points only near each obstacle; its minima are the exhaustive search's."""
    from hlrobot.config.tasks import ObstacleConfig
    from hlrobot.planning.planner import CHECK_EXACT_WITHIN_M

    rng = np.random.default_rng(4)
    for name in inputs.tasks:
        base = planning_context(inputs.task(name), [], inputs.human_model, inputs.planner)
        traj = plan_point_to_point(inputs.basis, base.q0, base.q_fin, base.duration_s, boundary="rest").trajectory
        hand = base.clearance.segments(traj.q(np.array([0.5 * traj.duration_s])))[1][0, -1]
        scene = []
        for k, offset in enumerate([0.0, 0.05, 0.12, 0.6, 2.5]):  # through the arm, near, about the band, far, very far
            kind = ("sphere", "box", "cylinder")[k % 3]
            size = {"sphere": {"radius_m": 0.05}, "box": {"size_m": (0.1, 0.08, 0.12)}, "cylinder": {"radius_m": 0.04, "length_m": 0.1}}[kind]
            center = hand + (offset + 0.06) * rng.normal(size=3) / np.sqrt(3.0) if offset else hand
            scene.append(ObstacleConfig(kind=kind, center_m=tuple(center), name=f"o{k}", **size))
        ctx = planning_context(inputs.task(name), scene, inputs.human_model, inputs.planner)
        chk = ctx.checker.check(traj)
        q = traj.q(np.linspace(0.0, traj.duration_s, max(int(round(traj.duration_s * 1000.0)) + 1, 201)))
        exact = ctx.clearance.evaluate(q, jacobian=False).distance_m
        for i, o in enumerate(scene):
            assert chk.per_obstacle_m[o.name] == pytest.approx(float(exact[i].min()), abs=1e-9), (name, o.name)
        assert max(chk.per_obstacle_m.values()) > CHECK_EXACT_WITHIN_M  # some obstacle took the second search
        assert chk.min_clearance_m == pytest.approx(float(exact.min()), abs=1e-9)
