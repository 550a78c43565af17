"""Realtime pacing against absolute deadlines, and period statistics.

Deadline k is ``t0 + k * cycle`` (no drift from accumulated sleeps). The server sleeps until the
deadline (never a busy spin; answers do not wake it: the kernel time-stamps them), then reads
the answers, steps the physics and sends the next measurement. A wake-up later than its deadline
by more than the overrun threshold is an overrun; one later than ``resync_lateness_cycles``
moves the time base to now (counted as a resync), so the remote never gets a burst of
measurements to catch up: like a real KRC the emulator keeps the period, and simulated time falls
behind wall time instead.

Linux adds up to 50 us of timer slack to every timed wait of a normal thread; the server asks
for 1 us through :class:`hlrobot.runtime.realtime_setup.RealtimeSetup`.
"""

from __future__ import annotations

import math
import os

import numpy as np

#: histogram resolution and range of period deviations
_BIN_S = 1e-6
_NBINS = 100_000


def set_realtime_priority(priority: int) -> str | None:
    """SCHED_FIFO at ``priority`` for the calling thread; returns why it failed, or None."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError) as exc:
        return f"cannot set SCHED_FIFO priority {priority}: {exc}"
    return None


class DeviationHistogram:
    """|x| in 1 us bins up to 100 ms (overflow in the last bin); exact max and count."""

    def __init__(self) -> None:
        self._h = np.zeros(_NBINS + 1, dtype=np.int64)
        self.count = 0
        self.max_s = 0.0
        self.sum_s = 0.0

    def add(self, x_s: float) -> None:
        a = abs(x_s)
        self._h[min(int(a / _BIN_S), _NBINS)] += 1
        self.count += 1
        self.sum_s += a
        if a > self.max_s:
            self.max_s = a

    def percentile_s(self, p: float) -> float:
        """Upper edge of the bin holding the p-th percentile (0 < p <= 100)."""
        if not self.count:
            return 0.0
        rank = math.ceil(p / 100.0 * self.count)
        i = int(np.searchsorted(np.cumsum(self._h), rank))
        return min((i + 1) * _BIN_S, self.max_s)

    def as_dict(self, scale: float = 1e6, unit: str = "us") -> dict[str, float]:
        return {
            "count": self.count,
            f"p50_{unit}": round(self.percentile_s(50) * scale, 1),
            f"p99_{unit}": round(self.percentile_s(99) * scale, 1),
            f"p999_{unit}": round(self.percentile_s(99.9) * scale, 1),
            f"max_{unit}": round(self.max_s * scale, 1),
            f"mean_{unit}": round(self.sum_s / self.count * scale, 1) if self.count else 0.0,
        }


class RealtimePacer:
    def __init__(self, cycle_s: float, overrun_threshold_cycles: float, resync_lateness_cycles: float) -> None:
        self.cycle_s = cycle_s
        self.overrun_s = overrun_threshold_cycles * cycle_s
        self.resync_s = resync_lateness_cycles * cycle_s
        self.t0 = 0.0
        self.k = 0
        self.overruns = 0
        self.resyncs = 0
        self.lost_time_s = 0.0  # wall time the time base moved by in resyncs
        self.period_jitter = DeviationHistogram()  # |send period - cycle|
        self.lateness = DeviationHistogram()  # send time - deadline
        self._last_send: float | None = None

    def start(self, now_s: float) -> None:
        self.t0, self.k, self._last_send = now_s, 0, None

    def deadline(self, k: int | None = None) -> float:
        return self.t0 + (self.k if k is None else k) * self.cycle_s

    def on_wake(self, now_s: float) -> None:
        """Book the wake-up for deadline :attr:`k` + 1 at ``now_s`` (its lateness: overruns, resyncs)."""
        late = now_s - self.deadline(self.k + 1)
        self.lateness.add(max(late, 0.0))
        if late > self.overrun_s:
            self.overruns += 1
        if late > self.resync_s:  # too far behind: move the time base instead of bursting
            self.t0 += late
            self.resyncs += 1
            self.lost_time_s += late

    def on_send(self, now_s: float) -> None:
        """Book the send of a measurement at ``now_s`` (the period jitter)."""
        if self._last_send is not None:
            self.period_jitter.add(now_s - self._last_send - self.cycle_s)
        self._last_send = now_s

    def advance(self) -> None:
        self.k += 1

    def as_dict(self) -> dict[str, object]:
        return {
            "overruns": self.overruns,
            "resyncs": self.resyncs,
            "lost_time_s": round(self.lost_time_s, 6),
            "period_jitter": self.period_jitter.as_dict(),
            "send_lateness": self.lateness.as_dict(),
        }
