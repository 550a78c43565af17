"""Can this host hold the robot's 1 kHz? A short measurement on a live session, before moving.

The real KRC sends a measurement every cycle and counts the ones not answered in time (its
``miss_counter``, reported in every packet). :func:`check_link` holds the arm still for
``window_s`` of robot time on a session that is already in command mode and compares the
share of answered measurements with ``min_answer_rate``. `hlrobot demo --timing auto`
uses it to run realtime, as the robot does, where the host keeps up, and lockstep (the same
exchange in simulated time, load-proof) where it does not -- saying which and why.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

#: the share of answered measurements `hlrobot bench loop` reaches on an idle 2-core host (>= 0.999)
DEFAULT_MIN_ANSWER_RATE = 0.999
DEFAULT_WINDOW_S = 3.0
#: held before the window: the first seconds in command mode miss a few answers while the bus's
#: first publications and the process's first cycles settle (measured: 3-4 misses in the first
#: 2 s beside the bus, then 0-1 per 2 s); they say nothing about the steady rate
DEFAULT_SETTLE_S = 2.0


@dataclass(frozen=True)
class LinkCheck:
    """What the check measured and decided (``ok``: the host held the rate)."""

    ok: bool
    reason: str
    window_s: float
    measurements: int
    missed: int
    answer_rate: float | None
    min_answer_rate: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _mark(session: Any) -> tuple[int, int] | None:
    link = session.runtime.driver.link_stats()
    krc = link.get("krc")
    if not isinstance(krc, dict) or "miss_counter" not in krc:
        return None
    return int(link.get("accepted", 0)), int(krc["miss_counter"])


def check_link(
    session: Any, window_s: float = DEFAULT_WINDOW_S, min_answer_rate: float = DEFAULT_MIN_ANSWER_RATE, settle_s: float = DEFAULT_SETTLE_S,
) -> LinkCheck:
    """Hold still for ``settle_s`` and then ``window_s`` of robot time on ``session`` (in command
    mode) and rate the link over the window."""
    if not (window_s > 0.0 and window_s < 600.0):
        raise ValueError(f"link check window {window_s!r} s not allowed; allowed: 0 < window_s < 600")
    if not (settle_s >= 0.0 and settle_s < 600.0):
        raise ValueError(f"link check settle time {settle_s!r} s not allowed; allowed: 0 <= settle_s < 600")
    if not (0.0 < min_answer_rate <= 1.0):
        raise ValueError(f"min_answer_rate {min_answer_rate!r} not allowed; allowed: 0 < rate <= 1")
    if hasattr(session, "wait_warm_up"):
        session.wait_warm_up()  # the worker's start-up competes for the CPUs; measure the steady state
    if _mark(session) is None:
        return LinkCheck(False, "the driver reports no robot-side answer counter (no FRI link to measure)", window_s, 0, 0, None, min_answer_rate)
    loop = session.loop
    if settle_s > 0.0:
        t_settled = loop.state.t_s + settle_s
        loop.run(stop=lambda: loop.state.t_s >= t_settled or loop.watchdog.tripped)
    a = _mark(session)
    assert a is not None
    t_end = loop.state.t_s + window_s
    loop.run(stop=lambda: loop.state.t_s >= t_end or loop.watchdog.tripped)
    b = _mark(session)
    assert b is not None
    got, missed = b[0] - a[0], b[1] - a[1]
    rate = 1.0 - missed / got if got > 0 else None
    if loop.watchdog.tripped:
        return LinkCheck(False, f"the watchdog tripped during the check ({loop.watchdog.trip_reason.value})", window_s, got, missed, rate, min_answer_rate)
    if rate is None:
        return LinkCheck(False, "no measurement arrived during the check", window_s, got, missed, rate, min_answer_rate)
    if rate < min_answer_rate:
        return LinkCheck(False, f"answered {rate:.4f} of the measurements, below {min_answer_rate}", window_s, got, missed, rate, min_answer_rate)
    return LinkCheck(True, f"answered {rate:.4f} of the measurements (>= {min_answer_rate})", window_s, got, missed, rate, min_answer_rate)
