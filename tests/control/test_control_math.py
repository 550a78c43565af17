"""Controller maths against definitions: projectors, rotation error, error Jacobians, Eq. 9 decoupling."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.control.cartesian_elbow import CartesianElbow, CartesianElbowGains
from hlrobot.control.base import ControllerParameterError
from hlrobot.control.damping_design import damping_from_ratio, sqrtm_spd
from hlrobot.control.projectors import (
    dynamic_nullspace_projector,
    operational_space_inertia,
    static_nullspace_projector,
)
from hlrobot.control.reference import Reference
from hlrobot.geometry.pose_error import pose_error, pose_error_jacobian, rotation_error_angle
from hlrobot.driver import Command, RobotState
from hlrobot.geometry.so3 import exp_so3, log_so3
from hlrobot.model.lwr4 import lwr4_model

RNG_SEED = 20261214


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("anthropomorphic")


def _random_qs(arm, n, seed=RNG_SEED, min_singular_value=0.05):
    """Random configurations where the flange Jacobian is well conditioned (the identities are
    exact there; near singularities the damped inverses trade exactness for boundedness)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = 0.8 * arm.random_configuration(rng)
        if np.linalg.svd(arm.frame_jacobian(q, "flange"), compute_uv=False).min() > min_singular_value:
            out.append(q)
    return out, rng


def test_dynamic_projector_torques_produce_no_ee_acceleration(arm):
    qs, rng = _random_qs(arm, 50)
    for q in qs:
        J = arm.frame_jacobian(q, "flange")
        M_inv = np.linalg.inv(arm.M(q))
        N = dynamic_nullspace_projector(J, M_inv, damping=0.0)
        tau0 = rng.normal(scale=10.0, size=7)
        assert np.abs(J @ M_inv @ N @ tau0).max() < 1e-9 * np.abs(tau0).max()
        np.testing.assert_allclose(N @ N, N, atol=1e-9)


def test_static_projector_is_a_symmetric_idempotent_annihilator_of_task_forces(arm):
    qs, rng = _random_qs(arm, 50)
    for q in qs:
        J = arm.frame_jacobian(q, "flange")
        N = static_nullspace_projector(J, damping=0.0)
        np.testing.assert_allclose(N @ N, N, atol=1e-7)
        np.testing.assert_allclose(N, N.T, atol=1e-12)
        np.testing.assert_allclose(N @ J.T, 0.0, atol=1e-9)
        # rank n - m: one redundant degree of freedom on a 7-DoF arm with a 6-D task
        assert np.linalg.matrix_rank(N, tol=1e-8) == 1


def test_projectors_stay_finite_and_bounded_at_a_singularity(arm):
    q = np.zeros(7)  # candle: the arm is stretched, the flange Jacobian loses rank
    J = arm.frame_jacobian(q, "flange")
    assert np.linalg.svd(J, compute_uv=False).min() < 1e-9
    N = dynamic_nullspace_projector(J, np.linalg.inv(arm.M(q)), damping=1e-3)
    assert np.isfinite(N).all() and np.abs(N).max() < 1e3
    assert np.isfinite(static_nullspace_projector(J, damping=1e-3)).all()


def test_paper_projector_is_not_a_projector_for_a_general_jacobian(arm):
    """P1 = I - J1^T J1 (as printed in Eq. 9) is idempotent only for orthonormal rows."""
    q = _random_qs(arm, 1)[0][0]
    J = arm.frame_jacobian(q, "flange")
    P = np.eye(7) - J.T @ J
    assert np.abs(P @ P - P).max() > 1e-3


def test_operational_space_inertia_inverts_the_task_mobility(arm):
    q = _random_qs(arm, 1)[0][0]
    J = arm.frame_jacobian(q, "flange")
    M_inv = np.linalg.inv(arm.M(q))
    Lam = operational_space_inertia(J, M_inv, damping=0.0)
    np.testing.assert_allclose(Lam @ (J @ M_inv @ J.T), np.eye(6), atol=1e-8)


def test_rotation_error_is_zero_iff_orientations_are_equal_and_exact_for_known_rotations():
    rng = np.random.default_rng(3)
    for _ in range(100):
        R = exp_so3(rng.normal(size=3))
        assert np.linalg.norm(pose_error(np.zeros(3), R, np.zeros(3), R)[3:]) < 1e-12
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0.01, np.pi - 0.01)
        R_ref = exp_so3(angle * axis) @ R
        e = pose_error(np.zeros(3), R_ref, np.zeros(3), R)[3:]
        np.testing.assert_allclose(e, angle * axis, atol=1e-9)
        assert rotation_error_angle(R_ref, R) == pytest.approx(angle, abs=1e-9)
    # near pi the log map still returns the right axis and angle
    axis = np.array([0.0, 0.6, 0.8])
    e = log_so3(exp_so3((np.pi - 1e-7) * axis))
    np.testing.assert_allclose(e, (np.pi - 1e-7) * axis, atol=1e-6)


def test_pose_error_jacobian_matches_finite_differences(arm):
    qs, rng = _random_qs(arm, 10)
    h = 1e-6
    for q in qs:
        T_ref = arm.fk(q + rng.normal(scale=0.3, size=7), "flange")
        def err(qq):
            T = arm.fk(qq, "flange")
            return pose_error(T_ref[:3, 3], T_ref[:3, :3], T[:3, 3], T[:3, :3])
        e0 = err(q)
        J_e = pose_error_jacobian(e0, arm.frame_jacobian(q, "flange"))
        J_fd = np.zeros((6, 7))
        for k in range(7):
            dq = np.zeros(7)
            dq[k] = h
            J_fd[:, k] = (err(q + dq) - err(q - dq)) / (2 * h)
        np.testing.assert_allclose(J_e, J_fd, atol=1e-6)


def test_damping_design_gives_the_critical_damping_of_a_scalar_mass_spring():
    Lam = np.diag([2.0, 3.0, 4.0, 0.1, 0.2, 0.3])
    K = np.array([100.0, 200.0, 300.0, 10.0, 20.0, 30.0])
    D = damping_from_ratio(Lam, K, 1.0)
    np.testing.assert_allclose(np.diag(D), 2.0 * np.sqrt(np.diag(Lam) * K), rtol=1e-12)
    S = sqrtm_spd(Lam + 0.5)
    np.testing.assert_allclose(S @ S, Lam + 0.5, atol=1e-12)


def _state(q, qd):
    s = RobotState()
    s.q_rad[:] = q
    s.qd_rad_s[:] = qd
    return s


def test_elbow_torque_changes_no_ee_acceleration_with_the_dynamic_projector(arm):
    """Eq. 9 decoupling: switching the elbow task on changes M^-1 tau only in the EE null space."""
    gains = CartesianElbowGains(np.array([1000.0] * 3 + [50.0] * 3), np.array([40.0] * 3 + [2.0] * 3), np.array([300.0] * 3), np.array([20.0] * 3), 0.5)
    on = CartesianElbow(arm, gains, elbow_enabled=True)
    off = CartesianElbow(arm, gains, elbow_enabled=False)
    qs, rng = _random_qs(arm, 20)
    for q in qs:
        qd = rng.normal(scale=0.3, size=7)
        ref = Reference()
        ref.has_cartesian, ref.has_elbow = True, True
        T = arm.fk(q, "flange")
        ref.p_ee_m[:] = T[:3, 3] + rng.normal(scale=0.01, size=3)
        ref.R_ee[:] = exp_so3(rng.normal(scale=0.05, size=3)) @ T[:3, :3]
        ref.p_elbow_m[:] = arm.fk(q, "elbow")[:3, 3] + rng.normal(scale=0.05, size=3)
        st = _state(q, qd)
        tau_on = on.update(st, ref, 0.001, Command()).tau_nm.copy()
        tau_off = off.update(st, ref, 0.001, Command()).tau_nm.copy()
        J = arm.frame_jacobian(q, "flange")
        M_inv = np.linalg.inv(arm.M(q))
        assert np.abs(tau_on - tau_off).max() > 1e-3  # the elbow task does act
        assert np.abs(J @ M_inv @ (tau_on - tau_off)).max() < 1e-8 * max(1.0, np.abs(tau_on - tau_off).max())


def test_cartesian_controller_at_rest_on_its_reference_outputs_no_torque(arm):
    gains = CartesianElbowGains(np.array([1000.0] * 6), np.array([10.0] * 6), np.zeros(3), np.zeros(3), 0.0)
    ctrl = CartesianElbow(arm, gains)
    q = _random_qs(arm, 1)[0][0]
    T = arm.fk(q, "flange")
    ref = Reference()
    ref.has_cartesian = True
    ref.p_ee_m[:], ref.R_ee[:] = T[:3, 3], T[:3, :3]
    tau = ctrl.update(_state(q, np.zeros(7)), ref, 0.001, Command()).tau_nm
    np.testing.assert_allclose(tau, 0.0, atol=1e-9)


def test_controller_parameters_are_validated_at_construction(arm):
    good = dict(ee_stiffness=np.ones(6), ee_damping=np.ones(6), elbow_stiffness=np.ones(3), elbow_damping=np.ones(3))
    with pytest.raises(ControllerParameterError, match="ee_stiffness"):
        CartesianElbow(arm, CartesianElbowGains(**{**good, "ee_stiffness": np.ones(5)}))
    with pytest.raises(ControllerParameterError, match=">= 0"):
        CartesianElbow(arm, CartesianElbowGains(**{**good, "elbow_damping": -np.ones(3)}))
    with pytest.raises(ControllerParameterError, match="projector"):
        CartesianElbow(arm, CartesianElbowGains(**good), projector="pseudo")
    with pytest.raises(KeyError, match="valid frames"):
        CartesianElbow(arm, CartesianElbowGains(**good), ee_frame="hand")
