"""Batched FK vs the Pinocchio ArmModel; link clearances and their joint gradients; Eq. 5 pieces."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.geometry.se3 import transform_from_xyz_rpy
from hlrobot.model.arm_model import UnknownFrameError
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.planning.avoidance.arm_geometry import ArmClearance, LinkCapsule
from hlrobot.planning.avoidance.chain_kinematics import ChainKinematics, use_compiled_chain
from hlrobot.planning.avoidance.obstacles import Box, Cylinder, Sphere
from hlrobot.planning.avoidance.potential import obstacle_potential, positive_clamp, soft_min

LINKS = (LinkCapsule("shoulder", "elbow", 0.06, "upper"), LinkCapsule("elbow", "wrist", 0.05, "fore"), LinkCapsule("wrist", "tool", 0.04, "hand"))


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("anthropomorphic", transform_from_xyz_rpy((0.0, 0.02, 0.1), (0.1, 0.0, 0.2)))


@pytest.fixture(params=["compiled", "numpy"])
def chain_impl(request):
    """Each test runs with the C kernel and with the numpy definition."""
    previous = use_compiled_chain(request.param == "compiled")
    yield request.param
    use_compiled_chain(previous)


def test_batched_fk_matches_arm_model(arm, chain_impl):
    frames = ["world", "base_link", "shoulder", "link3", "elbow", "wrist", "flange", "tool"]
    ck = ChainKinematics(arm, frames)
    rng = np.random.default_rng(0)
    q = np.stack([arm.random_configuration(rng) for _ in range(20)])
    fb = ck.evaluate(q)
    for k in range(len(q)):
        for f, name in enumerate(frames):
            np.testing.assert_allclose(fb.positions_m[f, k], arm.fk(q[k], name)[:3, 3], atol=1e-12)
            np.testing.assert_allclose(fb.jacobians[f, k], arm.frame_jacobian(q[k], name)[:3], atol=1e-12)
    np.testing.assert_array_equal(ck.positions_m(q), fb.positions_m)  # the positions-only call: the same numbers
    with pytest.raises(ValueError, match="q_rad: shape"):
        ck.positions_m(q[:, :6])


def test_the_c_kernel_agrees_with_the_numpy_definition(arm):
    frames = ["world", "base_link", "shoulder", "elbow", "wrist", "tool", "flange"]
    ck = ChainKinematics(arm, frames)
    q = np.random.default_rng(3).uniform(-3.0, 3.0, size=(101, 7))
    previous = use_compiled_chain(True)
    try:
        fast = ck.evaluate(q)
        use_compiled_chain(False)
        slow = ck.evaluate(q)
    finally:
        use_compiled_chain(previous)
    np.testing.assert_allclose(fast.positions_m, slow.positions_m, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fast.jacobians, slow.jacobians, rtol=0, atol=1e-13)
    assert ck.evaluate(np.zeros((0, 7))).positions_m.shape == (7, 0, 3)  # an empty batch too


def test_the_c_kernel_refuses_malformed_buffers():
    from hlrobot.planning.avoidance import _chain_kernel

    T, O, A = np.eye(4).ravel(), np.tile(np.eye(4).ravel(), 2), np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    pos, jac = np.empty((1, 3, 3)), np.empty((1, 3, 3, 2))
    ok = (T, O, A, np.zeros((3, 2)), np.array([1.0]), np.eye(4).ravel(), pos, jac)
    _chain_kernel.chain(*ok)
    for i, bad, word in [(3, np.zeros(5), "q"), (4, np.array([2.0]), "frame_links"), (4, np.array([0.5]), "frame_links"),
                         (1, np.zeros(16), "origins"), (7, np.empty((1, 3, 3, 3)), "out_jac"), (3, np.zeros((3, 2), dtype=np.float32), "q")]:
        args = list(ok)
        args[i] = bad
        with pytest.raises(ValueError, match=word):
            _chain_kernel.chain(*args)
    with pytest.raises(TypeError, match="8 arguments"):
        _chain_kernel.chain(*ok[:7])
    g, J, out = np.zeros((4, 3)), np.zeros((4, 3, 7)), np.empty((4, 7))
    _chain_kernel.pullback(g, g, J, J, out)
    for i, bad, word in [(0, np.zeros((4, 2)), "grad_a"), (1, np.zeros(3), "grad_b"), (2, np.zeros((4, 3, 6)), "jac_a"),
                         (3, np.zeros((4, 3, 7), dtype=np.float32), "jac_b"), (4, np.empty(30), "out")]:
        args = [g, g, J, J, out]
        args[i] = bad
        with pytest.raises(ValueError, match=f"pullback: {word}"):
            _chain_kernel.pullback(*args)
    with pytest.raises(TypeError, match="5 arguments"):
        _chain_kernel.pullback(g, g, J, J)


def test_end_pullback_is_its_numpy_definition():
    from hlrobot.planning.avoidance.chain_kinematics import end_pullback

    rng = np.random.default_rng(5)
    ga, gb = rng.normal(size=(2, 101, 3, 3))
    ja, jb = rng.normal(size=(2, 101, 3, 3, 7))
    previous = use_compiled_chain(True)
    try:
        fast = end_pullback(ga, gb, ja, jb)
        use_compiled_chain(False)
        slow = end_pullback(ga, gb, ja, jb)
    finally:
        use_compiled_chain(previous)
    assert fast.shape == slow.shape == (101, 3, 7)
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-13)
    np.testing.assert_allclose(slow[7, 2], ga[7, 2] @ ja[7, 2] + gb[7, 2] @ jb[7, 2], atol=1e-14)


def test_unknown_frame_names_the_valid_ones(arm):
    with pytest.raises(UnknownFrameError, match="valid frames: .*flange"):
        ChainKinematics(arm, ["shoulder", "hand"])
    with pytest.raises(ValueError, match="shape"):
        ChainKinematics(arm, ["shoulder"]).evaluate(np.zeros((3, 6)))


def scene(arm):
    q = np.zeros((1, 7))
    q[0, 1], q[0, 3] = 0.6, -1.2
    tip = ChainKinematics(arm, ["wrist"]).evaluate(q).positions_m[0, 0]
    return [
        Sphere(tip + np.array([0.15, 0.0, 0.0]), np.eye(3), "ball", radius_m=0.05),
        Cylinder(tip + np.array([0.0, 0.2, -0.1]), np.eye(3), "can", radius_m=0.1, length_m=0.2),
        Box(tip + np.array([0.0, -0.25, 0.0]), np.eye(3), "crate", size_m=(0.2, 0.3, 0.4)),
    ]


def test_clearance_matches_distances_of_the_link_segments(arm):
    cl = ArmClearance(arm, LINKS, scene(arm))
    rng = np.random.default_rng(1)
    q = np.stack([arm.random_configuration(rng) * 0.5 for _ in range(15)])
    c = cl.evaluate(q)
    a, b = cl.segments(q)
    u = np.linspace(0.0, 1.0, 2001)
    for o, obs in enumerate(cl.obstacles):
        brute = obs.signed_distance(a[..., None, :] + u[:, None] * (b - a)[..., None, :])[0].min(-1) - np.array([l.radius_m for l in LINKS])
        np.testing.assert_allclose(c.distance_m[o], brute, atol=5e-4)
        assert (c.distance_m[o] <= brute + 2e-6).all()


def test_clearance_jacobian_matches_finite_differences(arm):
    cl = ArmClearance(arm, LINKS, scene(arm))
    rng = np.random.default_rng(2)
    q = np.stack([arm.random_configuration(rng) * 0.5 for _ in range(8)])
    c = cl.evaluate(q)
    eps = 1e-6
    fd = np.empty_like(c.jacobian)
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = eps
        fd[..., j] = (cl.evaluate(q + dq, jacobian=False).distance_m - cl.evaluate(q - dq, jacobian=False).distance_m) / (2 * eps)
    outside = c.distance_m > 0.0  # the sdf is C1 outside; inside boxes and cylinders it has kinks
    np.testing.assert_allclose(c.jacobian[outside], fd[outside], atol=2e-4)


def test_soft_min_bounds_and_gradient():
    rng = np.random.default_rng(3)
    d = rng.uniform(0.0, 0.3, size=(4, 50, 3))
    tau = 0.002
    m, w = soft_min(d, tau, axis=(1, 2))
    hard = d.min(axis=(1, 2))
    assert (m <= hard).all() and (m >= hard - tau * np.log(150)).all()
    np.testing.assert_allclose(w.sum(axis=(1, 2)), 1.0)
    eps = 1e-7
    i = (0, 7, 1)
    dd = np.zeros_like(d)
    dd[i] = eps
    fd = (soft_min(d + dd, tau, axis=(1, 2))[0] - soft_min(d - dd, tau, axis=(1, 2))[0]) / (2 * eps)
    assert fd[0] == pytest.approx(w[i], abs=1e-6)
    with pytest.raises(ValueError, match="temperature"):
        soft_min(d, 0.0, axis=1)


def test_potential_is_finite_and_pushes_out_when_penetrating():
    m = np.array([-0.2, -0.01, 0.0, 0.01, 0.1])
    mp, dmp = positive_clamp(m, 0.01)
    assert (mp > 0).all() and (dmp > 0).all()
    np.testing.assert_allclose(mp[-1], 0.1, rtol=0.02)
    d = np.stack([np.full((5, 2), v) for v in (-0.05, 0.05)])  # 2 obstacles, 5 samples, 2 links
    pot = obstacle_potential(d, 0.002, 0.01)
    assert np.isfinite(pot.value) and (pot.d_value_d_distance < 0).all()  # more distance, less potential
    # penetrating deeper raises the potential
    assert obstacle_potential(d - 0.05, 0.002, 0.01).value > pot.value
    empty = obstacle_potential(np.zeros((0, 5, 2)), 0.002, 0.01)
    assert empty.value == 0.0


def test_reach_bounds_bound_how_far_a_joint_step_moves_each_frame(arm):
    """|p(q') - p(q)| <= sum_j R[f, j] |q'_j - q_j| for any two configurations (what goal_bound relies on)."""
    frames = ["shoulder", "elbow", "wrist", "tool", "world"]
    kin = ChainKinematics(arm, frames)
    R = kin.reach_bounds_m()
    assert R.shape == (len(frames), 7) and (R >= 0.0).all()
    assert (R[frames.index("world")] == 0.0).all()
    rng = np.random.default_rng(3)
    q = rng.uniform(-2.0, 2.0, (400, 7))
    dq = rng.uniform(-0.5, 0.5, (400, 7)) * (rng.random((400, 7)) < 0.5)  # some joints still
    p0, p1 = kin.evaluate(q).positions_m, kin.evaluate(q + dq).positions_m
    moved = np.linalg.norm(p1 - p0, axis=2)  # (F, N)
    bound = np.abs(dq) @ R.T  # (N, F)
    assert (moved <= bound.T + 1e-12).all()
    # a joint whose column is zero does not move the frame; a frame's own Jacobian stays within its bound
    J = kin.evaluate(q).jacobians  # (F, N, 3, 7)
    assert (np.linalg.norm(J, axis=2) <= R[:, None, :] + 1e-12).all()
    assert np.all((R == 0.0) <= (np.abs(J).max(axis=(1, 2)) == 0.0))
    # and the bound is not vacuous: the tool's reach from joint 1 is the arm's length, not more
    assert 0.5 < R[frames.index("tool"), 0] < 1.5


def test_link_reach_bounds_are_those_of_the_link_ends(arm):
    cl = ArmClearance(arm, LINKS, [])
    R = ChainKinematics(arm, ["shoulder", "elbow", "wrist", "tool"]).reach_bounds_m()
    Rl = cl.link_reach_bounds_m()
    assert Rl.shape == (3, 2, 7)
    np.testing.assert_array_equal(Rl[1, 0], R[1])  # forearm's a end: the elbow
    np.testing.assert_array_equal(Rl[2, 1], R[3])  # hand's b end: the tool
