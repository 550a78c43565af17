"""Run metrics count speed peaks on the raw executed speed: a ripple a low-pass would hide shows."""

from __future__ import annotations

import numpy as np
import pytest

from hlrobot.runtime.run_metrics import SPEED_PEAK_PROMINENCE, compute_run_metrics

DT = 0.001


def _recording(ripple_m: float = 0.0, ripple_hz: float = 25.0) -> dict:
    """0.3 m minimum-jerk reach in 2 s along x; the executed path optionally with a ripple."""
    t = np.arange(0.0, 2.0 + DT / 2, DT)
    s = t / 2.0
    x = 0.3 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    v = 0.3 * (30 * s**2 - 60 * s**3 + 30 * s**4) / 2.0
    p_ref = np.stack([0.5 + x, np.zeros_like(t), np.full_like(t, 0.4)], axis=1)
    p = p_ref.copy()
    p[:, 1] += ripple_m * np.sin(2 * np.pi * ripple_hz * t) * np.sin(np.pi * s)  # sideways, fading in and out
    n = t.size
    R = np.repeat(np.eye(3)[None], n, axis=0)
    return {
        "t_s": t, "p_ee_ref": p_ref, "p_ee": p, "R_ee_ref": R, "R_ee": R,
        "has_elbow_ref": np.zeros(n, dtype=bool), "p_elbow_ref": np.zeros((n, 3)), "p_elbow": np.zeros((n, 3)),
        "v_ee_ref": np.concatenate([np.stack([v, 0 * v, 0 * v], axis=1), np.zeros((n, 3))], axis=1),
        "compute_ns": np.full(n, 50_000.0),
    }


def test_a_clean_reach_is_one_peak_at_the_reference_speed():
    m = compute_run_metrics(_recording())
    assert m.ee_speed_peaks == 1 and m.ee_reference_speed_peaks == 1
    assert m.ee_peak_speed_m_s == pytest.approx(0.3 * 1.875 / 2.0, rel=1e-3)


def test_a_25_hz_4_mm_ripple_is_seen_on_the_raw_speed():
    m = compute_run_metrics(_recording(ripple_m=0.004))
    # the ripple's speed amplitude (2 pi 25 Hz x 4 mm = 0.63 m/s) is twice the reach's peak: many peaks
    assert m.ee_speed_peaks > 10 and m.ee_reference_speed_peaks == 1
    assert m.ee_peak_speed_m_s > 2.0 * 0.3 * 1.875 / 2.0  # sqrt(0.28^2 + 0.63^2) = 0.69 m/s


def test_a_ripple_below_the_prominence_threshold_does_not_count():
    # 2 um at 25 Hz: 0.3 mm/s of ripple speed, far below 5 % of the 0.28 m/s peak
    m = compute_run_metrics(_recording(ripple_m=2e-6))
    assert SPEED_PEAK_PROMINENCE == 0.05 and m.ee_speed_peaks == 1


@pytest.mark.parametrize("lost", [[700], [700, 701, 702], [300, 1100, 1500]])
def test_measurements_the_runtime_never_saw_do_not_make_speed_peaks(lost):
    # realtime: a lost or late measurement leaves a 2-cycle step in the record; a difference
    # over one cycle would double the speed there (0.28 -> 0.56 m/s, a false second peak)
    full = _recording()
    keep = np.ones(full["t_s"].size, dtype=bool)
    keep[lost] = False
    rec = {k: (v[keep] if isinstance(v, np.ndarray) and v.shape[:1] == keep.shape else v) for k, v in full.items()}
    m, m_full = compute_run_metrics(rec), compute_run_metrics(full)
    assert m.ee_speed_peaks == 1 and m.ee_reference_speed_peaks == 1
    assert m.ee_peak_speed_m_s == pytest.approx(m_full.ee_peak_speed_m_s, rel=1e-4)
    assert m.ee_dimensionless_jerk == pytest.approx(m_full.ee_dimensionless_jerk, rel=0.05)


def test_a_complete_record_is_used_as_it_is():
    full = _recording()
    a, b = compute_run_metrics(full), compute_run_metrics({k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in full.items()})
    assert a == b
