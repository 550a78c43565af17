"""runtime.worker_placement: per job, beside the loop when someone else keeps the other CPUs busy
(measured from /proc/stat minus the worker's own time), on the other CPUs otherwise."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from hlrobot.runtime import worker_placement as wp


class Clock:
    """Scripted /proc readings: jiffies of the other CPUs (busy, total), of the worker (pid 123)
    and of the session's emulator (pid 7)."""

    def __init__(self) -> None:
        self.busy = self.total = self.worker = self.emulator = 0

    def advance(self, total: int, others_busy: int, worker: int, emulator: int = 0) -> None:
        self.total += total
        self.busy += others_busy + worker + emulator
        self.worker += worker
        self.emulator += emulator


@pytest.fixture
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(wp, "cpu_times", lambda cpus: (c.busy, c.total))
    monkeypatch.setattr(wp, "process_jiffies", lambda pid: c.emulator if pid == 7 else c.worker)
    monkeypatch.setattr(wp.WorkerPlacement, "_apply", lambda self, where: setattr(self, "current", where))
    return c


def test_auto_moves_the_worker_beside_the_loop_while_someone_else_is_busy_and_back(clock):
    p = wp.WorkerPlacement("auto", (1,), (0,), worker_pid=123)
    clock.advance(100, others_busy=5, worker=60)  # only the worker's own warm-up: idle otherwise
    assert p.choose() == "others"
    clock.advance(100, others_busy=90, worker=0)  # a CPU-bound neighbour appeared
    assert p.choose() == "loop" and p.last_busy == pytest.approx(0.9)
    clock.advance(100, others_busy=95, worker=0)
    assert p.choose() == "loop"
    clock.advance(100, others_busy=3, worker=0)  # it went away
    assert p.choose() == "others"
    assert p.counts == {"others": 2, "loop": 2}


def test_the_sessions_own_emulator_is_not_a_neighbour(clock):
    # the emulator's start-up on the other CPUs (imports, compiling its model) once placed the
    # first IK job beside the loop on an idle machine
    p = wp.WorkerPlacement("auto", (1,), (0,), worker_pid=123)
    p.add_own(7)
    clock.advance(100, others_busy=2, worker=10, emulator=80)
    assert p.choose() == "others" and p.last_busy == pytest.approx(0.02)
    clock.advance(100, others_busy=90, worker=0, emulator=20)  # a real neighbour still counts
    assert p.choose() == "loop"


def test_a_window_too_short_to_measure_keeps_the_last_decision(clock):
    p = wp.WorkerPlacement("auto", (1,), (0,), worker_pid=123)
    short = int(wp.MIN_WINDOW_S * wp._HZ) - 1
    clock.advance(short, others_busy=short, worker=0)  # a few jiffies, all busy: no evidence yet
    assert p.choose() == "others" and p.last_busy is None
    clock.advance(100, others_busy=90, worker=0)  # the window keeps growing from the last decision
    assert p.choose() == "loop" and p.last_busy == pytest.approx((90 + short) / (100 + short))


def test_fixed_modes_and_no_pinned_loop(clock):
    assert wp.WorkerPlacement("loop", (1,), (0,), worker_pid=1).choose() == "loop"
    assert wp.WorkerPlacement("others", (1,), (0,), worker_pid=1).choose() == "others"
    inactive = wp.WorkerPlacement("auto", None, (0,), worker_pid=1)
    clock.advance(100, others_busy=100, worker=0)
    assert not inactive.active and inactive.choose() == "others"
    with pytest.raises(ValueError, match="allowed: auto, others, loop"):
        wp.WorkerPlacement("fast", (1,), (0,), worker_pid=1)


@pytest.mark.skipif(not hasattr(os, "sched_getaffinity") or len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs")
def test_the_worker_process_is_really_pinned():
    cpus = sorted(os.sched_getaffinity(0))
    proc = subprocess.Popen([sys.executable, "-c", "import time, threading; threading.Thread(target=time.sleep, args=(30,)).start(); time.sleep(30)"])
    try:
        p = wp.WorkerPlacement("loop", (cpus[-1],), (cpus[0],), worker_pid=proc.pid)
        p.choose()
        for tid in os.listdir(f"/proc/{proc.pid}/task"):
            assert os.sched_getaffinity(int(tid)) == {cpus[-1]}
    finally:
        proc.kill()
        proc.wait()


def test_cpu_times_reads_this_machine():
    got = wp.cpu_times((0,))
    assert got is None or (0 <= got[0] <= got[1] and got[1] > 0)
    assert wp.process_jiffies(os.getpid()) is None or wp.process_jiffies(os.getpid()) >= 0
