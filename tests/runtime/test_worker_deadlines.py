"""A worker job that hangs or dies ends the command with one line naming it, never a silent wait."""

from __future__ import annotations

import dataclasses
import select
import types

import pytest

from hlrobot.app.session import Session
from hlrobot.config.runtime import RuntimeConfig
from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.driver.mock import MockDriver
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.runtime.loop import ControlLoop
from hlrobot.runtime.worker import Worker, WorkerError, WorkerTimeout
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import Watchdog

Q0 = [0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0]


@pytest.fixture
def loop():
    arm = lwr4_model("industrial")
    lp = ControlLoop(MockDriver(Q0, model=arm, realtime=True), arm, JointImpedance(arm, [300.0] * 7, [30.0] * 7),
                     safety=SafetyFilter(arm.limits.tau_max_nm), watchdog=Watchdog(3))
    lp.configure()
    lp.activate()
    return lp


@pytest.fixture
def worker():
    w = Worker.start()
    yield w
    w.close(timeout_s=1.0)


def test_a_hung_job_is_given_up_after_its_deadline_while_the_loop_answers(loop, worker):
    job = worker.submit("time:sleep", 60.0)
    before = loop.cycle
    with pytest.raises(WorkerTimeout, match=r"did not finish within 0\.3 s"):
        loop.run_until(job, timeout_s=0.3)
    assert loop.cycle - before > 100  # the robot got its answers meanwhile


def test_the_session_kills_a_hung_worker_and_names_the_setting(loop, worker):
    cfg = types.SimpleNamespace(runtime=dataclasses.replace(RuntimeConfig(), job_timeout_s=1.0))
    session = Session(runtime=types.SimpleNamespace(config=cfg, loop=loop), worker=worker)
    with pytest.raises(WorkerTimeout, match=r"job time:sleep did not finish within 1 s \(runtime.job_timeout_s\); the worker process \d+ was killed"):
        session.run_job("time:sleep", 60.0)
    assert worker.proc.wait(5.0) is not None


def test_a_worker_killed_during_a_job_is_named_with_its_exit_code(loop, worker):
    job = worker.submit("time:sleep", 60.0)
    loop.run(max_cycles=20)
    worker.proc.kill()
    with pytest.raises(WorkerError, match=r"job time:sleep: the worker process exited \(exit code -9\)"):
        loop.run_until(job, timeout_s=30.0)


def test_a_job_within_its_deadline_returns_its_result(loop, worker):
    job = worker.submit("math:hypot", 3.0, 4.0)
    assert loop.run_until(job, timeout_s=30.0) == pytest.approx(5.0)
    assert not loop.watchdog.tripped


def test_a_large_answer_arrives_whole_over_several_polls(worker):
    # a trajectory-sized answer is read PUMP_BYTES per poll (the loop polls between two cycles)
    from hlrobot.runtime.worker import PUMP_BYTES

    n = 3 * PUMP_BYTES // 8 + 1001  # float64s: a bit over three polls' worth
    job = worker.submit("numpy:arange", n, dtype="float64")
    polls = 0
    while not job.done():
        polls += 1
        select.select((worker.result_fd,), (), (), 5.0)
    got = job.result()
    assert got.shape == (n,) and got[0] == 0.0 and got[-1] == n - 1  # intact, in order
    assert polls >= 3  # never all at once
    assert worker.call("numpy:zeros", 3).tolist() == [0.0, 0.0, 0.0]  # the next answer is framed correctly
