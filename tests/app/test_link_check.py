"""The link check rates a held window by the KRC's own miss counter, after a settle time."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from hlrobot.app.link_check import check_link
from hlrobot.safety.watchdog import TripReason


@dataclass
class _State:
    t_s: float = 0.0


@dataclass
class _Watchdog:
    trip_reason: TripReason = TripReason.NONE

    @property
    def tripped(self) -> bool:
        return self.trip_reason is not TripReason.NONE


@dataclass
class _Session:
    """A 1 kHz link whose KRC misses the cycles in ``missed_at`` (robot-time cycle indices)."""

    missed_at: set = field(default_factory=set)
    trip_at: int | None = None
    has_counter: bool = True
    cycle: int = 0
    accepted: int = 0
    misses: int = 0
    warmed: bool = False

    def __post_init__(self) -> None:
        self.state, self.watchdog = _State(), _Watchdog()
        self.runtime = self
        self.driver = self
        self.loop = self

    def wait_warm_up(self) -> None:
        self.warmed = True

    def link_stats(self) -> dict:
        if not self.has_counter:
            return {"accepted": self.accepted}
        return {"accepted": self.accepted, "krc": {"miss_counter": self.misses}}

    def run(self, stop) -> int:
        n = 0
        while not stop():
            self.cycle += 1
            self.accepted += 1
            self.misses += self.cycle in self.missed_at
            self.state.t_s = self.cycle * 1e-3
            if self.trip_at is not None and self.cycle >= self.trip_at:
                self.watchdog.trip_reason = TripReason.MISSED_CYCLES
            n += 1
        return n


def test_a_clean_window_passes_after_the_warm_up():
    s = _Session()
    r = check_link(s, window_s=3.0, settle_s=2.0)
    assert r.ok and s.warmed and r.answer_rate == 1.0 and r.missed == 0
    assert 2999 <= r.measurements <= 3001 and "1.0000" in r.reason


def test_misses_in_the_settle_time_do_not_count_but_misses_in_the_window_do():
    early = check_link(_Session(missed_at=set(range(100, 110))), window_s=3.0, settle_s=2.0)
    assert early.ok and early.missed == 0
    late = check_link(_Session(missed_at={2500, 3100, 4200, 4900}), window_s=3.0, settle_s=2.0)
    assert not late.ok and late.missed == 4
    assert late.answer_rate == pytest.approx(1 - 4 / late.measurements)
    assert "below 0.999" in late.reason


def test_a_trip_during_the_check_fails_it_and_names_the_reason():
    r = check_link(_Session(trip_at=1000), window_s=3.0, settle_s=2.0)
    assert not r.ok and "missed_cycles" in r.reason


def test_a_driver_without_the_robots_counter_cannot_pass():
    r = check_link(_Session(has_counter=False))
    assert not r.ok and r.answer_rate is None and "no robot-side answer counter" in r.reason


@pytest.mark.parametrize("kwargs, word", [
    ({"window_s": 0.0}, "window"), ({"window_s": float("nan")}, "window"), ({"settle_s": -1.0}, "settle"),
    ({"min_answer_rate": 0.0}, "min_answer_rate"), ({"min_answer_rate": 1.5}, "min_answer_rate"),
])
def test_bad_settings_name_what_is_allowed(kwargs, word):
    with pytest.raises(ValueError, match=f"{word}.*allowed"):
        check_link(_Session(), **kwargs)
