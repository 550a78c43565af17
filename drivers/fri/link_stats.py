"""Remote-side FRI link statistics: counters updated on the hot path, a JSON-able snapshot off it.

The hot-path hooks only bump integers and write one float into a preallocated ring.
:meth:`LinkStats.snapshot` may run in another thread (telemetry); it reads without locking, so a
snapshot taken mid-cycle can mix two cycles' counters — harmless for monitoring.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drivers.fri.codec import (
    SC_ANSWER_RATE,
    SC_CMD_SAMPLE_TIME,
    SC_CONTROL,
    SC_ERROR,
    SC_JITTER,
    SC_LATENCY,
    SC_MISS_COUNTER,
    SC_MISS_RATE,
    SC_MSR_SAMPLE_TIME,
    SC_POWER,
    SC_QUALITY,
    SC_SAFETY_LIMITS,
    SC_STATE,
    SC_TIMESTAMP,
    SC_WARNING,
)
from drivers.fri.constants import FriQuality, FriState, RejectReason

_NS = 1e-9


class LinkStats:
    """Counts what arrives and what is answered; measures the measurement period per sequence step.

    Period: host receive time between two accepted measurements divided by the number of robot
    cycles between them (their sequence difference), so lost datagrams do not look like jitter.
    Jitter is reported as the standard deviation and the largest absolute deviation from the mean
    over the last ``window`` periods.
    """

    def __init__(self, window: int) -> None:
        if window < 2:
            raise ValueError(f"stats window must hold at least 2 periods, got {window}")
        self._periods_s = np.zeros(window)
        self._n_periods = 0  # total periods recorded (ring index = n % window)
        self._rejects = [0] * len(RejectReason)
        self.received = 0  # datagrams read from the socket, valid or not
        self.accepted = 0  # measurements handed to read() callers
        self.duplicates = 0
        self.out_of_order = 0
        self.drained_stale = 0  # valid and newer, but superseded by a newer one in the same drain
        self.seq_gaps = 0  # sequence numbers never seen before a newer one arrived
        self.gap_events = 0
        self.seq_resyncs = 0
        self.answered = 0
        self.answer_errors = 0  # sendto failed
        self.unanswered = 0  # accepted measurements superseded before write() answered them
        self.writes_without_measurement = 0  # write() with nothing (new) to answer
        self.timeouts = 0  # read() calls that returned TIMEOUT or REJECTED
        self.t_last_accept_ns: int | None = None
        self.t_last_datagram_ns: int | None = None
        self.krc: tuple | None = None  # last unpacked intf/robot scalars (see mapping.unpack_intf_robot)

    # ---- hot path ----------------------------------------------------------------------------
    def on_reject(self, reason: RejectReason) -> None:
        self._rejects[reason] += 1

    def on_accept(self, t_ns: int, seq_delta: int, scalars: tuple) -> None:
        """An accepted measurement ``seq_delta`` robot cycles after the previous one (0: first)."""
        if seq_delta > 0 and self.t_last_accept_ns is not None:
            self._periods_s[self._n_periods % self._periods_s.shape[0]] = (t_ns - self.t_last_accept_ns) * _NS / seq_delta
            self._n_periods += 1
        self.t_last_accept_ns = t_ns
        self.accepted += 1
        self.krc = scalars

    def rejects_total(self) -> int:
        return sum(self._rejects)

    # ---- snapshot ----------------------------------------------------------------------------
    def snapshot(self, now_ns: int) -> dict[str, Any]:
        """A plain dict (JSON-able). Times in seconds; None where nothing was measured yet."""
        n = min(self._n_periods, self._periods_s.shape[0])
        period: dict[str, Any] = {"samples": n, "mean_s": None, "std_s": None, "max_abs_dev_s": None, "min_s": None, "max_s": None}
        if n:
            p = self._periods_s[:n]
            mean = float(p.mean())
            period.update(
                mean_s=mean, std_s=float(p.std()), max_abs_dev_s=float(np.abs(p - mean).max()), min_s=float(p.min()), max_s=float(p.max())
            )
        age = lambda t: None if t is None else (now_ns - t) * _NS  # noqa: E731
        return {
            "received": self.received,
            "accepted": self.accepted,
            "answered": self.answered,
            "answer_errors": self.answer_errors,
            "unanswered": self.unanswered,
            "writes_without_measurement": self.writes_without_measurement,
            "timeouts": self.timeouts,
            "period": period,
            "seq_gaps": self.seq_gaps,
            "gap_events": self.gap_events,
            "duplicates": self.duplicates,
            "out_of_order": self.out_of_order,
            "drained_stale": self.drained_stale,
            "seq_resyncs": self.seq_resyncs,
            "rejects": {r.name.lower(): self._rejects[r] for r in RejectReason if r is not RejectReason.NONE},
            "rejects_total": self.rejects_total(),
            "age_last_measurement_s": age(self.t_last_accept_ns),
            "age_last_datagram_s": age(self.t_last_datagram_ns),
            "krc": _krc_report(self.krc),
        }


def _krc_report(s: tuple | None) -> dict[str, Any] | None:
    """What the KRC itself reports (averages over its last 100 packets)."""
    if s is None:
        return None
    return {
        "timestamp_s": float(s[SC_TIMESTAMP]),
        "state": FriState(s[SC_STATE]).name,
        "quality": FriQuality(s[SC_QUALITY]).name,
        "desired_msr_sample_time_s": float(s[SC_MSR_SAMPLE_TIME]),
        "desired_cmd_sample_time_s": float(s[SC_CMD_SAMPLE_TIME]),
        "safety_limits": float(s[SC_SAFETY_LIMITS]),
        "answer_rate": float(s[SC_ANSWER_RATE]),
        "latency_s": float(s[SC_LATENCY]),
        "jitter_s": float(s[SC_JITTER]),
        "miss_rate": float(s[SC_MISS_RATE]),
        "miss_counter": int(s[SC_MISS_COUNTER]),
        "power": int(s[SC_POWER]),
        "control": int(s[SC_CONTROL]),
        "error": int(s[SC_ERROR]),
        "warning": int(s[SC_WARNING]),
    }
