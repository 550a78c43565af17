"""Run metrics of one executed motion: tracking errors, smoothness, compute time.

- EE position error: |p_ref - p| [m], mean and max over the motion;
- EE orientation error: angle of R_ref R^T [rad], mean and max;
- elbow error: |p_elbow_ref - p_elbow| [m], mean (only cycles with an elbow reference);
- normalized (dimensionless, peak-speed form) jerk of the executed EE path, computed after
  the same zero-phase low-pass filter the human recordings went through (4th-order
  Butterworth, 10 Hz), so robot and human numbers compare, next to the reference's (204.8 for
  a minimum-jerk profile); SPARC of the executed speed; see :mod:`hlrobot.planning.metrics.human_likeness`;
- speed peaks of the executed EE speed, on the raw speed (finite differences of the measured
  positions, no filter: a 10 Hz low-pass hid a 25 Hz, 4 mm ripple that tripled the peak speed),
  counting peaks whose prominence is at least ``SPEED_PEAK_PROMINENCE`` (5 %) of the peak
  speed (1 = bell-shaped); the peak speed is the raw one too;
- controller compute time per cycle [us], p50 / p99 / max.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import butter, filtfilt

from hlrobot.geometry.pose_error import rotation_error_angle


@dataclass(frozen=True)
class RunMetrics:
    cycles: int
    duration_s: float
    ee_position_error_mean_m: float
    ee_position_error_max_m: float
    ee_orientation_error_mean_rad: float
    ee_orientation_error_max_rad: float
    elbow_error_mean_m: float | None
    ee_dimensionless_jerk: float
    ee_log_dimensionless_jerk: float
    ee_reference_dimensionless_jerk: float
    ee_sparc: float
    ee_speed_peaks: int
    ee_reference_speed_peaks: int
    ee_peak_speed_m_s: float
    compute_us_p50: float
    compute_us_p99: float
    compute_us_max: float

    def to_dict(self) -> dict:
        return asdict(self)


#: a speed peak counts when it rises at least this fraction of the peak speed above its surroundings
SPEED_PEAK_PROMINENCE = 0.05


def lowpass(x: np.ndarray, dt_s: float, cutoff_hz: float = 10.0) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass along axis 0 (returns x when too short)."""
    if x.shape[0] < 30 or cutoff_hz >= 0.5 / dt_s:
        return x
    b, a = butter(4, cutoff_hz * 2.0 * dt_s)
    return filtfilt(b, a, x, axis=0)


def _on_cycle_grid(t: np.ndarray, x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``x`` (N, d) sampled at cycle-snapped times ``t``, linearly interpolated onto every cycle from t[0] to t[-1]."""
    k = np.round((t - t[0]) / dt).astype(np.int64)
    if k.size and k[-1] == k.size - 1 and np.all(np.diff(k) == 1):
        return t, x  # every cycle present (lockstep, and most realtime runs)
    keep = np.concatenate([[True], np.diff(k) > 0])  # a repeated timestamp: its first sample
    k, x = k[keep], x[keep]
    grid = np.arange(int(k[-1]) + 1)
    xs = np.stack([np.interp(grid, k, x[:, i]) for i in range(x.shape[1])], axis=1)
    return t[0] + dt * grid, xs


def compute_run_metrics(rec: dict[str, np.ndarray], t_motion_end_s: float | None = None) -> RunMetrics:
    """Metrics from :meth:`MotionRecorder.arrays`. ``t_motion_end_s`` limits the smoothness
    metrics to the reference motion (excluding the settle time after it)."""
    from hlrobot.planning.metrics.human_likeness import dimensionless_jerk, sparc, speed_peaks

    t_robot = rec["t_s"]
    n = t_robot.size
    if n < 3:
        raise ValueError(f"a motion needs at least 3 recorded cycles for metrics (got {n})")
    # FRI's timestamp is float32 (0.5 us steps after a few seconds): snap it to the cycle grid,
    # or finite-difference jerk turns the rounding into noise
    dt = float(np.median(np.diff(t_robot)))
    t = t_robot[0] + dt * np.round((t_robot - t_robot[0]) / dt)
    e_pos = np.linalg.norm(rec["p_ee_ref"] - rec["p_ee"], axis=1)
    e_rot = np.array([rotation_error_angle(Rr, R) for Rr, R in zip(rec["R_ee_ref"], rec["R_ee"])])
    has_elbow = rec["has_elbow_ref"]
    e_elbow = np.linalg.norm(rec["p_elbow_ref"] - rec["p_elbow"], axis=1)[has_elbow]
    moving = t <= (t_motion_end_s if t_motion_end_s is not None else t[-1])
    # on the robot's cycle grid: a measurement the runtime never saw (realtime: lost or late)
    # leaves a 2-cycle step, which a per-sample difference over dt turns into a speed spike
    # (a false extra peak); positions are interpolated onto the full grid (a no-op in lockstep)
    t_m, p_ee = _on_cycle_grid(t[moving], rec["p_ee"][moving], dt)
    _, p_ee_ref = _on_cycle_grid(t[moving], rec["p_ee_ref"][moving], dt)
    raw_speed = np.linalg.norm(np.gradient(p_ee, dt, axis=0), axis=1)
    p = lowpass(p_ee, dt)  # the jerk and SPARC compare with the (filtered) human recordings
    speed = np.linalg.norm(np.gradient(p, dt, axis=0), axis=1)
    ref_speed = np.linalg.norm(rec["v_ee_ref"][moving, :3], axis=1)
    dj = dimensionless_jerk(t_m, p)
    dj_ref = dimensionless_jerk(t_m, p_ee_ref)
    comp = rec["compute_ns"] / 1e3
    return RunMetrics(
        cycles=int(n),
        duration_s=float(t[-1] - t[0]),
        ee_position_error_mean_m=float(e_pos.mean()),
        ee_position_error_max_m=float(e_pos.max()),
        ee_orientation_error_mean_rad=float(e_rot.mean()),
        ee_orientation_error_max_rad=float(e_rot.max()),
        elbow_error_mean_m=float(e_elbow.mean()) if e_elbow.size else None,
        ee_dimensionless_jerk=float(dj),
        ee_log_dimensionless_jerk=float(-np.log(dj)) if dj > 0 else float("nan"),
        ee_reference_dimensionless_jerk=float(dj_ref),
        ee_sparc=float(sparc(speed, 1.0 / dt)),
        ee_speed_peaks=int(speed_peaks(raw_speed, SPEED_PEAK_PROMINENCE)),
        ee_reference_speed_peaks=int(speed_peaks(ref_speed, SPEED_PEAK_PROMINENCE)),
        ee_peak_speed_m_s=float(raw_speed.max()),
        compute_us_p50=float(np.percentile(comp, 50)),
        compute_us_p99=float(np.percentile(comp, 99)),
        compute_us_max=float(comp.max()),
    )
