"""Watchdog: each trip reason with a typed reason, latching, re-arm refused while the cause persists,
status events; statistical loss patterns (synthetic here; against the emulator in tests/bus)."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.config.runtime import WatchdogConfig
from hlrobot.control.base import TorqueController
from hlrobot.driver.interface import ReadStatus
from hlrobot.driver.mock import MockDriver
from hlrobot.driver.state import InterfaceMode, LinkQuality, RobotState
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.runtime.loop import ControlLoop
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import TripReason, Watchdog

CYCLE_NS = 1_000_000


class Link:
    """A synthetic robot link: one measurement per ``tick`` on a fake host clock."""

    def __init__(self, cfg: WatchdogConfig | None = None) -> None:
        self.now_ns = 10_000_000_000
        self.wd = Watchdog(config=cfg or WatchdogConfig(), clock_ns=lambda: self.now_ns)
        self.state = RobotState()
        self.state.mode, self.state.quality, self.state.cycle_s = InterfaceMode.COMMAND, LinkQuality.PERFECT, 0.001
        self.seq = 0

    def tick(self, *, lost: int = 0, period_ns: int | None = None, advance_t: bool = True, commanding: bool = True) -> bool:
        """Deliver the next measurement after ``lost`` lost ones."""
        self.seq = (self.seq + 1 + lost) & 0xFFFF
        self.now_ns += period_ns if period_ns is not None else CYCLE_NS * (1 + lost)
        s = self.state
        s.seq, s.t_recv_ns = self.seq, self.now_ns
        if advance_t:
            s.t_s += 0.001 * (1 + lost)
        return self.wd.check(ReadStatus.OK, s, commanding)

    def timeout(self, wait_ns: int = 20 * CYCLE_NS) -> bool:
        self.now_ns += wait_ns
        return self.wd.check(ReadStatus.TIMEOUT, self.state, True)

    def run(self, n: int) -> None:
        for _ in range(n):
            self.tick()


def test_a_healthy_link_never_trips():
    link = Link()
    for _ in range(5000):
        assert link.tick()
    assert not link.wd.tripped and link.wd.events.maxlen and not link.wd.events


def test_consecutive_read_timeouts_trip_missed_cycles():
    link = Link(WatchdogConfig(max_consecutive_missed=3, stale_state_s=1.0))
    link.run(10)
    assert link.timeout(CYCLE_NS) and link.timeout(CYCLE_NS)
    assert not link.timeout(CYCLE_NS)
    assert link.wd.trip_reason is TripReason.MISSED_CYCLES


def test_a_sequence_gap_trips_missed_cycles_but_a_short_one_does_not():
    link = Link()
    link.run(10)
    assert link.tick(lost=4)  # 4 < 5 lost in a row
    link.run(10)
    assert not link.tick(lost=5)
    assert link.wd.trip_reason is TripReason.MISSED_CYCLES
    (ev,) = link.wd.pop_events()
    assert ev.kind == "trip" and ev.value == 5 and ev.limit == 5 and "lost in a row" in ev.detail


def test_sequence_wraparound_is_not_a_gap():
    link = Link()
    link.seq = 0xFFF0
    for _ in range(40):
        assert link.tick()


def test_no_measurement_for_longer_than_stale_state_s_trips_stale_state():
    link = Link(WatchdogConfig(stale_state_s=0.02))
    link.run(10)
    assert not link.timeout(25 * CYCLE_NS)  # first timeout, but 25 ms since the last measurement
    assert link.wd.trip_reason is TripReason.STALE_STATE


def test_a_frozen_robot_timestamp_trips_stale_state():
    link = Link(WatchdogConfig(max_frozen_timestamps=3))
    link.run(10)
    assert link.tick(advance_t=False) and link.tick(advance_t=False)
    assert not link.tick(advance_t=False)
    assert link.wd.trip_reason is TripReason.STALE_STATE and "timestamp" in link.wd.trip_detail


def test_consecutive_late_periods_trip_late_cycles_and_isolated_ones_do_not():
    link = Link(WatchdogConfig(late_factor=1.5, max_consecutive_late=5))
    link.run(10)
    for _ in range(50):  # every other period late: never 5 in a row
        assert link.tick(period_ns=2 * CYCLE_NS)
        assert link.tick(period_ns=CYCLE_NS // 2)
    for _ in range(4):
        assert link.tick(period_ns=2 * CYCLE_NS)
    assert not link.tick(period_ns=2 * CYCLE_NS)
    assert link.wd.trip_reason is TripReason.LATE_CYCLES


def test_quality_below_the_minimum_trips_low_quality():
    link = Link(WatchdogConfig(min_quality="ok"))
    link.run(5)
    link.state.quality = LinkQuality.OK
    assert link.tick()
    link.state.quality = LinkQuality.BAD
    assert not link.tick()
    assert link.wd.trip_reason is TripReason.LOW_QUALITY


def test_leaving_command_mode_while_commanding_trips_and_not_while_idle():
    link = Link()
    link.state.mode = InterfaceMode.MONITOR
    assert link.tick(commanding=False)
    link.state.mode = InterfaceMode.COMMAND
    link.run(5)
    link.state.mode = InterfaceMode.MONITOR
    assert not link.tick()
    assert link.wd.trip_reason is TripReason.LEFT_COMMAND_MODE


def test_a_non_finite_state_trips():
    link = Link()
    link.run(3)
    link.state.qd_rad_s[4] = np.nan
    assert not link.tick()
    assert link.wd.trip_reason is TripReason.NON_FINITE_STATE


def test_consecutive_compute_overruns_trip():
    link = Link(WatchdogConfig(compute_budget_s=0.0005, max_consecutive_overruns=3))
    link.run(3)
    for _ in range(10):
        link.wd.note_compute(900_000)
        link.wd.note_compute(100_000)
    assert not link.wd.tripped
    for _ in range(3):
        link.wd.note_compute(900_000)
    assert link.wd.trip_reason is TripReason.COMPUTE_OVERRUN and not link.tick()


def test_by_default_a_bad_link_keeps_commanding_as_the_krc_does_and_unacceptable_trips():
    link = Link()
    link.run(5)
    link.state.quality = LinkQuality.BAD  # a burst of lost answers: the KRC still commands
    assert all(link.tick() for _ in range(100))
    link.state.quality = LinkQuality.UNACCEPTABLE  # the KRC is about to force MON
    assert not link.tick()
    assert link.wd.trip_reason is TripReason.LOW_QUALITY and "unacceptable < bad" in link.wd.trip_detail


def test_a_trip_is_latched_and_keeps_its_first_reason():
    link = Link(WatchdogConfig(min_quality="ok"))
    link.run(3)
    link.wd.trip(TripReason.ESTOP, "operator")
    link.state.quality = LinkQuality.BAD
    for _ in range(5):
        assert not link.tick()
    assert link.wd.trip_reason is TripReason.ESTOP and link.wd.trips == 1


def test_rearm_is_refused_while_the_cause_persists_then_accepted():
    link = Link(WatchdogConfig(min_quality="ok"))
    link.run(3)
    link.state.quality = LinkQuality.BAD
    assert not link.tick()
    r = link.wd.rearm()
    assert not r and r.reason is TripReason.LOW_QUALITY and "bad" in r.detail
    assert link.wd.tripped
    link.state.quality = LinkQuality.OK
    link.tick()
    r = link.wd.rearm()
    assert r and r.reason is TripReason.NONE and not link.wd.tripped
    assert link.tick()
    kinds = [(e.kind, e.reason) for e in link.wd.pop_events()]
    assert kinds == [("trip", TripReason.LOW_QUALITY), ("rearm_refused", TripReason.LOW_QUALITY), ("rearm", TripReason.LOW_QUALITY)]


def test_rearm_after_an_estop_is_refused_while_the_link_is_dead():
    link = Link()
    link.run(3)
    link.wd.trip(TripReason.ESTOP)
    link.now_ns += 100 * CYCLE_NS
    r = link.wd.rearm()
    assert not r and r.reason is TripReason.STALE_STATE
    link.tick()
    assert link.wd.rearm()


def test_status_reports_the_reason_and_counters():
    link = Link()
    link.run(3)
    link.wd.trip(TripReason.ESTOP, "from the bus")
    st = link.wd.status()
    assert st["armed"] is False and st["reason"] == "estop" and st["detail"] == "from the bus" and st["trips"] == 1
    assert st["quality"] == "perfect" and st["state_age_s"] == 0.0


@pytest.mark.parametrize("loss, trips", [(0.01, False), (0.20, True)])
def test_random_measurement_loss(loss, trips):
    """Loss alone, quality left PERFECT: 1 % never loses 5 in a row nor makes 5 late periods in a
    row in 60 s; 20 % does within seconds (P(5 late in a row) = 0.2^5 per cycle)."""
    link = Link()
    rng = np.random.default_rng(7)
    for _ in range(60_000):
        lost = 0
        while rng.random() < loss:
            lost += 1
        link.tick(lost=lost)
        if link.wd.tripped:
            break
    assert link.wd.tripped is trips
    if trips:
        assert link.wd.trip_reason in (TripReason.LATE_CYCLES, TripReason.MISSED_CYCLES)


# ---- through the loop ----------------------------------------------------------------------------
class Zero(TorqueController):
    name = "zero"

    def update(self, state, reference, dt_s, command):
        return self._emit(state, np.zeros(7), command)


def test_the_loop_reports_compute_time_and_an_overrun_trip_holds():
    arm = lwr4_model("industrial")
    wd = Watchdog(config=WatchdogConfig(compute_budget_s=1e-5, max_consecutive_overruns=2))
    loop = ControlLoop(MockDriver([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0]), arm, Zero(), safety=SafetyFilter(arm.limits.tau_max_nm), watchdog=wd)
    loop.configure()
    loop.activate()
    loop.run(max_cycles=5)
    assert wd.last_compute_ns > 0
    assert wd.trip_reason is TripReason.COMPUTE_OVERRUN and loop.holding
    assert loop.driver.last_command.joint_stiffness.min() > 0.0


def test_without_host_clock_checks_only_the_link_is_judged():
    """For simulated robot clocks (lockstep emulator, mock driver): ``Watchdog(n)`` / ``Watchdog()``."""
    for link in (Link(WatchdogConfig(host_clock_checks=False)), _bare(Watchdog(3))):
        link.run(3)
        for _ in range(20):
            assert link.tick(period_ns=10 * CYCLE_NS)  # slow periods: not late
            link.wd.note_compute(50_000_000)  # 50 ms compute: not an overrun
        assert link.timeout(500 * CYCLE_NS)  # long silence, one timeout: not stale
        assert link.tick(lost=2) and not link.wd.tripped
        assert not link.tick(lost=link.wd.config.max_consecutive_missed)  # lost measurements still trip
        assert link.wd.trip_reason is TripReason.MISSED_CYCLES


def _bare(wd: Watchdog) -> Link:
    link = Link()
    wd._clock = lambda: link.now_ns  # the same fake host clock
    link.wd = wd
    return link
