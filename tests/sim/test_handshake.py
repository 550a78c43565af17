"""MON -> CMD handshakes over loopback UDP with both KRL mailbox conventions (lockstep)."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.fri.constants import CmdFlag, FriQuality, FriState
from hlrobot.driver import InterfaceMode
from tests.sim.support import RawSimThread, SimThread

pytestmark = pytest.mark.sim


def _smooth(a: float) -> float:
    a = min(max(a, 0.0), 1.0)
    return a * a * (3.0 - 2.0 * a)


@pytest.mark.parametrize("mailbox", ["stanford", "fri_first_app"])
def test_fri_driver_handshake_and_joint_position_move(mailbox):
    with SimThread(mailbox=mailbox, strategy="joint_position") as s:
        s.activate()
        assert s.state.mode is InterfaceMode.COMMAND and s.state.strategy == 1
        q0 = s.state.q_rad.copy()
        target = q0 + np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.2, 0.5])
        n = 1200
        for k in range(n + 300):
            s.command.q_rad[:] = q0 + _smooth(k / n) * (target - q0)
            s.cycle()
        assert np.abs(s.state.q_rad - target).max() < 1e-3
        assert np.abs(s.state.qd_rad_s).max() < 1e-2
        s.driver.deactivate()
        s.read()
        assert s.state.mode is InterfaceMode.MONITOR
    summary = s.summary
    reasons = [(t["from"], t["to"], t["reason"]) for t in summary["transitions"]]
    assert ("MON", "CMD", "friStart") in reasons and ("CMD", "MON", "stop request") in reasons
    assert summary["fallbacks"] == {} and summary["link"]["rejected"] == {}


def test_stanford_remote_selects_the_strategy_in_mon():
    with SimThread(mailbox="stanford", strategy="joint_impedance", initial_strategy="joint_position") as s:
        s.activate()
        assert s.state.strategy == 3
        assert int(s.driver.measurement.krl_int[14]) == 30 and int(s.driver.measurement.krl_int[15]) == 20


def _until(sim: RawSimThread, predicate, answer, max_cycles: int = 2000):
    r = sim.remote
    for _ in range(max_cycles):
        m = r.recv()
        if predicate(m):
            return m
        answer(m)
    raise AssertionError("condition not reached")


def test_kuka_fri_first_app_remote_protocol():
    """As KUKA's friFirstApp remote: $FRI_FRM_INT[1] = 1 each cycle, 10 once quality >= OK."""
    with RawSimThread(mailbox="fri_first_app", initial_strategy="joint_position") as sim:
        r = sim.remote
        flags = int(CmdFlag.JNTPOS)

        def kuka(m):
            r.answer(flags, {1: 10 if m.quality >= FriQuality.OK else 1})

        m = _until(sim, lambda m: m.state == FriState.CMD, kuka)
        assert m.control == 1 and int(m.krl_int[0]) == 0
        sim.server.request_stop()
        m = _until(sim, lambda m: int(m.krl_int[0]) == -1, kuka)  # the KRL program tells the remote to quit
        assert m.state == FriState.MON
    assert sim.summary["final_state"] == "OFF"


def test_stanford_remote_protocol_start_stop_close_and_reopen():
    """The Stanford library's sequence against FRIControl.src: start, stop, then close by writing
    the close code back; the reopened program takes 40 as its code, so the stale 30 still in the
    mailbox does not close it again."""
    with RawSimThread(mailbox="stanford", initial_strategy="joint_position", reopen_after_close_s=0.05) as sim:
        r = sim.remote
        flags = int(CmdFlag.JNTPOS)
        m = r.recv()
        assert int(m.krl_int[14]) == 30 and int(m.krl_int[15]) == 10  # close code 30, program open
        t_open = m.timestamp
        m = _until(sim, lambda m: m.state == FriState.CMD, lambda m: r.answer(flags, {15: 10, 16: 10}))
        assert int(m.krl_int[15]) == 20 and int(m.krl_int[14]) == 30  # $FRI_TO_INT[15] stays the close code
        assert m.timestamp - t_open >= 0.3  # the program shows its friOpen message before it polls
        t_start = m.timestamp
        m = _until(sim, lambda m: m.state == FriState.MON, lambda m: r.answer(flags, {15: 10, 16: 20}))
        assert int(m.krl_int[15]) == 10 and m.timestamp - t_start >= 0.3  # friStart's message, then the poll
        code = int(m.krl_int[14])
        m = _until(sim, lambda m: int(m.krl_int[15]) == 30, lambda m: r.answer(flags, {15: 10, 16: code}))  # the library's close
        seq_closed = m.send_seq_count
        # after the quit-code cycles the interface is OFF, then the KRL program reopens it; the
        # remote keeps writing its old close code 30: the new program's code is 40
        m = _until(sim, lambda m: int(m.krl_int[15]) == 10, lambda m: r.answer(flags, {16: 30}))
        assert m.state == FriState.MON and m.quality == FriQuality.UNACCEPTABLE
        assert m.send_seq_count != seq_closed and int(m.krl_int[14]) == 40
        for _ in range(600):  # 0.6 s: several polls; the stale 30 does not close the new run
            r.answer(flags, {16: 30})
            m = r.recv()
        assert int(m.krl_int[15]) == 10 and m.state == FriState.MON
        m = _until(sim, lambda m: int(m.krl_int[15]) == 30, lambda m: r.answer(flags, {16: 40}))  # its own code closes it
    states = [(t["from"], t["to"]) for t in sim.summary["transitions"]]
    assert states[:6] == [("OFF", "MON"), ("MON", "CMD"), ("CMD", "MON"), ("MON", "OFF"), ("OFF", "MON"), ("MON", "OFF")]


@pytest.mark.parametrize("deactivate_first", [True, False])
def test_the_fri_driver_closes_the_stanford_way(deactivate_first):
    """close() writes the program's close code back (FRIControl.src ends FRI with friClose)."""
    from tests.sim.support import SimThread

    with SimThread(mailbox="stanford", strategy="joint_impedance") as s:
        s.activate()
        s.cycle(50)
        if deactivate_first:
            s.driver.deactivate()
        s.driver.close()  # from CMD: friStop first, then the close code
        summary = s.stop()
    reasons = [t["reason"] for t in summary["transitions"]]
    assert "close request (mailbox)" in reasons, reasons
    assert summary["transitions"][-1]["to"] == "OFF"
