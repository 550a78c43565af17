"""Realtime pacing bookkeeping with synthetic clocks (no sleeping, no timing assertions)."""

from __future__ import annotations

import pytest

from sim_server.pacing import DeviationHistogram, RealtimePacer


def test_histogram_percentiles():
    h = DeviationHistogram()
    for k in range(1000):
        h.add((k % 100) * 1e-6)  # 0..99 us uniformly
    h.add(-0.005)  # absolute value counts
    assert h.percentile_s(50) == pytest.approx(50e-6, abs=1.5e-6)
    assert h.percentile_s(99) == pytest.approx(99e-6, abs=1.5e-6)
    assert h.max_s == pytest.approx(0.005) and h.count == 1001


def test_deadlines_overruns_and_resync():
    p = RealtimePacer(0.001, overrun_threshold_cycles=0.25, resync_lateness_cycles=0.5)
    p.start(10.0)
    wakes = [10.001, 10.002 + 1e-5, 10.003 + 0.0003, 10.004 + 0.002]  # on time, on time, overrun, resync
    for t in wakes:
        assert p.deadline(p.k + 1) <= t
        p.on_wake(t)
        p.on_send(t + 50e-6)
        p.advance()
    assert p.overruns == 2 and p.resyncs == 1
    assert p.deadline(p.k + 1) == pytest.approx(10.006 + 0.001)  # time base moved: one cycle after the late wake (10.006)
    assert p.period_jitter.count == 3 and p.lateness.count == 4


def test_realtime_priority_failure_is_reported_not_raised():
    from sim_server.pacing import set_realtime_priority

    assert "cannot set SCHED_FIFO priority 1000" in set_realtime_priority(1000)
