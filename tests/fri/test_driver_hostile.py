"""The driver against hostile datagrams on loopback: it locks onto the KRC's port, does not let a
far-ahead sequence counter shadow the real stream, and rejects measured positions that moved
faster than the robot can."""

from __future__ import annotations

import numpy as np

from drivers.fri.driver import FriDriver
from hlrobot.driver import Command, ReadStatus, RobotState

from .conftest import make_driver
from .fake_krc import FakeKrc


def _read(d: FriDriver, state: RobotState) -> ReadStatus:
    s = d.read(state, 0.2)
    d.write(Command())
    return s


def test_without_krc_port_the_driver_locks_onto_the_first_krc_and_refuses_other_ports() -> None:
    d = make_driver(krc_port=None)
    krc, intruder = FakeKrc(remote_port=d.local_address[1]), FakeKrc(remote_port=d.local_address[1])
    try:
        state = RobotState()
        krc.send()
        assert _read(d, state) is ReadStatus.OK
        intruder.seq = krc.seq + 50  # from another port of the KRC's host, far ahead
        intruder.send()
        assert d.read(state, 0.05) is ReadStatus.REJECTED
        assert intruder.no_answer_pending()
        for _ in range(20):  # the real stream goes on undisturbed
            krc.send()
            assert _read(d, state) is ReadStatus.OK
            assert krc.recv_answer() is not None
        assert d.link_stats()["rejects"]["foreign_source"] == 1
    finally:
        d.close()
        krc.close()
        intruder.close()


def test_a_far_ahead_sequence_counter_does_not_shadow_the_real_stream() -> None:
    d = make_driver(max_seq_jump=32)
    krc = FakeKrc(remote_port=d.local_address[1], seq=1000)
    try:
        state = RobotState()
        for _ in range(3):
            krc.send()
            assert _read(d, state) is ReadStatus.OK
        krc.send(seq=krc.seq + 50)  # one stray datagram from the KRC's own port, +50
        assert d.read(state, 0.05) is ReadStatus.REJECTED
        oks = 0
        for _ in range(49):  # without the check these would all be older than the stray one
            krc.send()
            oks += _read(d, state) is ReadStatus.OK
        assert oks == 49 and state.seq == krc.seq - 1
        assert d.link_stats()["rejects"]["seq_jump"] == 1
        # a real jump (many measurements lost) is taken once the next datagram continues it
        krc.seq += 500
        krc.send()
        assert d.read(state, 0.05) is ReadStatus.REJECTED
        krc.send()
        assert _read(d, state) is ReadStatus.OK and state.seq == krc.seq - 1
    finally:
        d.close()
        krc.close()


def test_a_position_jump_beyond_the_datasheet_speed_is_rejected_and_counted() -> None:
    d = make_driver()
    krc = FakeKrc(remote_port=d.local_address[1])
    try:
        state = RobotState()
        krc.send()
        assert _read(d, state) is ReadStatus.OK
        q_ok = state.q_rad.copy()
        krc.q_msr = krc.q_msr + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.002])  # 2 rad/s on A6 (184 deg/s): plausible
        krc.send()
        assert _read(d, state) is ReadStatus.OK
        krc.q_msr = krc.q_msr + np.array([0.05, 0, 0, 0, 0, 0, 0])  # 50 rad/s on A1 (110 deg/s)
        krc.send()
        assert d.read(state, 0.05) is ReadStatus.REJECTED
        assert np.allclose(state.q_rad[:6], q_ok[:6], atol=1e-6)  # the state keeps the last plausible position
        assert d.link_stats()["rejects"]["implausible_jump"] == 1
        # the allowance grows with the time since the last accepted measurement: a real move is
        # accepted again once the datasheet speed could have covered it (0.05 rad: 13 ms at 2 x 110 deg/s)
        statuses = []
        for _ in range(20):
            krc.send()
            statuses.append(d.read(state, 0.05))
        assert ReadStatus.OK in statuses and statuses[0] is ReadStatus.REJECTED
        assert abs(state.q_rad[0] - krc.q_msr[0]) < 1e-6
    finally:
        d.close()
        krc.close()
