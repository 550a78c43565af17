"""TrackingSeries: reference vs real end-effector position and velocity over time (the paper's Fig. 4).

Two sources, one shape:

- :meth:`TrackingSeries.from_recording` — a recording (``hlrobot record``) holding the ``ee``
  and ``reference`` topics; samples are paired by their ``cycle`` (record with
  ``hlrobot record 'hlrobot/<robot>/{ee,reference}'``, i.e. key expression ``hlrobot/lwr/*``
  or two recorders into one file);
- :meth:`TrackingSeries.from_motion` — a finished motion's recorder arrays
  (``Motion.recorder.arrays()``); the real velocity is the time derivative of the position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hlrobot.bus.recording import Recording


class TrackingDataError(ValueError):
    """The source holds no reference/real pairs to plot."""


@dataclass
class TrackingSeries:
    t_s: np.ndarray  # (n,) robot time, starting at 0
    p_m: np.ndarray  # (n, 3) real EE position (world)
    p_ref_m: np.ndarray  # (n, 3)
    v_m_s: np.ndarray  # (n, 3) real EE linear velocity
    v_ref_m_s: np.ndarray  # (n, 3)
    frame: str = "flange"

    @classmethod
    def from_recording(cls, rec: Recording) -> "TrackingSeries":
        ee = {s.payload["cycle"]: s.payload for s in rec.by_key("ee") if s.payload and "cycle" in s.payload}
        ref = {s.payload["cycle"]: s.payload for s in rec.by_key("reference") if s.payload and s.payload.get("cartesian")}
        cycles = sorted(set(ee) & set(ref))
        if not cycles:
            raise TrackingDataError(
                f"{rec.path}: no cycle has both an 'ee' sample and a Cartesian 'reference' sample "
                f"({len(ee)} ee, {len(ref)} reference samples); record both topics, e.g. `hlrobot record --out FILE`"
            )
        t = np.array([ee[c]["t_s"] for c in cycles], dtype=float)
        return cls(
            t_s=t - t[0],
            p_m=np.array([ee[c]["pose"]["p"] for c in cycles], dtype=float),
            p_ref_m=np.array([ref[c]["pose"]["p"] for c in cycles], dtype=float),
            v_m_s=np.array([ee[c]["twist"]["v"] for c in cycles], dtype=float),
            v_ref_m_s=np.array([ref[c]["twist"]["v"] for c in cycles], dtype=float),
            frame=str(ee[cycles[0]].get("frame", "flange")),
        )

    @classmethod
    def from_motion(cls, arrays: dict[str, np.ndarray], frame: str = "flange") -> "TrackingSeries":
        t = np.asarray(arrays["t_s"], dtype=float)
        if t.size < 2:
            raise TrackingDataError(f"a motion recording needs at least 2 samples to plot (got {t.size})")
        p = np.asarray(arrays["p_ee"], dtype=float)
        return cls(
            t_s=t - t[0], p_m=p, p_ref_m=np.asarray(arrays["p_ee_ref"], dtype=float),
            v_m_s=np.gradient(p, t, axis=0), v_ref_m_s=np.asarray(arrays["v_ee_ref"], dtype=float)[:, :3], frame=frame,
        )

    def errors(self) -> dict[str, float]:
        """Position error (mean, max) [m] and velocity error (mean) [m/s]."""
        e = np.linalg.norm(self.p_ref_m - self.p_m, axis=1)
        ev = np.linalg.norm(self.v_ref_m_s - self.v_m_s, axis=1)
        return {"position_error_mean_m": float(e.mean()), "position_error_max_m": float(e.max()), "velocity_error_mean_m_s": float(ev.mean())}
