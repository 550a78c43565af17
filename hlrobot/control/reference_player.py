"""ReferencePlayer: the current reference from a sampled trajectory, clamped at the ends.

Time is the robot's clock: ``start(t_s)`` anchors the trajectory's first sample at t_s, and
``sample(t_s, out)`` fills ``out`` in place. Between samples, positions, velocities and
accelerations are interpolated linearly and orientations along the geodesic
(R_k exp(s log(R_k^T R_k+1))). Before the start and after the end the reference holds the
first / last pose with zero velocity and acceleration, and ``out.done`` turns true at the end.
A cursor makes the lookup O(1) for increasing times.

Per cycle the linear parts are one stacked row per sample (positions, velocities and
accelerations side by side, and their differences to the next sample precomputed), so a
sample is one multiply-add and a few slice copies: the field-by-field form was ~20 numpy
calls (~45 us a cycle). Those dozen calls still cost 23 us a cycle inside the loop (cold caches
after the blocking receive), so the same arithmetic runs in C (``_player_kernel.c``) when it is
built; the numpy form here stays the definition (:func:`use_compiled_player`; tests compare).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hlrobot.control.reference import Reference
from hlrobot.control.reference_trajectory import JointSamples, TaskTrajectory
from hlrobot.geometry.so3 import exp_so3, log_so3_batch

try:
    from hlrobot.control import _player_kernel
except ImportError:  # pragma: no cover - a broken install: the numpy definition still works
    _player_kernel = None

_compiled = _player_kernel is not None


def use_compiled_player(enabled: bool) -> bool:
    """Interpolate in C (True, the default when built) or with the numpy definition (False, for
    tests and comparisons); returns the previous setting."""
    global _compiled
    if enabled and _player_kernel is None:
        raise RuntimeError("the compiled reference player is not built (reinstall: pip install -e .)")
    previous, _compiled = _compiled, bool(enabled)
    return previous


@dataclass(frozen=True)
class PlayerTables:
    """What a player precomputes from its trajectory (:meth:`ReferencePlayer.tables`): built where
    the time is (a worker process) and handed to the player in the loop's process."""

    dlog: np.ndarray  # (N-1, 3) relative rotations between consecutive samples (task trajectories)
    rows: np.ndarray  # (N, W) sample k: every linearly interpolated quantity side by side
    steps: np.ndarray  # (N-1, W) row k+1 minus row k
    widths: tuple[int, ...]  # the quantities' widths within a row


class ReferencePlayer:
    def __init__(self, trajectory: TaskTrajectory | JointSamples, tables: PlayerTables | None = None) -> None:
        """``tables``: :meth:`tables` of this trajectory, computed elsewhere (else here: ~0.6 ms
        for 2 000 samples warm, 1.5 ms cold, too long between two cycles of the loop)."""
        self.trajectory = trajectory
        self._t = trajectory.t_s - trajectory.t_s[0]
        self._t_list = self._t.tolist()  # the cursor compares Python floats (numpy scalar reads cost ~0.1 us each)
        self._t_start = 0.0
        self._k = 0
        self._is_task = isinstance(trajectory, TaskTrajectory)
        tb = tables if tables is not None else self.tables(trajectory)
        if tb.rows.shape[0] != len(self._t):
            raise ValueError(f"player tables for {tb.rows.shape[0]} samples, the trajectory has {len(self._t)}")
        # contiguous float64 once: what the kernel reads
        self._dlog, self._rows, self._steps = (np.ascontiguousarray(a, dtype=float) for a in (tb.dlog, tb.rows, tb.steps))
        self._R = np.ascontiguousarray(trajectory.R_ee, dtype=float) if self._is_task else None
        self._row = np.zeros(self._rows.shape[1])
        self._w = np.zeros(3)
        bounds = np.cumsum((0,) + tb.widths)
        self._slices = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]

    @staticmethod
    def tables(trajectory: TaskTrajectory | JointSamples) -> PlayerTables:
        tr = trajectory
        if isinstance(tr, TaskTrajectory):
            # relative rotations between consecutive samples, precomputed once (vectorized: a per-sample
            # loop took ~12 ms for 3 s of references, between two cycles of the loop that builds it)
            R = tr.R_ee
            dlog = log_so3_batch(np.einsum("kji,kjl->kil", R[:-1], R[1:])) if len(R) > 1 else np.zeros((0, 3))
            parts = [tr.p_ee_m, tr.v_ee, tr.a_ee] + ([tr.p_elbow_m, tr.v_elbow, tr.a_elbow] if tr.has_elbow else [])
        else:
            dlog = np.zeros((0, 3))
            parts = [tr.q_rad, tr.qd_rad_s, tr.qdd_rad_s2]
        rows = np.hstack(parts)
        return PlayerTables(dlog, rows, np.diff(rows, axis=0), tuple(int(a.shape[1]) for a in parts))

    @property
    def duration_s(self) -> float:
        return float(self._t[-1])

    def start(self, t_s: float) -> None:
        self._t_start = t_s
        self._k = 0

    def _segment(self, tau: float) -> tuple[int, float]:
        t = self._t_list
        k = self._k
        if tau < t[k]:
            k = max(0, int(np.searchsorted(self._t, tau, side="right")) - 1)
        last = len(t) - 1
        while k + 1 < last and t[k + 1] <= tau:
            k += 1
        self._k = k
        return k, (tau - t[k]) / (t[k + 1] - t[k])

    def sample(self, t_s: float, out: Reference) -> Reference:
        tau = t_s - self._t_start
        out.t_s = t_s
        T = self._t[-1]
        if tau <= 0.0 or tau >= T:
            k = 0 if tau <= 0.0 else self._t.size - 1
            self._fill_at(k, out)
            out.done = tau >= T
            return out
        k, s = self._segment(tau)
        out.done = False
        if _compiled:
            if self._is_task:
                out.has_cartesian, out.has_joint = True, False
                out.has_elbow = self.trajectory.has_elbow
                if out.has_elbow:
                    _player_kernel.lerp(self._rows, self._steps, k, s, out.p_ee_m, out.v_ee, out.a_ee, out.p_elbow_m, out.v_elbow, out.a_elbow)
                else:
                    _player_kernel.lerp(self._rows, self._steps, k, s, out.p_ee_m, out.v_ee, out.a_ee)
                _player_kernel.geodesic(self._R, self._dlog, k, s, out.R_ee)
            else:
                out.has_joint, out.has_cartesian, out.has_elbow = True, False, False
                _player_kernel.lerp(self._rows, self._steps, k, s, out.q_rad, out.qd_rad_s, out.qdd_rad_s2)
            return out
        row = self._row
        np.multiply(self._steps[k], s, out=row)  # a[k] + s (a[k+1] - a[k]) for every quantity at once
        row += self._rows[k]
        sl = self._slices
        if self._is_task:
            out.has_cartesian, out.has_joint = True, False
            out.p_ee_m[:] = row[sl[0]]
            np.multiply(self._dlog[k], s, out=self._w)
            np.matmul(self.trajectory.R_ee[k], exp_so3(self._w), out=out.R_ee)
            out.v_ee[:] = row[sl[1]]
            out.a_ee[:] = row[sl[2]]
            out.has_elbow = self.trajectory.has_elbow
            if out.has_elbow:
                out.p_elbow_m[:] = row[sl[3]]
                out.v_elbow[:] = row[sl[4]]
                out.a_elbow[:] = row[sl[5]]
        else:
            out.has_joint, out.has_cartesian, out.has_elbow = True, False, False
            out.q_rad[:] = row[sl[0]]
            out.qd_rad_s[:] = row[sl[1]]
            out.qdd_rad_s2[:] = row[sl[2]]
        return out

    def _fill_at(self, k: int, out: Reference) -> None:
        tr = self.trajectory
        if self._is_task:
            out.has_cartesian, out.has_joint = True, False
            out.p_ee_m[:] = tr.p_ee_m[k]
            out.R_ee[:] = tr.R_ee[k]
            out.v_ee[:] = 0.0
            out.a_ee[:] = 0.0
            out.has_elbow = tr.has_elbow
            if tr.has_elbow:
                out.p_elbow_m[:] = tr.p_elbow_m[k]
                out.v_elbow[:] = 0.0
                out.a_elbow[:] = 0.0
        else:
            out.has_joint, out.has_cartesian, out.has_elbow = True, False, False
            out.q_rad[:] = tr.q_rad[k]
            out.qd_rad_s[:] = 0.0
            out.qdd_rad_s2[:] = 0.0
