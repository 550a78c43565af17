"""DataViews: Pinocchio's arrays fetched once follow every later compute (this Pinocchio hands out
views); where a version copied instead, current() would fetch them fresh each time. And the
safety layer's kinematics, read the same way, against Pinocchio's frame Jacobian."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hlrobot.model.data_views import ModelViews, follows_compute
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.safety.kinematics import FlangeKinematics

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _check_against_pinocchio(arm, views: ModelViews, q, qd) -> None:
    arm.compute(q, qd)
    v = views.current()
    d = arm.pin_data
    np.testing.assert_array_equal(v.JwT, d.J.T)
    np.testing.assert_array_equal(v.dJwT, d.dJ.T)
    np.testing.assert_array_equal(v.MT, d.M.T)
    np.testing.assert_array_equal(v.nle, arm.bias())
    np.testing.assert_array_equal(v.g, arm.gravity_torque())
    T = arm.pose(views.ee_fid)
    np.testing.assert_array_equal(v.p_ee, T[:3, 3])
    np.testing.assert_array_equal(v.R_ee_T, T[:3, :3].T)
    np.testing.assert_array_equal(v.p_elbow, arm.pose(views.elbow_fid)[:3, 3])


def test_views_fetched_once_show_each_later_compute():
    arm = lwr4_model("anthropomorphic")
    views = ModelViews(arm, arm.frame_id("flange"), arm.frame_id("elbow"))
    assert views.stable  # this Pinocchio: views, not copies
    assert (views.ncol_ee, views.ncol_elbow) == (7, 4)  # the elbow moves with the first four joints
    rng = np.random.default_rng(1)
    first = views.current()
    for _ in range(5):
        _check_against_pinocchio(arm, views, arm.random_configuration(rng), rng.normal(size=7))
        assert views.current() is first


def test_where_views_would_not_follow_current_fetches_fresh_arrays():
    arm = lwr4_model("anthropomorphic")
    views = ModelViews(arm, arm.frame_id("flange"), arm.frame_id("elbow"))
    views.stable = False  # as the probe decides on a Pinocchio that copies
    rng = np.random.default_rng(2)
    a = views.current()
    _check_against_pinocchio(arm, views, arm.random_configuration(rng), rng.normal(size=7))
    assert views.current() is not a


def test_the_frame_columns_are_the_joints_that_move_the_frame():
    arm = lwr4_model("anthropomorphic")
    views = ModelViews(arm, arm.frame_id("flange"), arm.frame_id("elbow"))
    q = arm.random_configuration(np.random.default_rng(3))
    arm.compute(q, np.zeros(7))
    for fid, n in ((views.ee_fid, views.ncol_ee), (views.elbow_fid, views.ncol_elbow)):
        J = pin.getFrameJacobian(arm.pin_model, arm.pin_data, fid, LWA)
        assert np.abs(J[:, :n]).max(axis=0).min() > 0 and not J[:, n:].any()


def test_arrays_copied_on_each_fetch_are_not_taken_for_views():
    arm = lwr4_model("anthropomorphic")
    assert not follows_compute(lambda: [arm.pin_data.J.copy()], arm.compute, arm.nq)
    assert follows_compute(lambda: [arm.pin_data.J], arm.compute, arm.nq)


def test_the_safety_kinematics_is_pinocchios_frame_jacobian_and_twist():
    arm = lwr4_model("anthropomorphic")
    kin = FlangeKinematics(arm, "flange")
    assert kin.stable
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd = arm.random_configuration(rng), rng.normal(size=7)
        kin.update(q, qd)
        J = arm.frame_jacobian(q, "flange")
        np.testing.assert_allclose(kin.J, J, atol=1e-14)
        np.testing.assert_allclose(kin.v_m_s, J[:3] @ qd, atol=1e-13)
        np.testing.assert_allclose(kin.w_rad_s, J[3:] @ qd, atol=1e-13)
        np.testing.assert_allclose(kin.T_world_frame, arm.fk(q, "flange"), atol=1e-14)
