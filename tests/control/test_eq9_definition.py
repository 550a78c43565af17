"""The Eq. 9 controller against its definition: a literal transcription of Eq. 7-9, and its two
implementations (the compiled kernel and the numpy form) against each other in every variant."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hlrobot.control.cartesian_elbow import CartesianElbow, CartesianElbowGains
from hlrobot.control.damping_design import damping_from_ratio
from hlrobot.control.reference import Reference
from hlrobot.geometry.pose_error import pose_error
from hlrobot.driver import Command, RobotState
from hlrobot.geometry.so3 import exp_so3
from hlrobot.model.lwr4 import lwr4_model

GAINS = CartesianElbowGains(
    ee_stiffness=np.array([1500.0, 1200.0, 1000.0, 120.0, 100.0, 80.0]), ee_damping=np.array([60.0, 50.0, 40.0, 4.0, 3.0, 2.0]),
    elbow_stiffness=np.array([100.0, 80.0, 60.0]), elbow_damping=np.array([10.0, 8.0, 6.0]), null_damping_nms_rad=0.5,
)


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("anthropomorphic")


def _case(arm, rng, has_cartesian=True, has_elbow=True):
    while True:
        q = 0.8 * arm.random_configuration(rng)
        if np.linalg.svd(arm.frame_jacobian(q, "flange"), compute_uv=False).min() > 0.05:
            break
    st = RobotState()
    st.q_rad[:] = q
    st.qd_rad_s[:] = rng.normal(scale=0.4, size=7)
    ref = Reference()
    ref.has_cartesian, ref.has_elbow = has_cartesian, has_elbow
    T = arm.fk(q, "flange")
    ref.p_ee_m[:] = T[:3, 3] + rng.normal(scale=0.02, size=3)
    ref.R_ee[:] = exp_so3(rng.normal(scale=0.1, size=3)) @ T[:3, :3]
    ref.v_ee[:] = rng.normal(scale=0.2, size=6)
    ref.a_ee[:] = rng.normal(scale=1.0, size=6)
    ref.p_elbow_m[:] = arm.fk(q, "elbow")[:3, 3] + rng.normal(scale=0.03, size=3)
    ref.v_elbow[:] = rng.normal(scale=0.1, size=3)
    return st, ref


def _eq9_literally(arm, st, ref, damping_ratio=1.0):
    """Eq. 7-9 as written, with the dynamically consistent projector and ratio damping:
    tau = J1^T Lambda1 (a - dJ1 qd) + C qd + J1^T (K1 e1 + D1 de1) + N1 (J2^T (K2 e2 + D2 de2) - D_null qd)."""
    q, qd = st.q_rad, st.qd_rad_s
    J1 = arm.frame_jacobian(q, "flange")
    J2 = arm.frame_jacobian(q, "elbow")[:3]
    M = arm.M(q)
    M_inv = np.linalg.inv(M)
    Lambda1 = np.linalg.inv(J1 @ M_inv @ J1.T)
    J1_sharp = M_inv @ J1.T @ Lambda1
    N1 = np.eye(7) - J1.T @ J1_sharp.T
    eps = 1e-6  # dJ1 qd by a central difference along the motion
    dJ1_qd = (arm.frame_jacobian(q + eps * qd, "flange") - arm.frame_jacobian(q - eps * qd, "flange")) @ qd / (2 * eps)
    T = arm.fk(q, "flange")
    e1 = pose_error(ref.p_ee_m, ref.R_ee, T[:3, 3], T[:3, :3])
    de1 = ref.v_ee - J1 @ qd
    D1 = damping_from_ratio(Lambda1, GAINS.ee_stiffness, damping_ratio)
    e2 = ref.p_elbow_m - arm.fk(q, "elbow")[:3, 3]
    de2 = ref.v_elbow - J2 @ qd
    Cqd = arm.c(q, qd) - arm.gravity(q)
    tau_elbow = J2.T @ (GAINS.elbow_stiffness * e2 + GAINS.elbow_damping * de2) - GAINS.null_damping_nms_rad * qd
    return J1.T @ Lambda1 @ (ref.a_ee - dJ1_qd) + Cqd + J1.T @ (GAINS.ee_stiffness * e1 + D1 @ de1) + N1 @ tau_elbow


@pytest.mark.parametrize("kernel", ["compiled", "python"])
def test_the_controller_is_eq9_as_written(arm, kernel):
    ctrl = CartesianElbow(arm, GAINS, damping="ratio", damping_ratio=1.0, kernel=kernel)
    rng = np.random.default_rng(9)
    for _ in range(20):
        st, ref = _case(arm, rng)
        tau = ctrl.update(st, ref, 0.001, Command()).tau_nm
        expected = _eq9_literally(arm, st, ref)
        np.testing.assert_allclose(tau, expected, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(expected).max()))


VARIANTS = list(itertools.product(["fixed", "ratio"], ["dynamic", "static"], [True, False], [True, False], [True, False], [True, False]))


@pytest.mark.parametrize("damping, projector, feedforward, elbow, has_cartesian, has_elbow", VARIANTS)
def test_compiled_and_python_agree_in_every_variant(arm, damping, projector, feedforward, elbow, has_cartesian, has_elbow):
    kw = dict(damping=damping, projector=projector, feedforward=feedforward, elbow_enabled=elbow)
    fast, slow = CartesianElbow(arm, GAINS, kernel="compiled", **kw), CartesianElbow(arm, GAINS, kernel="python", **kw)
    rng = np.random.default_rng(len(VARIANTS))
    for _ in range(5):
        st, ref = _case(arm, rng, has_cartesian, has_elbow)
        for c in (fast, slow):
            c.reset(st)
        a, b = fast.update(st, ref, 0.001, Command()), slow.update(st, ref, 0.001, Command())
        np.testing.assert_allclose(a.tau_nm, b.tau_nm, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(fast.last_ee_error, slow.last_ee_error, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(fast.last_elbow_error, slow.last_elbow_error, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(a.q_rad, b.q_rad)
        assert not a.joint_stiffness.any() and not a.joint_damping.any()


def test_the_warm_started_eigendecomposition_gives_the_cold_one_along_a_motion(arm):
    """The kernel starts each cycle's Jacobi rotations from the last cycle's eigenvectors; along a
    motion (and for a thousand cycles past its periodic cold restart) that is the same law."""
    warm = CartesianElbow(arm, GAINS, damping="ratio", kernel="compiled")
    cold = CartesianElbow(arm, GAINS, damping="ratio", kernel="compiled")
    st, ref = _case(arm, np.random.default_rng(3))
    q0, qd = st.q_rad.copy(), st.qd_rad_s.copy()
    warm.reset(st)
    for k in range(1200):
        st.q_rad[:] = q0 + 1e-3 * k * qd
        cold.reset(st)  # zeroes the warm start: a cold decomposition every cycle
        a, b = warm.update(st, ref, 0.001, Command()), cold.update(st, ref, 0.001, Command())
        np.testing.assert_allclose(a.tau_nm, b.tau_nm, rtol=1e-11, atol=1e-11 * np.abs(b.tau_nm).max())
    assert 1.0 <= warm._eig[36] < 1000.0  # restarted cold once on the way


def test_the_compiled_law_writes_the_whole_command_and_a_non_finite_state_gives_a_non_finite_torque(arm):
    ctrl = CartesianElbow(arm, GAINS, kernel="compiled")
    st, ref = _case(arm, np.random.default_rng(4))
    cmd = Command()
    cmd.block[:] = 7.0  # whatever the command held before
    ctrl.update(st, ref, 0.001, cmd)
    np.testing.assert_array_equal(cmd.q_rad, st.q_rad)
    assert not cmd.joint_stiffness.any() and not cmd.joint_damping.any() and not cmd.ft_base.any()
    assert np.isfinite(cmd.tau_nm).all()
    st.q_rad[2] = np.nan  # no positive definite M: no law; the safety filter's finite check holds
    ctrl.update(st, ref, 0.001, cmd)
    assert np.isnan(cmd.tau_nm).all() and not cmd.is_finite()
