"""Watchdog: trips to a safe stop on a sick link, an insane state or a slow controller.

Checked every cycle by the runtime, after the read and before the controller (``check``), and
told each cycle's compute time after the write (``note_compute``). While the runtime is
commanding, it trips on (first match wins, in this order):

- ``NON_FINITE_STATE``  — NaN/inf in q, qd, tau_msr or the robot's commanded q;
- ``MISSED_CYCLES``     — ``max_consecutive_missed`` measurements lost in a row: consecutive read
  timeouts/rejects, or a gap in the robot's sequence counter of that many datagrams;
- ``STALE_STATE``       — the newest measurement is older than ``stale_state_s`` (host clock,
  checked on read timeouts), or the robot timestamp did not advance ``max_frozen_timestamps``
  measurements in a row;
- ``LATE_CYCLES``       — ``max_consecutive_late`` measurement periods in a row longer than
  ``late_factor`` x the robot's cycle (host receive times);
- ``LOW_QUALITY``       — the robot rates the link below ``min_quality``;
- ``LEFT_COMMAND_MODE`` — the robot left command mode (e.g. the KRC fell back to MON);
- ``COMPUTE_OVERRUN``   — ``max_consecutive_overruns`` cycles in a row over ``compute_budget_s``;
- ``ESTOP``             — :meth:`trip` from the e-stop (bus or CLI) through ``ControlLoop.estop``;
- ``STALL``             — tripped by the runtime when a robot whose clock waits for each answer
  (the emulator in lockstep) sent nothing for the whole (generous) read timeout.

``host_clock_checks: false`` leaves out the three checks that use the host clock (late periods,
stale state by age, compute overruns), for robots whose clock is simulated and waits for the
runtime (the emulator in lockstep, the mock driver); the others still apply.

A trip is latched: the runtime holds until :meth:`rearm`, which refuses (returns a false
:class:`RearmResult` naming the cause) while any trip condition still holds. Every trip, re-arm
and refused re-arm is queued as a :class:`WatchdogEvent` for telemetry.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import deque
from dataclasses import dataclass
from enum import Enum
from typing import Callable

from hlrobot.config.runtime import WatchdogConfig
from hlrobot.driver.interface import ReadStatus
from hlrobot.driver.state import InterfaceMode, LinkQuality, RobotState

_SEQ_MASK = 0xFFFF
_SEQ_HALF = 0x8000


class TripReason(str, Enum):
    NONE = "none"
    NON_FINITE_STATE = "non_finite_state"
    MISSED_CYCLES = "missed_cycles"
    STALE_STATE = "stale_state"
    LATE_CYCLES = "late_cycles"
    LOW_QUALITY = "low_quality"
    LEFT_COMMAND_MODE = "left_command_mode"
    COMPUTE_OVERRUN = "compute_overrun"
    ESTOP = "estop"
    STALL = "stall"  # a robot whose clock waits for answers (lockstep emulator) sent nothing for the stall timeout


@dataclass(frozen=True)
class WatchdogEvent:
    kind: str  # "trip", "rearm" or "rearm_refused"
    reason: TripReason
    detail: str
    value: float
    limit: float
    t_ns: int  # host monotonic clock
    t_s: float  # robot time of the newest measurement

    def to_dict(self) -> dict:
        return {
            "event": self.kind, "reason": self.reason.value, "detail": self.detail, "value": self.value,
            "limit": self.limit, "t_ns": self.t_ns, "t_s": self.t_s,
        }


@dataclass(frozen=True)
class RearmResult:
    """Truthy when the watchdog is armed again; otherwise ``reason``/``detail`` say what persists."""

    ok: bool
    reason: TripReason = TripReason.NONE
    detail: str = ""

    def __bool__(self) -> bool:
        return self.ok


def state_is_finite(state: RobotState) -> bool:
    """q, qd, tau_msr and q_cmd finite (a sum of Python floats is cheaper than four numpy reductions)."""
    return math.isfinite(
        sum(state.q_rad.tolist()) + sum(state.qd_rad_s.tolist()) + sum(state.tau_msr_nm.tolist()) + sum(state.q_cmd_rad.tolist())
    )


class Watchdog:
    """``Watchdog(config=WatchdogConfig(...))`` / :meth:`from_config`: every check (the runtime's).

    Without a config (``Watchdog()``, or ``Watchdog(n)`` for ``max_consecutive_missed=n``) it
    checks the link only, not the host clock (``host_clock_checks=False``): for tests and tools
    on simulated clocks, like ``SafetyFilter(tau_max)`` is the torque-only filter.
    """

    def __init__(
        self, max_consecutive_missed: int | None = None, *, config: WatchdogConfig | None = None,
        clock_ns: Callable[[], int] = time.monotonic_ns,
    ) -> None:
        cfg = config or WatchdogConfig(host_clock_checks=False)
        if max_consecutive_missed is not None:
            if max_consecutive_missed < 1:
                raise ValueError(f"max_consecutive_missed must be >= 1 (got {max_consecutive_missed})")
            cfg = dataclasses.replace(cfg, max_consecutive_missed=int(max_consecutive_missed))
        self.config = cfg
        self.max_consecutive_missed = cfg.max_consecutive_missed
        self._min_quality = LinkQuality[cfg.min_quality.upper()]
        self._stale_ns = int(cfg.stale_state_s * 1e9)
        self._budget_ns = int(cfg.compute_budget_s * 1e9)
        self._host = cfg.host_clock_checks
        self._clock = clock_ns
        self.events: deque[WatchdogEvent] = deque(maxlen=cfg.max_events)
        self.trip_reason = TripReason.NONE
        self.trip_detail = ""
        self.trips = 0
        self.consecutive_missed = 0  # read timeouts/rejects in a row (the current run)
        self.last_gap_lost = 0  # datagrams lost before the newest measurement (sequence gap)
        self.lost_total = 0  # measurements lost (sequence gaps) since construction
        self.missed_total = 0  # reads without a valid measurement since construction
        self.consecutive_late = 0
        self.consecutive_frozen = 0
        self.consecutive_overruns = 0
        self.last_period_ns = 0
        self.last_compute_ns = 0
        self._commanding = False
        self._have_prev = False
        self._prev_seq = 0
        self._prev_recv_ns = 0
        self._prev_t_s = 0.0
        self._last_recv_ns = 0
        self._last_t_s = 0.0
        self._last_read_ok = True
        self._last_finite = True
        self._last_mode = InterfaceMode.OFF
        self._last_quality = LinkQuality.UNACCEPTABLE

    @classmethod
    def from_config(cls, cfg: WatchdogConfig, clock_ns: Callable[[], int] = time.monotonic_ns) -> "Watchdog":
        return cls(config=cfg, clock_ns=clock_ns)

    @property
    def tripped(self) -> bool:
        return self.trip_reason is not TripReason.NONE

    # ---- trips and re-arm ---------------------------------------------------------------------
    def trip(self, reason: TripReason, detail: str = "", value: float = math.nan, limit: float = math.nan) -> None:
        """Latch a trip (the first reason is kept until :meth:`rearm`)."""
        if self.tripped or reason is TripReason.NONE:
            return
        self.trip_reason, self.trip_detail = reason, detail
        self.trips += 1
        self.events.append(WatchdogEvent("trip", reason, detail, float(value), float(limit), self._clock(), self._last_t_s))

    def rearm(self) -> RearmResult:
        """Clear a trip unless a trip condition still holds (then nothing changes)."""
        reason, detail = self._persisting_cause()
        if reason is not TripReason.NONE:
            self.events.append(WatchdogEvent("rearm_refused", reason, detail, math.nan, math.nan, self._clock(), self._last_t_s))
            return RearmResult(False, reason, detail)
        was = self.trip_reason
        self.trip_reason, self.trip_detail = TripReason.NONE, ""
        self.consecutive_missed = self.consecutive_late = self.consecutive_frozen = self.consecutive_overruns = 0
        self.events.append(WatchdogEvent("rearm", was, f"re-armed (was: {was.value})", math.nan, math.nan, self._clock(), self._last_t_s))
        return RearmResult(True, TripReason.NONE, f"re-armed (was: {was.value})")

    def _persisting_cause(self) -> tuple[TripReason, str]:
        c = self.config
        if not self._last_finite:
            return TripReason.NON_FINITE_STATE, "the newest measurement is not finite"
        if not self._last_read_ok:
            return TripReason.MISSED_CYCLES, f"the last {self.consecutive_missed} reads got no valid measurement"
        if self._host and self._last_recv_ns:
            age = self._clock() - self._last_recv_ns
            if age > self._stale_ns:
                return TripReason.STALE_STATE, f"the newest measurement is {age / 1e6:.1f} ms old (limit {c.stale_state_s * 1e3:.1f} ms)"
        if self.consecutive_frozen >= c.max_frozen_timestamps:
            return TripReason.STALE_STATE, f"the robot timestamp has not advanced for {self.consecutive_frozen} measurements"
        if self._host and self.consecutive_late >= c.max_consecutive_late:
            return TripReason.LATE_CYCLES, f"{self.consecutive_late} late periods in a row"
        if self._last_quality < self._min_quality:
            return TripReason.LOW_QUALITY, f"link quality {self._last_quality.name.lower()} < {c.min_quality}"
        if self._commanding and self._last_mode is not InterfaceMode.COMMAND:
            return TripReason.LEFT_COMMAND_MODE, f"the robot is in {self._last_mode.name.lower()}, not command mode"
        if self._host and self.consecutive_overruns >= c.max_consecutive_overruns:
            return TripReason.COMPUTE_OVERRUN, f"{self.consecutive_overruns} compute overruns in a row"
        return TripReason.NONE, ""

    # ---- per cycle ----------------------------------------------------------------------------
    def check(self, status: ReadStatus, state: RobotState, commanding: bool) -> bool:
        """Update with this cycle's read; returns True when commanding may continue."""
        c = self.config
        if commanding and not self._commanding:
            self._have_prev = False  # (re)started commanding: no period or gap across the pause
        self._commanding = commanding
        if status is ReadStatus.TIMEOUT or status is ReadStatus.REJECTED:
            self.consecutive_missed += 1
            self.missed_total += 1
            self._last_read_ok = False
            if commanding:
                age = self._clock() - self._last_recv_ns if self._last_recv_ns else 0
                if self.consecutive_missed >= c.max_consecutive_missed:
                    self.trip(TripReason.MISSED_CYCLES, f"{self.consecutive_missed} reads in a row without a valid measurement",
                              self.consecutive_missed, c.max_consecutive_missed)
                elif self._host and age > self._stale_ns:
                    self.trip(TripReason.STALE_STATE, f"no measurement for {age / 1e6:.1f} ms", age / 1e9, c.stale_state_s)
            return not self.tripped
        recv_ns = state.t_recv_ns or self._clock()
        finite = state_is_finite(state)
        lost = 0
        if self._have_prev:
            d = (state.seq - self._prev_seq) & _SEQ_MASK
            lost = d - 1 if 0 < d < _SEQ_HALF else 0
            self.last_period_ns = recv_ns - self._prev_recv_ns
            cycle_s = state.cycle_s if state.cycle_s > 0.0 else 0.001
            late = self.last_period_ns > c.late_factor * cycle_s * 1e9
            self.consecutive_late = self.consecutive_late + 1 if late else 0
            self.consecutive_frozen = self.consecutive_frozen + 1 if state.t_s <= self._prev_t_s else 0
        self._have_prev = True
        self._prev_seq, self._prev_recv_ns, self._prev_t_s = state.seq, recv_ns, state.t_s
        self._last_recv_ns, self._last_t_s = recv_ns, state.t_s
        self._last_read_ok, self._last_finite = True, finite
        self._last_mode, self._last_quality = state.mode, state.quality
        self.last_gap_lost = lost
        self.lost_total += lost
        self.consecutive_missed = 0
        if not commanding:
            return not self.tripped
        if not finite:
            self.trip(TripReason.NON_FINITE_STATE, "q, qd, tau_msr or q_cmd is not finite")
        elif lost >= c.max_consecutive_missed:
            self.trip(TripReason.MISSED_CYCLES, f"{lost} measurements lost in a row (sequence {self._prev_seq})", lost, c.max_consecutive_missed)
        elif self.consecutive_frozen >= c.max_frozen_timestamps:
            self.trip(TripReason.STALE_STATE, f"robot timestamp stuck at {state.t_s:.4f} s for {self.consecutive_frozen} measurements",
                      self.consecutive_frozen, c.max_frozen_timestamps)
        elif self._host and self.consecutive_late >= c.max_consecutive_late:
            self.trip(TripReason.LATE_CYCLES, f"{self.consecutive_late} periods in a row > {c.late_factor} x {state.cycle_s * 1e3:.1f} ms "
                      f"(last {self.last_period_ns / 1e6:.2f} ms)", self.last_period_ns / 1e9, c.late_factor * state.cycle_s)
        elif state.quality < self._min_quality:
            self.trip(TripReason.LOW_QUALITY, f"link quality {LinkQuality(state.quality).name.lower()} < {c.min_quality}",
                      int(state.quality), int(self._min_quality))
        elif state.mode is not InterfaceMode.COMMAND:
            self.trip(TripReason.LEFT_COMMAND_MODE, f"the robot is in {InterfaceMode(state.mode).name.lower()}, not command mode",
                      int(state.mode), int(InterfaceMode.COMMAND))
        return not self.tripped

    def note_compute(self, compute_ns: int) -> None:
        """Called by the runtime after each answered cycle with its compute time [ns]."""
        self.last_compute_ns = compute_ns
        if compute_ns <= self._budget_ns:
            self.consecutive_overruns = 0
            return
        self.consecutive_overruns += 1
        n = self.config.max_consecutive_overruns
        if self._host and self._commanding and self.consecutive_overruns >= n:
            self.trip(TripReason.COMPUTE_OVERRUN, f"{self.consecutive_overruns} cycles in a row over the {self._budget_ns / 1e3:.0f} us "
                      f"compute budget (last {compute_ns / 1e3:.0f} us)", compute_ns / 1e9, self.config.compute_budget_s)

    # ---- telemetry ----------------------------------------------------------------------------
    def pop_events(self) -> list[WatchdogEvent]:
        out = []
        while self.events:
            out.append(self.events.popleft())
        return out

    def status(self) -> dict:
        """A snapshot for telemetry (not for the hot path)."""
        age = (self._clock() - self._last_recv_ns) / 1e9 if self._last_recv_ns else None
        return {
            "armed": not self.tripped, "reason": self.trip_reason.value, "detail": self.trip_detail, "trips": self.trips,
            "host_clock_checks": self._host,
            "commanding": self._commanding, "quality": LinkQuality(self._last_quality).name.lower(),
            "consecutive_missed": self.consecutive_missed, "last_gap_lost": self.last_gap_lost, "lost_total": self.lost_total,
            "missed_total": self.missed_total,
            "consecutive_late": self.consecutive_late, "consecutive_overruns": self.consecutive_overruns,
            "last_period_s": self.last_period_ns / 1e9, "last_compute_s": self.last_compute_ns / 1e9, "state_age_s": age,
        }
