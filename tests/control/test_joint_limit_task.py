"""The joint-limit task: its torque against its definition, the compiled kernel against the numpy
form near the limits, and its place in Eq. 9 (in the EE null space: no EE acceleration)."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.control.cartesian_elbow import CartesianElbow
from hlrobot.control.joint_limit_task import JointLimitGains, JointLimitTask
from hlrobot.driver import Command, RobotState
from hlrobot.model.lwr4 import lwr4_model

from test_eq9_definition import GAINS, _case

JL = JointLimitGains(zone_rad=0.35, stiffness_nm_rad=60.0, damping_nms_rad=5.0)


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("anthropomorphic")


def test_the_torque_is_the_potential_s_gradient_and_a_one_sided_damper():
    lo, hi = -np.ones(4) * 2.0, np.ones(4) * 2.0
    task = JointLimitTask(lo, hi, JL)
    q = np.array([-1.9, 0.0, 1.8, 1.8])
    qd = np.array([-1.0, 5.0, -1.0, 1.0])
    tau = task.torque(q, qd, np.zeros(4))
    # V = k/2 (rho - d)^2 inside the zone: -dV/dq by finite differences
    V = lambda x: 0.5 * JL.stiffness_nm_rad * (np.maximum(0, JL.zone_rad - (x - lo)) ** 2 + np.maximum(0, JL.zone_rad - (hi - x)) ** 2)
    eps = 1e-7
    spring = -(V(q + eps) - V(q - eps)) / (2 * eps)
    damper = np.array([-JL.damping_nms_rad * (0.25 / 0.35) * -1.0, 0.0, 0.0, -JL.damping_nms_rad * (0.15 / 0.35) * 1.0])
    np.testing.assert_allclose(tau, spring + damper, atol=1e-6)
    assert tau[1] == 0.0  # outside the zone: nothing, whatever the speed
    assert tau[2] < 0.0 and tau[2] == pytest.approx(spring[2])  # moving away from the limit: spring alone


def test_a_range_smaller_than_the_zones_is_refused():
    with pytest.raises(ValueError, match="twice the zone"):
        JointLimitTask(np.zeros(2), np.array([0.5, 2.0]), JL)
    with pytest.raises(ValueError, match="zone_rad"):
        JointLimitTask(np.zeros(2), np.ones(2) * 3, JointLimitGains(zone_rad=0.0))


def _near_limits(arm, rng):
    st, ref = _case(arm, rng)
    lim = arm.limits
    k = rng.integers(0, 7, size=3)
    st.q_rad[k] = np.where(rng.random(3) < 0.5, lim.q_min_rad[k] + 0.1, lim.q_max_rad[k] - 0.1)
    return st, ref


def test_compiled_and_python_agree_near_the_limits(arm):
    fast = CartesianElbow(arm, GAINS, kernel="compiled", damping="ratio", joint_limits=JL)
    slow = CartesianElbow(arm, GAINS, kernel="python", damping="ratio", joint_limits=JL)
    off = CartesianElbow(arm, GAINS, kernel="compiled", damping="ratio")
    rng = np.random.default_rng(3)
    differs = 0
    for _ in range(10):
        st, ref = _near_limits(arm, rng)
        a, b, c = (x.update(st, ref, 0.001, Command()).tau_nm.copy() for x in (fast, slow, off))
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
        differs += not np.allclose(a, c)
    assert differs == 10  # the task acts near the limits


def test_the_task_produces_no_ee_acceleration(arm):
    """N1 is dynamically consistent: the difference the task makes accelerates the EE by J1 M^-1 dtau = 0."""
    with_jl = CartesianElbow(arm, GAINS, kernel="compiled", joint_limits=JL)
    without = CartesianElbow(arm, GAINS, kernel="compiled")
    rng = np.random.default_rng(5)
    for _ in range(10):
        st, ref = _near_limits(arm, rng)
        dtau = with_jl.update(st, ref, 0.001, Command()).tau_nm - without.update(st, ref, 0.001, Command()).tau_nm
        J1, Minv = arm.frame_jacobian(st.q_rad, "flange"), np.linalg.inv(arm.M(st.q_rad))
        assert np.abs(dtau).max() > 0.1
        np.testing.assert_allclose(J1 @ Minv @ dtau, 0.0, atol=1e-6 * np.abs(dtau).max())


def test_far_from_the_limits_it_changes_nothing(arm):
    with_jl = CartesianElbow(arm, GAINS, kernel="compiled", joint_limits=JL)
    without = CartesianElbow(arm, GAINS, kernel="compiled")
    st = RobotState()
    st.q_rad[:] = [0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0]
    _, ref = _case(arm, np.random.default_rng(1))
    np.testing.assert_array_equal(with_jl.update(st, ref, 0.001, Command()).tau_nm, without.update(st, ref, 0.001, Command()).tau_nm)
