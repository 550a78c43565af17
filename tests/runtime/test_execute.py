"""execute(): approach the trajectory's start with joint impedance, then track it with Eq. 9."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.app.execute import ExecutionError, InfeasiblePathError, execute, joint_approach
from hlrobot.control.cartesian_elbow import CartesianElbow, CartesianElbowGains
from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.control.minimum_jerk import minimum_jerk_task_trajectory
from hlrobot.driver.mock import MockDriver
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.runtime.loop import ControlLoop, MotionStatus
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import Watchdog

Q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])


def _loop():
    arm = lwr4_model("anthropomorphic")
    K = 1500.0
    gains = CartesianElbowGains(np.array([K, K, K, K / 12, K / 12, K / 12]), np.zeros(6), np.full(3, 100.0), np.full(3, 10.0), 0.5)
    ctrl = CartesianElbow(arm, gains, damping="ratio")
    loop = ControlLoop(MockDriver(Q0, model=lwr4_model("anthropomorphic")), arm, ctrl, safety=SafetyFilter(arm.limits.tau_max_nm), watchdog=Watchdog(3))
    loop.configure()
    loop.activate()
    return loop, arm


def test_approach_then_motion_tracks_the_reference_on_the_mock_dynamics():
    loop, arm = _loop()
    qs = np.array([0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0])
    tr = minimum_jerk_task_trajectory(arm.fk(qs, "flange"), [0.0, 0.2, -0.2], [0.0, 0.3, 0.3], 1.0, elbow_m=arm.fk(qs, "elbow")[:3, 3])
    res = execute(loop, tr, JointImpedance(arm, [300.0] * 7, [30.0] * 7), settle_s=0.1)
    assert res.ok and res.approach is not None and res.approach.status is MotionStatus.COMPLETED
    m = res.motion.metrics()
    assert m.ee_position_error_max_m < 1e-3 and m.ee_orientation_error_max_rad < 1e-2
    assert m.ee_speed_peaks == 1


def test_joint_approach_respects_the_speed_fraction():
    qd_max = np.full(7, 2.0)
    js = joint_approach(np.zeros(7), np.full(7, 1.0), qd_max, speed_fraction=0.25)
    assert np.abs(js.qd_rad_s).max() <= 0.25 * 2.0 + 1e-9
    np.testing.assert_allclose(js.q_rad[-1], 1.0)


def test_joint_approach_keeps_the_flange_under_its_speed_limit():
    """The flange speed along the approach (finite differences of FK) peaks at speed_fraction x
    the safety filter's limit when that, not a joint, is what bounds the approach."""
    arm = lwr4_model("anthropomorphic")
    q1 = Q0 + np.array([1.0, -0.5, 0.3, 0.8, 0.2, 0.1, 0.5])
    fast = joint_approach(Q0, q1, arm.limits.qd_max_rad_s, speed_fraction=0.5)
    js = joint_approach(Q0, q1, arm.limits.qd_max_rad_s, speed_fraction=0.5, model=arm, flange_speed_max_m_s=0.4)
    p = np.array([arm.fk(q, "flange")[:3, 3] for q in js.q_rad[::5]])
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) / (5 * 0.001)
    assert js.meta["duration_s"] > fast.meta["duration_s"]
    assert 0.19 < v.max() <= 0.5 * 0.4 + 1e-3
    with pytest.raises(ValueError, match="speed_fraction"):
        joint_approach(Q0, q1, arm.limits.qd_max_rad_s, speed_fraction=0.0)


def test_an_unreachable_start_is_an_execution_error():
    loop, arm = _loop()
    T = arm.fk(np.zeros(7), "flange")
    T[1, 3] -= 0.5  # beyond the stretched arm
    tr = minimum_jerk_task_trajectory(T, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0], 1.0)
    with pytest.raises(ExecutionError, match="not reachable"):
        execute(loop, tr, JointImpedance(arm, [300.0] * 7, [30.0] * 7))


def test_a_path_that_leaves_the_reach_is_refused_before_the_arm_moves():
    loop, arm = _loop()
    qs = np.array([0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0])
    T = arm.fk(qs, "flange")
    outward = T[:3, 3] - arm.fk(qs, "shoulder")[:3, 3]
    tr = minimum_jerk_task_trajectory(T, 0.8 * outward / np.linalg.norm(outward), [0.0, 0.0, 0.0], 1.0)
    loop.run(max_cycles=5)
    q_before = loop.state.q_rad.copy()
    with pytest.raises(InfeasiblePathError, match="the arm did not move") as info:
        execute(loop, tr, JointImpedance(arm, [300.0] * 7, [30.0] * 7))
    assert info.value.max_position_error_m > 0.1 and "out of reach" in str(info.value)
    assert loop.motion is None  # neither the approach nor the motion started
    np.testing.assert_allclose(loop.state.q_rad, q_before, atol=1e-6)
