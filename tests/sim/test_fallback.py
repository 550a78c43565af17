"""CMD -> MON when the remote stops answering; back to CMD only through the handshake."""

from __future__ import annotations

import time

import numpy as np
import pytest

from drivers.fri.constants import CmdFlag, FriQuality, FriState
from hlrobot.driver import InterfaceMode, ReadStatus
from tests.sim.support import RawSimThread, SimThread

pytestmark = pytest.mark.sim
MAX_MISSES = 5
TIMEOUT_S = 0.1  # lockstep answer timeout: long enough that a loaded host does not miss by accident
JI_FLAGS = int(CmdFlag.JNTPOS | CmdFlag.JNTTRQ | CmdFlag.JNTSTIFF | CmdFlag.JNTDAMP)


def test_silent_remote_forces_mon_the_arm_rests_and_restart_needs_the_handshake():
    with RawSimThread(mailbox="stanford", initial_strategy="joint_impedance", max_consecutive_misses=MAX_MISSES, lockstep_answer_timeout_s=TIMEOUT_S) as sim:
        r = sim.remote
        zeros = np.zeros(7)

        def start(m, tau=zeros):
            r.answer(JI_FLAGS, {15: 30, 16: 10}, jnt_stiffness=zeros, jnt_damping=zeros, add_jnt_trq=tau)

        m = r.recv()
        while m.state != FriState.CMD:
            start(m)
            m = r.recv()
        push = np.array([3.0, -3.0, 1.0, 1.0, 0.1, 0.1, 0.05])  # the arm moves when CMD ends
        for _ in range(100):
            start(m, push)
            m = r.recv()
        last_answered = m.send_seq_count - 1
        assert np.abs(m.msr_jnt_pos - m.cmd_jnt_pos).max() > 0.005
        time.sleep(3 * MAX_MISSES * TIMEOUT_S)  # silence: in lockstep every unanswered cycle waits TIMEOUT_S
        m = r.drain()  # the newest of what the KRC sent meanwhile
        assert m is not None and m.state == FriState.MON
        start(m)  # the remote resumes, still writing "start" ...
        for _ in range(400):
            m = r.recv()
            assert m.state != FriState.CMD, "re-entered CMD without a new handshake"
            start(m)
        # ... and the arm has come to rest at the KRC's hold position
        q_a = m.msr_jnt_pos.copy()
        for _ in range(50):
            m = r.recv()
            start(m)
        assert np.abs(m.msr_jnt_pos - q_a).max() < 1e-4
        assert m.quality >= FriQuality.OK
        # the program still counts itself started ($FRI_TO_INT[16] = 20): the handshake is a stop
        # (20) until it reports open (10), then start again (FRIControl.src, polled every 50 ms)
        assert int(m.krl_int[15]) == 20
        for _ in range(2000):
            m = r.recv()
            if int(m.krl_int[15]) == 10:
                break
            r.answer(JI_FLAGS, {15: 30, 16: 20}, jnt_stiffness=zeros, jnt_damping=zeros)
        assert int(m.krl_int[15]) == 10 and m.state == FriState.MON
        for _ in range(2000):
            start(m)
            m = r.recv()
            if m.state == FriState.CMD:
                break
        assert m.state == FriState.CMD
    s = sim.summary
    fb = [t for t in s["transitions"] if t["reason"].endswith("consecutive missing answers")]
    assert len(fb) == 1 and fb[0]["reason"] == f"{MAX_MISSES} consecutive missing answers"
    # it fell back on the MAX_MISSES-th cycle without an answer
    assert fb[0]["cycle"] - (last_answered - s["transitions"][0]["cycle"]) == MAX_MISSES
    assert s["fallbacks"] == {"missing answers": 1}
    assert s["ignored_start_requests"] >= 5  # one per 50 ms poll while it kept writing "start"


def test_fri_driver_recovers_through_activate_after_a_fallback():
    with SimThread(strategy="joint_impedance", max_consecutive_misses=MAX_MISSES, lockstep_answer_timeout_s=TIMEOUT_S) as s:
        s.activate()
        s.cycle(50)
        time.sleep(3 * MAX_MISSES * TIMEOUT_S)  # the remote stalls
        status = s.read()
        while status is not ReadStatus.STATE_CHANGED and s.state.mode is InterfaceMode.COMMAND:
            status = s.read()
        assert s.state.mode is InterfaceMode.MONITOR
        s.driver.deactivate()
        s.activate()  # FriDriver re-arms the KRL start request, then starts
        assert s.state.mode is InterfaceMode.COMMAND
        s.cycle(20)
    assert s.summary["fallbacks"] == {"missing answers": 1}
    assert [t["to"] for t in s.summary["transitions"]].count("CMD") == 2


@pytest.mark.parametrize("kernel, sign", [
    ("compiled", (1, 1, 1, 1, -1, -1, 1)),
    ("compiled", (1, -1, 1, -1, 1, 1, -1)),
    ("compiled", (-1, -1, -1, -1, 1, -1, -1)),
    ("python", (1, 1, 1, 1, -1, -1, 1)),
])
def test_the_hold_after_a_fallback_from_full_speed_stays_within_the_datasheet_speeds(kernel, sign):
    """Every joint at ~0.8 of its datasheet speed, then the remote goes silent: the KRC falls back
    to MON and brakes. A step to the measured position with zero velocity used to saturate the
    drives and throw coupled joints to 1.4-1.8x their datasheet speed."""
    from hlrobot.model.lwr4 import lwr4_model

    qd_max = np.asarray(lwr4_model("anthropomorphic").limits.qd_max_rad_s)
    stop_time_s = 0.3
    with RawSimThread(mailbox="stanford", initial_strategy="joint_position", max_consecutive_misses=MAX_MISSES,
                      lockstep_answer_timeout_s=0.01, physics_kernel=kernel, hold_stop_time_s=stop_time_s) as sim:
        r, krc = sim.remote, sim.server.krc
        m = r.recv()
        while m.state != FriState.CMD:
            r.answer(int(CmdFlag.JNTPOS), {15: 30, 16: 10})
            m = r.recv()
        q, v_top = m.msr_jnt_pos.copy(), 0.78 * qd_max * np.asarray(sign, dtype=float)
        for k in range(400):  # ramp every joint up to 0.78 of its datasheet speed in 0.3 s, then cruise
            q = q + v_top * min(1.0, (k + 1) / 300) * 1e-3
            r.answer(int(CmdFlag.JNTPOS), {15: 30, 16: 10}, jnt_pos=q)
            m = r.recv()
        assert m.state == FriState.CMD
        at_fallback = krc.max_velocity_ratio  # the fastest any joint went before (physics rate)
        krc.max_velocity_ratio = 0.0  # the server waits for our answer: nothing runs meanwhile
        history = [r.recv().msr_jnt_pos.copy() for _ in range(700)]  # silence: fallback, braking, hold
    s = sim.summary
    assert s["fallbacks"] == {"missing answers": 1}
    assert 0.75 < at_fallback < 0.9
    after = s["limits"]["max_velocity_ratio"]
    assert after <= 1.0, f"the hold drove a joint to {after:.2f}x its datasheet speed"
    assert after <= at_fallback + 0.02  # braking never speeds a joint up
    # it came to rest within the ramp's time (0.78 of full speed: 0.23 s) and a settling margin
    qd_end = (history[-1] - history[-2]) / 1e-3
    assert np.abs(qd_end).max() < 1e-3
    t_rest = next(i for i in range(1, len(history)) if np.all(np.abs(history[i] - history[i - 1]) / 1e-3 < 0.01 * qd_max))
    assert t_rest * 1e-3 < MAX_MISSES * 0.001 + stop_time_s + 0.1
