"""Obstacle primitives: signed distances vs analytic values and brute force, gradients vs finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.config.tasks import ObstacleConfig
from hlrobot.geometry.so3 import rpy_to_matrix
from hlrobot.planning.avoidance.obstacles import Box, Capsule, Cylinder, Obstacle, Sphere, obstacle_from_config

ROT = rpy_to_matrix([0.3, -0.2, 0.7])
CENTER = np.array([0.1, -0.2, 0.3])


def shapes() -> list[Obstacle]:
    return [
        Sphere(CENTER, ROT, "s", radius_m=0.1),
        Capsule(CENTER, ROT, "c", radius_m=0.08, length_m=0.3),
        Cylinder(CENTER, ROT, "cy", radius_m=0.1, length_m=0.2),
        Box(CENTER, ROT, "b", size_m=(0.2, 0.3, 0.4)),
    ]


def local(p: np.ndarray) -> np.ndarray:
    return CENTER + p @ ROT.T


def test_point_distances_match_analytic_values():
    s, c, cy, b = shapes()
    # outside along local axes, on a face, inside at the centre
    assert s.signed_distance(local(np.array([0.3, 0.0, 0.0])))[0] == pytest.approx(0.2)
    assert s.signed_distance(CENTER)[0] == pytest.approx(-0.1)
    assert c.signed_distance(local(np.array([0.0, 0.0, 0.35])))[0] == pytest.approx(0.2 - 0.08)
    assert c.signed_distance(local(np.array([0.2, 0.0, 0.1])))[0] == pytest.approx(0.12)
    assert cy.signed_distance(local(np.array([0.0, 0.0, 0.3])))[0] == pytest.approx(0.2)
    assert cy.signed_distance(local(np.array([0.13, 0.0, 0.14])))[0] == pytest.approx(0.05)  # corner: hypot(0.03, 0.04)
    assert cy.signed_distance(CENTER)[0] == pytest.approx(-0.1)
    assert b.signed_distance(local(np.array([0.2, 0.0, 0.0])))[0] == pytest.approx(0.1)
    assert b.signed_distance(local(np.array([0.13, 0.19, 0.0])))[0] == pytest.approx(0.05)  # edge: hypot(0.03, 0.04)
    assert b.signed_distance(local(np.array([0.05, 0.0, 0.0])))[0] == pytest.approx(-0.05)


@pytest.mark.parametrize("obs", shapes(), ids=lambda o: o.kind)
def test_point_gradient_matches_finite_differences(obs):
    rng = np.random.default_rng(3)
    p = CENTER + rng.normal(size=(400, 3)) * 0.2
    d, g = obs.signed_distance(p)
    eps = 1e-6
    fd = np.stack([(obs.signed_distance(p + eps * e)[0] - obs.signed_distance(p - eps * e)[0]) / (2 * eps) for e in np.eye(3)], -1)
    # kinks (inside a box, the medial surface of a cylinder) are measure zero: all random points are smooth
    np.testing.assert_allclose(g, fd, atol=1e-6)
    outside = d > 0
    np.testing.assert_allclose(np.linalg.norm(g[outside], axis=1), 1.0, atol=1e-9)
    assert (d < 0).any() and outside.any()


@pytest.mark.parametrize("obs", shapes(), ids=lambda o: o.kind)
def test_segment_distance_is_the_minimum_along_the_segment(obs):
    rng = np.random.default_rng(4)
    a = CENTER + rng.normal(size=(200, 3)) * 0.25
    b = CENTER + rng.normal(size=(200, 3)) * 0.25
    sd = obs.segment_distance(a, b)
    u = np.linspace(0.0, 1.0, 4001)
    brute = obs.signed_distance(a[:, None] + u[None, :, None] * (b - a)[:, None])[0].min(axis=1)
    # never above the brute-force minimum (beyond the search tolerance), never far below (grid 2.5e-4)
    assert (sd.distance_m - brute).max() < 2e-6
    assert (brute - sd.distance_m).max() < 2e-4
    d_at_u, g_at_u = obs.signed_distance(a + sd.u[:, None] * (b - a))
    np.testing.assert_allclose(sd.distance_m, d_at_u)
    np.testing.assert_allclose(sd.gradient, g_at_u)


def _fd_segment_gradients(obs, a, b, within):
    eps = 1e-6
    fa, fb = np.empty_like(a), np.empty_like(b)
    for i, e in enumerate(np.eye(3)):
        fa[:, i] = (obs.segment_distance(a + eps * e, b, within).distance_m - obs.segment_distance(a - eps * e, b, within).distance_m) / (2 * eps)
        fb[:, i] = (obs.segment_distance(a, b + eps * e, within).distance_m - obs.segment_distance(a, b - eps * e, within).distance_m) / (2 * eps)
    return fa, fb


@pytest.mark.parametrize("obs", shapes(), ids=lambda o: o.kind)
def test_segment_distance_gradient_by_envelope_theorem(obs):
    """Outside the obstacle the sdf is C1 and the minimum along the segment unique: d(min) = (1 - u*) g da + u* g db."""
    rng = np.random.default_rng(5)
    a = CENTER + rng.normal(size=(200, 3)) * 0.3
    b = CENTER + rng.normal(size=(200, 3)) * 0.3
    keep = obs.segment_distance(a, b).distance_m > 0.01  # inside, the sdf of a box or cylinder has kinks: subgradients only
    a, b = a[keep][:60], b[keep][:60]
    sd = obs.segment_distance(a, b)
    np.testing.assert_allclose(sd.grad_a, (1.0 - sd.u)[:, None] * sd.gradient)
    np.testing.assert_allclose(sd.grad_b, sd.u[:, None] * sd.gradient)
    fa, fb = _fd_segment_gradients(obs, a, b, None)
    np.testing.assert_allclose(sd.grad_a, fa, atol=2e-4)
    np.testing.assert_allclose(sd.grad_b, fb, atol=2e-4)


@pytest.mark.parametrize("obs", shapes()[2:], ids=lambda o: o.kind)
def test_far_segment_gradients_follow_the_nearest_point_to_the_centre(obs):
    rng = np.random.default_rng(7)
    a = CENTER + rng.normal(size=(80, 3)) * 0.6
    b = a + rng.normal(size=(80, 3)) * 0.3
    sd = obs.segment_distance(a, b, exact_within_m=0.05)
    fa, fb = _fd_segment_gradients(obs, a, b, 0.05)
    ok = sd.distance_m > 0.2  # far from the switch to the exact search
    assert ok.sum() > 20
    np.testing.assert_allclose(sd.grad_a[ok], fa[ok], atol=1e-5)
    np.testing.assert_allclose(sd.grad_b[ok], fb[ok], atol=1e-5)


@pytest.mark.parametrize("obs", shapes(), ids=lambda o: o.kind)
def test_far_segments_take_an_upper_bound_and_near_ones_stay_exact(obs):
    rng = np.random.default_rng(6)
    a = CENTER + rng.normal(size=(400, 3)) * 0.5
    b = a + rng.normal(size=(400, 3)) * 0.2
    exact = obs.segment_distance(a, b).distance_m
    fast = obs.segment_distance(a, b, exact_within_m=0.1).distance_m
    assert (fast >= exact - 1e-9).all()
    near = exact < 0.1
    assert near.any() and (~near).any()
    np.testing.assert_allclose(fast[near], exact[near], atol=1e-12)


def test_segment_inside_and_degenerate_segments():
    s, c, cy, b = shapes()
    for obs in (s, c, cy, b):
        # a segment through the centre penetrates: distance minus the depth there
        sd = obs.segment_distance(local(np.array([-0.5, 0.0, 0.0])), local(np.array([0.5, 0.0, 0.0])))
        assert float(sd.distance_m) == pytest.approx(float(obs.signed_distance(CENTER)[0]), abs=1e-6)
        # a point-like segment is a point
        p = local(np.array([0.4, 0.1, -0.05]))
        assert float(obs.segment_distance(p, p).distance_m) == pytest.approx(float(obs.signed_distance(p)[0]), abs=1e-9)


def test_from_config_and_validation():
    box = obstacle_from_config(ObstacleConfig(kind="box", center_m=(0.4, 0.0, -0.2), size_m=(0.2, 0.3, 0.4), name="box"))
    assert isinstance(box, Box) and box.describe()["size_m"] == [0.2, 0.3, 0.4]
    cyl = obstacle_from_config(ObstacleConfig(kind="cylinder", center_m=(0.4, 0.0, -0.2), radius_m=0.1, length_m=0.2, rpy_rad=(0.0, 0.0, 0.3)))
    assert isinstance(cyl, Cylinder) and cyl.bounding_radius_m == pytest.approx(np.hypot(0.1, 0.1))
    with pytest.raises(ValueError, match="radius_m"):
        Sphere(CENTER, ROT, "bad", radius_m=-1.0)
    with pytest.raises(ValueError, match="rotation"):
        Box(CENTER, 2 * np.eye(3), "bad", size_m=(1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="center_m"):
        Box(np.array([np.nan, 0.0, 0.0]), np.eye(3), "bad", size_m=(1.0, 1.0, 1.0))


@pytest.mark.parametrize("obs", [o for o in shapes() if isinstance(o, (Box, Cylinder))], ids=lambda o: o.kind)
def test_the_compiled_search_finds_the_same_closest_points_as_its_numpy_definition(obs):
    """_segment_kernel.c runs the same golden-section steps as Obstacle._segment_argmin."""
    from hlrobot.planning.avoidance import obstacles as ob

    rng = np.random.default_rng(7)
    a = obs.center_m + rng.normal(size=(400, 3)) * 0.25
    b = a + rng.normal(size=(400, 3)) * 0.2
    b[:5] = a[:5]  # degenerate segments (points)
    a[5:10] = obs.center_m  # segments starting inside
    previous = ob.use_compiled_search(True)
    try:
        compiled = obs._segment_argmin(a, b)
        ob.use_compiled_search(False)
        reference = obs._segment_argmin(a, b)
    finally:
        ob.use_compiled_search(previous)
    np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12)
    assert ((compiled >= 0.0) & (compiled <= 1.0)).all()


@pytest.mark.parametrize("within", [None, 0.0, 0.05, 0.3])
def test_the_compiled_segment_distance_is_its_numpy_definition(within):
    """_segment_kernel.distance: the whole of segment_distance for boxes and cylinders (far and near, inside, degenerate)."""
    from hlrobot.planning.avoidance import obstacles as ob

    rng = np.random.default_rng(11)
    for obs in shapes()[2:]:
        a = obs.center_m + rng.normal(size=(6, 50, 3)) * 0.3
        b = a + rng.normal(size=(6, 50, 3)) * 0.2
        b[0, :5] = a[0, :5]  # degenerate segments (points)
        a[1, :10] = obs.center_m + rng.normal(size=(10, 3)) * 0.02  # segments starting inside
        previous = ob.use_compiled_search(True)
        try:
            compiled = obs.segment_distance(a, b, within)
            ob.use_compiled_search(False)
            reference = obs.segment_distance(a, b, within)
        finally:
            ob.use_compiled_search(previous)
        for field in ("distance_m", "u", "gradient", "grad_a", "grad_b"):
            got, want = getattr(compiled, field), getattr(reference, field)
            assert got.shape == want.shape, field
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=f"{obs.kind} {field} within={within}")


def test_the_compiled_segment_distance_refuses_malformed_buffers():
    from hlrobot.planning.avoidance import _segment_kernel as k

    a = np.zeros((4, 3))
    out = [np.empty(4), np.empty(4), np.empty((4, 3)), np.empty((4, 3)), np.empty((4, 3))]
    args = [k.BOX, np.ones(3), np.zeros(3), np.eye(3), a, a, -1.0, *out, 24]
    k.distance(*args)
    with pytest.raises(TypeError, match="13 arguments"):
        k.distance(*args[:-1])
    with pytest.raises(ValueError, match="unknown kind"):
        k.distance(7, *args[1:])
    with pytest.raises(ValueError, match="iterations"):
        k.distance(*args[:-1], 1000)
    with pytest.raises(ValueError, match="distance: b must be"):
        k.distance(*args[:5], np.zeros((3, 3)), *args[6:])
    with pytest.raises(ValueError, match="distance: out_gb must be"):
        k.distance(*args[:11], np.empty((4, 3), dtype=np.float32), 24)


def test_the_value_only_sdf_is_the_sdf():
    rng = np.random.default_rng(3)
    for obs in shapes():
        p = rng.normal(size=(500, 3)) * 0.3
        np.testing.assert_allclose(obs._local_value(p), obs._local_sdf(p)[0], rtol=0, atol=1e-15)
