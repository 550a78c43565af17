"""ReferencePlayer: exact at samples, interpolates between them, clamps at both ends."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.control.minimum_jerk import minimum_jerk_task_trajectory
from hlrobot.control.reference import Reference
from hlrobot.control.reference_player import ReferencePlayer
from hlrobot.control.reference_trajectory import JointSamples, TaskTrajectory, TrajectoryError
from hlrobot.geometry.so3 import log_so3


def _traj():
    T0 = np.eye(4)
    T0[:3, 3] = [0.5, 0.0, 1.0]
    return minimum_jerk_task_trajectory(T0, [0.3, 0.0, 0.0], [0.0, 0.0, 0.5], 2.0, dt_s=0.01, elbow_m=[0.2, 0.0, 1.2])


def test_samples_are_reproduced_and_ends_are_clamped_with_zero_velocity(player_impl):
    tr = _traj()
    pl = ReferencePlayer(tr)
    pl.start(10.0)
    ref = Reference()
    for k in (0, 37, 100, 200):
        pl.sample(10.0 + tr.t_s[k], ref)
        np.testing.assert_allclose(ref.p_ee_m, tr.p_ee_m[k], atol=1e-12)
        np.testing.assert_allclose(ref.R_ee, tr.R_ee[k], atol=1e-12)
    pl.sample(9.0, ref)  # before the start
    np.testing.assert_allclose(ref.p_ee_m, tr.p_ee_m[0])
    assert not ref.done and np.all(ref.v_ee == 0)
    pl.sample(15.0, ref)  # after the end
    np.testing.assert_allclose(ref.p_ee_m, tr.p_ee_m[-1])
    np.testing.assert_allclose(ref.p_elbow_m, [0.2, 0.0, 1.2])
    assert ref.done and np.all(ref.v_ee == 0) and np.all(ref.a_ee == 0)


def test_between_samples_orientation_follows_the_geodesic(player_impl):
    tr = _traj()
    pl = ReferencePlayer(tr)
    pl.start(0.0)
    ref = Reference()
    t = 0.5 * (tr.t_s[50] + tr.t_s[51])
    pl.sample(t, ref)
    half = log_so3(tr.R_ee[50].T @ ref.R_ee)
    full = log_so3(tr.R_ee[50].T @ tr.R_ee[51])
    np.testing.assert_allclose(half, 0.5 * full, atol=1e-12)
    np.testing.assert_allclose(ref.p_ee_m, 0.5 * (tr.p_ee_m[50] + tr.p_ee_m[51]), atol=1e-12)


def test_minimum_jerk_velocity_matches_the_derivative_of_position():
    tr = _traj()
    v_fd = np.gradient(tr.p_ee_m, tr.t_s, axis=0)
    np.testing.assert_allclose(tr.v_ee[1:-1, :3], v_fd[1:-1], atol=2e-3)
    assert np.linalg.norm(tr.p_ee_m[-1] - tr.p_ee_m[0]) == pytest.approx(0.3)


def test_invalid_trajectories_are_rejected_with_the_field_named():
    tr = _traj()
    with pytest.raises(TrajectoryError, match="t_s: not strictly increasing"):
        TaskTrajectory(t_s=tr.t_s[::-1].copy(), p_ee_m=tr.p_ee_m, R_ee=tr.R_ee, v_ee=tr.v_ee, a_ee=tr.a_ee)
    bad = tr.p_ee_m.copy()
    bad[3, 1] = np.nan
    with pytest.raises(TrajectoryError, match="p_ee_m: contains NaN"):
        TaskTrajectory(t_s=tr.t_s, p_ee_m=bad, R_ee=tr.R_ee, v_ee=tr.v_ee, a_ee=tr.a_ee)
    with pytest.raises(TrajectoryError, match="R_ee: not rotation"):
        TaskTrajectory(t_s=tr.t_s, p_ee_m=tr.p_ee_m, R_ee=2 * tr.R_ee, v_ee=tr.v_ee, a_ee=tr.a_ee)
    with pytest.raises(TrajectoryError, match="q_rad: shape"):
        JointSamples(t_s=np.arange(3.0), q_rad=np.zeros((4, 7)), qd_rad_s=np.zeros((4, 7)), qdd_rad_s2=np.zeros((4, 7)))


def test_task_trajectory_round_trips_through_a_file(tmp_path):
    tr = _traj()
    p = tmp_path / "t.npz"
    tr.save(p)
    back = TaskTrajectory.load(p)
    np.testing.assert_array_equal(back.p_ee_m, tr.p_ee_m)
    np.testing.assert_array_equal(back.p_elbow_m, tr.p_elbow_m)
    assert back.meta == tr.meta


def test_a_joint_player_clears_the_cartesian_flags_left_by_a_task_player(player_impl):
    ref = Reference()
    task = ReferencePlayer(_traj())
    task.start(0.0)
    task.sample(0.5, ref)
    assert ref.has_cartesian and ref.has_elbow and not ref.has_joint
    js = JointSamples(t_s=np.array([0.0, 1.0]), q_rad=np.zeros((2, 7)), qd_rad_s=np.zeros((2, 7)), qdd_rad_s2=np.zeros((2, 7)))
    joint = ReferencePlayer(js)
    joint.start(0.0)
    for t in (0.5, 2.0):  # inside and past the end
        joint.sample(t, ref)
        assert ref.has_joint and not ref.has_cartesian and not ref.has_elbow


def test_tables_built_elsewhere_play_the_same_references_and_must_match_the_trajectory():
    # execute() builds the tables in the worker process and the player in the loop's
    import pickle

    traj = _traj()
    here = ReferencePlayer(traj)
    there = ReferencePlayer(traj, pickle.loads(pickle.dumps(ReferencePlayer.tables(traj))))
    a, b = Reference(), Reference()
    here.start(1.0)
    there.start(1.0)
    for t in np.linspace(0.9, 1.0 + here.duration_s + 0.1, 157):
        here.sample(t, a)
        there.sample(t, b)
        assert np.array_equal(a.p_ee_m, b.p_ee_m) and np.array_equal(a.R_ee, b.R_ee) and np.array_equal(a.v_ee, b.v_ee)
        assert a.done == b.done
    other = minimum_jerk_task_trajectory(np.eye(4), [0.1, 0.0, 0.0], [0.0, 0.0, 0.0], 0.5, dt_s=0.01)
    with pytest.raises(ValueError, match="player tables for"):
        ReferencePlayer(traj, ReferencePlayer.tables(other))


@pytest.fixture(params=["compiled", "numpy"])
def player_impl(request):
    from hlrobot.control.reference_player import use_compiled_player

    previous = use_compiled_player(request.param == "compiled")
    yield request.param
    use_compiled_player(previous)


def _fields(ref: Reference) -> dict:
    return {k: np.array(getattr(ref, k)) for k in ("p_ee_m", "R_ee", "v_ee", "a_ee", "p_elbow_m", "v_elbow", "a_elbow", "q_rad", "qd_rad_s", "qdd_rad_s2")} | {
        k: getattr(ref, k) for k in ("has_cartesian", "has_elbow", "has_joint", "done")}


@pytest.mark.parametrize("elbow", [True, False])
def test_the_c_kernel_plays_what_the_numpy_definition_plays(elbow):
    from hlrobot.control.reference_player import use_compiled_player

    T0 = np.eye(4)
    T0[:3, 3] = [0.5, 0.0, 1.0]
    tr = minimum_jerk_task_trajectory(T0, [0.3, -0.1, 0.2], [0.4, -0.3, 0.9], 2.0, dt_s=0.01, elbow_m=[0.2, 0.0, 1.2] if elbow else None)
    n = 7
    js = JointSamples(tr.t_s, np.outer(tr.t_s, np.arange(1.0, n + 1)), np.tile(np.arange(1.0, n + 1), (tr.t_s.size, 1)), np.zeros((tr.t_s.size, n)))
    times = np.concatenate([[-0.5, 0.0], np.random.default_rng(0).uniform(0.0, 2.0, 300), [1.999, 2.0, 3.0]])
    for traj in (tr, js):
        got = {}
        for impl in (True, False):
            previous = use_compiled_player(impl)
            try:
                pl, ref = ReferencePlayer(traj), Reference()
                pl.start(0.0)
                got[impl] = [_fields(pl.sample(float(t), ref)) for t in times]
            finally:
                use_compiled_player(previous)
        for a, b in zip(got[True], got[False]):
            for key in a:
                np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-14, err_msg=key)


def test_the_c_kernel_refuses_what_it_cannot_play():
    from hlrobot.control import _player_kernel as kp

    rows, steps = np.zeros((4, 6)), np.zeros((3, 6))
    a, b = np.zeros(3), np.zeros(3)
    kp.lerp(rows, steps, 2, 0.5, a, b)
    for args, word in [((rows, steps, 3, 0.5, a, b), "segment 3"), ((rows, steps, -1, 0.5, a, b), "segment -1"),
                       ((rows, steps, 0, float("nan"), a, b), "finite"), ((rows, steps, 0, 0.5, a), "total width"),
                       ((rows, np.zeros((4, 6)), 0, 0.5, a, b), "total width"), ((rows, steps, 0, 0.5, a, np.zeros(3, dtype=np.float32)), "float64")]:
        with pytest.raises(ValueError, match=word):
            kp.lerp(*args)
    R, dlog, out = np.tile(np.eye(3), (4, 1, 1)), np.zeros((3, 3)), np.zeros((3, 3))
    kp.geodesic(R, dlog, 1, 0.25, out)
    np.testing.assert_array_equal(out, np.eye(3))
    with pytest.raises(ValueError, match="dlog"):
        kp.geodesic(R, np.zeros((4, 3)), 0, 0.5, out)
    with pytest.raises(ValueError, match="out_R"):
        kp.geodesic(R, dlog, 0, 0.5, np.zeros(3))
    with pytest.raises(TypeError, match="5 arguments"):
        kp.geodesic(R, dlog, 0, 0.5)
