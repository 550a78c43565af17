"""ControlLoop: fixed call order, cycle-boundary switches, exception -> safe hold, watchdog trips."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.control.base import TorqueController
from hlrobot.control.joint_hold import JointHold
from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.control.minimum_jerk import minimum_jerk_task_trajectory
from hlrobot.control.reference_player import ReferencePlayer
from hlrobot.driver.command import CommandMode
from hlrobot.driver.interface import ReadStatus
from hlrobot.driver.mock import MockDriver
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.runtime.loop import ControlLoop, LoopError, MotionStatus
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import TripReason, Watchdog

Q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])


@pytest.fixture(scope="module")
def arm():
    return lwr4_model("industrial")


class Calls(list):
    pass


def _spy(obj, name, calls, label):
    orig = getattr(obj, name)

    def wrapped(*a, **k):
        calls.append(label)
        return orig(*a, **k)

    setattr(obj, name, wrapped)


class ZeroTorque(TorqueController):
    name = "zero"

    def __init__(self):
        self.resets = 0
        self.updates = 0

    def reset(self, state):
        self.resets += 1

    def update(self, state, reference, dt_s, command):
        self.updates += 1
        return self._emit(state, np.zeros(7), command)


class Boom(ZeroTorque):
    name = "boom"

    def update(self, state, reference, dt_s, command):
        if self.updates >= 3:
            raise RuntimeError("controller bug")
        return super().update(state, reference, dt_s, command)


class Recorder:
    def __init__(self):
        self.cycles = 0
        self.events = []

    def on_cycle(self, cycle, state, command, reference):
        self.cycles += 1

    def on_event(self, topic, payload):
        self.events.append((topic, payload))


def _loop(arm, controller, driver=None, telemetry=None):
    drv = driver or MockDriver(Q0)
    loop = ControlLoop(drv, arm, controller, safety=SafetyFilter(arm.limits.tau_max_nm), watchdog=Watchdog(3), telemetry=telemetry)
    loop.configure()
    loop.activate()
    return loop, drv


def test_each_cycle_calls_read_watchdog_controller_safety_write_telemetry_in_order(arm):
    ctrl, tel = ZeroTorque(), Recorder()
    loop, drv = _loop(arm, ctrl, telemetry=tel)
    calls = Calls()
    _spy(drv, "read", calls, "read")
    _spy(loop.watchdog, "check", calls, "watchdog")
    _spy(ctrl, "update", calls, "controller")
    _spy(loop.safety, "filter", calls, "safety")
    _spy(drv, "write", calls, "write")
    _spy(tel, "on_cycle", calls, "telemetry")
    loop.run(max_cycles=5)
    assert calls == ["read", "watchdog", "controller", "safety", "write", "telemetry"] * 5
    assert drv.reads == drv.writes == 5  # one answer per measurement
    assert ctrl.resets == 1 and loop.timing.count == 5


def test_a_read_timeout_skips_the_cycle_and_repeated_timeouts_trip_the_watchdog(arm):
    ctrl = ZeroTorque()
    loop, drv = _loop(arm, ctrl)
    loop.run(max_cycles=2)
    drv.fail_next_reads = 3
    for _ in range(3):
        assert loop.step() is ReadStatus.TIMEOUT
    assert drv.writes == 2  # nothing answered while nothing arrived
    assert loop.watchdog.trip_reason is TripReason.MISSED_CYCLES
    loop.run(max_cycles=3)
    assert ctrl.updates == 2  # tripped: the hold controller runs, not the user's
    assert drv.last_command.joint_stiffness.min() > 0.0  # a stiff hold
    assert loop.rearm()
    loop.run(max_cycles=2)
    assert ctrl.updates == 4 and ctrl.resets == 2  # re-armed, reset at the boundary


def test_an_exception_in_the_controller_leaves_the_arm_holding(arm):
    ctrl = Boom()
    loop, drv = _loop(arm, ctrl, driver=MockDriver(Q0, model=lwr4_model("industrial")))
    with pytest.raises(RuntimeError, match="controller bug"):
        loop.run(max_cycles=100)
    # the failing cycle was answered with a hold at the current posture, then the driver left command mode
    assert drv.writes == drv.reads == 4
    cmd = drv.last_command
    assert cmd.mode is CommandMode.JOINT_IMPEDANCE
    np.testing.assert_allclose(cmd.q_rad, drv.q, atol=1e-6)
    assert cmd.joint_stiffness.min() > 0.0 and np.all(cmd.tau_nm == 0.0)
    assert drv.mode.name == "MONITOR"


def test_controller_switch_happens_at_a_cycle_boundary_with_a_reset(arm):
    a, b = ZeroTorque(), ZeroTorque()
    loop, _ = _loop(arm, a)
    loop.run(max_cycles=3)
    loop.switch_controller(b)
    assert loop.controller is a  # not before the next cycle
    loop.run(max_cycles=2)
    assert loop.controller is b and a.updates == 3 and b.updates == 2 and b.resets == 1


def test_switching_to_another_command_mode_while_commanding_is_refused(arm):
    loop, _ = _loop(arm, ZeroTorque())
    with pytest.raises(LoopError, match="monitor mode"):
        loop.switch_controller(JointHold(7, mode=CommandMode.JOINT_POSITION))


def test_run_before_activate_is_an_error(arm):
    loop = ControlLoop(MockDriver(Q0), arm, ZeroTorque(), safety=SafetyFilter(arm.limits.tau_max_nm), watchdog=Watchdog())
    with pytest.raises(LoopError, match="activate"):
        loop.run(max_cycles=1)


def test_a_non_finite_command_is_replaced_by_a_hold(arm):
    class NaN(ZeroTorque):
        def update(self, state, reference, dt_s, command):
            super().update(state, reference, dt_s, command)
            command.tau_nm[2] = np.nan
            return command

    loop, drv = _loop(arm, NaN())
    loop.run(max_cycles=3)
    assert np.isfinite(drv.last_command.tau_nm).all()
    assert loop.safety.counts["non_finite"] == 3


def test_a_motion_runs_to_completion_and_is_recorded(arm):
    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    ctrl = JointImpedance(arm, [300.0] * 7, [30.0] * 7)
    loop, _ = _loop(arm, ctrl, driver=drv)
    loop.run(max_cycles=1)
    T0 = arm.fk(drv.q, "flange")
    tr = minimum_jerk_task_trajectory(T0, [0.0, 0.0, 0.05], [0.0, 0.0, 0.0], 0.2)
    motion = loop.start_motion(ReferencePlayer(tr), settle_s=0.05)
    loop.run(until_motion_done=True)
    assert motion.status is MotionStatus.COMPLETED
    assert loop.finished == [motion]
    assert motion.recorder.n == pytest.approx(251, abs=2)  # 0.2 s + 0.05 s settle at 1 kHz


def test_torque_beyond_the_limits_is_clamped_and_counted(arm):
    class Huge(ZeroTorque):
        def update(self, state, reference, dt_s, command):
            return self._emit(state, np.full(7, 1e4), command)

    loop, drv = _loop(arm, Huge())
    loop.run(max_cycles=2)
    np.testing.assert_allclose(drv.last_command.tau_nm, arm.limits.tau_max_nm)
    assert loop.safety.counts["joint_torque"] == 14


def test_a_silent_robot_ends_the_running_motion_so_run_returns(arm):
    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    ctrl = JointImpedance(arm, [300.0] * 7, [30.0] * 7)
    loop, _ = _loop(arm, ctrl, driver=drv)
    loop.run(max_cycles=1)
    tr = minimum_jerk_task_trajectory(arm.fk(drv.q, "flange"), [0.0, 0.0, 0.05], [0.0, 0.0, 0.0], 1.0)
    motion = loop.start_motion(ReferencePlayer(tr))
    loop.run(max_cycles=10)
    drv.fail_next_reads = 10**9  # the robot stops sending
    loop.run(until_motion_done=True)
    assert motion.status is MotionStatus.ABORTED and "missed_cycles" in motion.reason


def test_a_motion_started_after_the_robot_went_silent_is_aborted_and_run_returns(arm):
    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    loop, _ = _loop(arm, JointImpedance(arm, [300.0] * 7, [30.0] * 7), driver=drv)
    loop.run(max_cycles=1)
    drv.fail_next_reads = 10**9  # the robot stops sending before the motion is started
    tr = minimum_jerk_task_trajectory(arm.fk(drv.q, "flange"), [0.0, 0.0, 0.05], [0.0, 0.0, 0.0], 1.0)
    motion = loop.start_motion(ReferencePlayer(tr))
    loop.run(until_motion_done=True)  # returned: the motion could never start
    assert motion.status is MotionStatus.ABORTED and "missed_cycles" in motion.reason and motion.recorder.n == 0


def test_a_motion_the_robot_cannot_follow_is_aborted_and_the_arm_holds(arm):
    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    ctrl = ZeroTorque()  # never tracks: the EE stays where it is
    loop = ControlLoop(drv, arm, ctrl, safety=SafetyFilter(arm.limits.tau_max_nm), watchdog=Watchdog(3),
                       max_tracking_error_m=0.01, tracking_error_cycles=20)
    loop.configure()
    loop.activate()
    loop.run(max_cycles=1)
    tr = minimum_jerk_task_trajectory(arm.fk(drv.q, "flange"), [0.0, 0.0, 0.2], [0.0, 0.0, 0.0], 1.0)
    motion = loop.start_motion(ReferencePlayer(tr))
    loop.run(until_motion_done=True)
    assert motion.status is MotionStatus.ABORTED and "tracking error" in motion.reason
    assert motion.recorder.n < 1000  # long before the reference ends
    loop.run(max_cycles=2)  # the abort takes effect from the next cycle on: the hold, not the controller
    assert drv.last_command.joint_stiffness.min() > 0.0 and ctrl.updates == 1 + motion.recorder.n  # 1: the cycle before the motion


def test_run_does_not_wait_silently_for_measurements_that_never_come(arm):
    """run(max_cycles=5) before a motion used to loop forever when the robot stopped sending."""
    from hlrobot.driver.errors import DriverError, LinkLostError

    t = [0]

    def clock() -> int:  # each call 10 ms later: the loop's own clock, no waiting in the test
        t[0] += 10_000_000
        return t[0]

    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    loop = ControlLoop(drv, arm, JointImpedance(arm, [300.0] * 7, [30.0] * 7), safety=SafetyFilter(arm.limits.tau_max_nm),
                       watchdog=Watchdog(3), clock_ns=clock, max_silence_s=0.5)
    loop.configure()
    loop.activate()
    loop.run(max_cycles=3)
    drv.fail_next_reads = 10**9
    with pytest.raises(LinkLostError, match=r"lost the robot: no valid measurement for 0\.5 s .*while waiting for 5 measurements \(0 came\); the last at robot time") as err:
        loop.run(max_cycles=5)
    assert isinstance(err.value, DriverError)  # reported as one line by the CLI
    assert drv.fail_next_reads > 10**9 - 1000  # it gave up after ~50 reads, not millions


def test_in_lockstep_one_read_timeout_is_the_stall_limit(arm):
    from hlrobot.driver.errors import LinkLostError

    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    loop = ControlLoop(drv, arm, JointImpedance(arm, [300.0] * 7, [30.0] * 7), safety=SafetyFilter(arm.limits.tau_max_nm),
                       watchdog=Watchdog(3), robot_clock_waits=True, read_timeout_s=20.1)
    loop.configure()
    loop.activate()
    loop.run(max_cycles=2)
    drv.fail_next_reads = 1
    with pytest.raises(LinkLostError, match=r"no measurement for 20\.1 s \(the robot's clock waits for answers: it stalled or exited\)"):
        loop.run(stop=lambda: False)
    assert loop.watchdog.tripped


def test_the_robot_leaving_command_mode_is_an_event_once(arm):
    from hlrobot.driver.state import InterfaceMode

    class Events:
        def __init__(self):
            self.got = []

        def on_cycle(self, *a):
            pass

        def on_event(self, topic, payload):
            self.got.append((topic, payload))

    drv = MockDriver(Q0, model=lwr4_model("industrial"))
    tel = Events()
    loop = ControlLoop(drv, arm, JointImpedance(arm, [300.0] * 7, [30.0] * 7), safety=SafetyFilter(arm.limits.tau_max_nm),
                       watchdog=Watchdog(3), telemetry=tel)
    loop.configure()
    loop.activate()
    loop.run(max_cycles=5)
    assert tel.got == []  # the first measurement's mode is not a change
    drv.mode = InterfaceMode.MONITOR  # the KRC dropped to monitor mode by itself
    loop.run(max_cycles=5)
    modes = [p for t, p in tel.got if t == "link/mode"]
    assert len(modes) == 1 and modes[0]["mode"] == "monitor" and modes[0]["previous"] == "command"
    assert modes[0]["why"] == "the robot left command mode"
