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
        # the handshake: one answer without "start" (to a fresh measurement: a second answer to one
        # already answered comes late in lockstep and is not the KRL program's input), then "start" again
        m = r.recv()
        r.answer(JI_FLAGS, {15: 30, 16: 0}, jnt_stiffness=zeros, jnt_damping=zeros)
        for _ in range(1000):
            m = r.recv()
            if m.state == FriState.CMD:
                break
            start(m)
        assert m.state == FriState.CMD
    s = sim.summary
    fb = [t for t in s["transitions"] if t["reason"].endswith("consecutive missing answers")]
    assert len(fb) == 1 and fb[0]["reason"] == f"{MAX_MISSES} consecutive missing answers"
    # it fell back on the MAX_MISSES-th cycle without an answer
    assert fb[0]["cycle"] - (last_answered - s["transitions"][0]["cycle"]) == MAX_MISSES
    assert s["fallbacks"] == {"missing answers": 1}
    assert s["ignored_start_requests"] > 300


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
