"""The two KRL mailbox conventions, KRC side."""

from __future__ import annotations

import numpy as np

from drivers.fri.constants import ControlStrategy, FriState
from sim_server.krl_program import make_krl_program

MON, CMD, OFF = FriState.MON, FriState.CMD, FriState.OFF


def _frm(**kv: int) -> np.ndarray:
    a = np.zeros(16, dtype=np.int32)
    for k, v in kv.items():
        a[int(k[1:]) - 1] = v  # "i16" -> $FRI_FRM_INT[16]
    return a


def test_fri_first_app_start_stop_and_quit_code():
    p = make_krl_program("fri_first_app")
    assert not p.read(_frm(i1=1), MON).start
    assert p.read(_frm(i1=10), MON).start
    assert not p.read(_frm(i1=10), CMD).stop
    assert p.read(_frm(i1=1), CMD).stop
    to = np.zeros(16, dtype=np.int32)
    p.write(to, MON, ControlStrategy.JOINT_POSITION, ending=False)
    assert to[0] == 0
    p.write(to, MON, ControlStrategy.JOINT_POSITION, ending=True)
    assert to[0] == -1


def test_stanford_program_polls_every_50_ms_after_its_message():
    p = make_krl_program("stanford")
    p.on_open(0.0)
    assert not p.read(_frm(i15=30, i16=10), MON, 0.29).start  # friOpen's message (0.3 s) is still shown
    r = p.read(_frm(i15=30, i16=10), MON, 0.30)
    assert r.start and r.strategy is ControlStrategy.JOINT_IMPEDANCE
    assert not p.read(_frm(i15=30, i16=10), MON, 0.33).start  # the next poll is 50 ms later
    assert p.read(_frm(i15=30, i16=10), MON, 0.35).start  # the KRC refused (quality): asked again
    p.on_started(0.35)
    assert not p.read(_frm(i16=20), CMD, 0.60).stop  # friStart's message until 0.65 s
    assert p.read(_frm(i16=20), CMD, 0.65).stop
    p.on_stopped(0.65)
    to = np.zeros(16, dtype=np.int32)
    p.write(to, MON, ControlStrategy.CARTESIAN_IMPEDANCE, False)
    assert (to[14], to[15]) == (30, 10)  # close code, program open


def test_stanford_close_code_alternates_so_a_stale_close_cannot_end_the_next_run():
    p = make_krl_program("stanford", poll_s=0.0, message_s=0.0)
    p.on_open(0.0)
    assert p.close_code == 30
    assert not p.read(_frm(i16=40), MON, 0.0).close  # not this run's code
    r = p.read(_frm(i16=30), MON, 0.1)
    assert r.close
    to = np.zeros(16, dtype=np.int32)
    p.write(to, MON, ControlStrategy.JOINT_POSITION, ending=True)
    assert to[15] == 30
    p.on_open(1.0)  # the program restarts while the mailbox still holds 30
    assert p.close_code == 40
    assert not p.read(_frm(i16=30), MON, 1.0).close
    assert p.read(_frm(i16=40), MON, 1.1).close
    p.on_open(2.0)  # ... and with 40 in the mailbox it takes 30
    assert p.close_code == 30


def test_stanford_after_a_fallback_the_program_is_still_started_a_stop_comes_first():
    p = make_krl_program("stanford", poll_s=0.0, message_s=0.0)
    p.on_open(0.0)
    assert p.read(_frm(i16=10), MON, 0.0).start
    p.on_started(0.0)
    p.on_fallback()  # the KRC dropped to MON by itself; the program did not call friStop
    to = np.zeros(16, dtype=np.int32)
    p.write(to, MON, ControlStrategy.JOINT_POSITION, False)
    assert to[15] == 20  # still "started" as far as the program knows
    assert not p.read(_frm(i16=10), MON, 0.1).start and not p.read(_frm(i16=0), MON, 0.2).start
    assert p.ignored_starts == 1
    assert p.read(_frm(i16=20), MON, 0.3).stop  # friStop: open again
    p.write(to, MON, ControlStrategy.JOINT_POSITION, False)
    assert to[15] == 10
    assert p.read(_frm(i16=10), MON, 0.4).start


def test_fri_first_app_after_a_fallback_start_needs_a_new_edge():
    p = make_krl_program("fri_first_app")
    start, idle = _frm(i1=10), _frm(i1=1)
    assert p.read(start, MON).start
    p.on_fallback()
    assert not p.read(start, MON).start and not p.read(start, MON).start
    assert p.ignored_starts == 2
    assert not p.read(idle, MON).start
    assert p.read(start, MON).start
    p.on_fallback()
    p.on_open()  # a fresh friOpen arms again
    assert p.read(start, MON).start
    assert not p.read(None, MON).start  # no fresh command: no request
