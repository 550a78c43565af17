"""DataViews: the Pinocchio arrays a compiled controller reads each cycle, as views fetched once.

Each read of ``data.J`` or ``data.oMf[i].translation`` from Python is a Boost.Python call that
builds a new numpy object (~0.3-0.8 us warm; inside the 1 kHz loop, whose caches the emulator's
cycle has just evicted, the dozen reads and Jacobian calls of one Eq. 9 update took ~24 us). The
memory behind them is the Data's own and does not move, so views fetched once show every later
:meth:`~hlrobot.model.arm_model.ArmModel.compute`. Whether this Pinocchio hands out such views
(and not copies) is probed when they are made; where it does not, :meth:`ModelViews.current`
fetches fresh arrays each call (as slow as before, as correct).

The arrays are Pinocchio's column-major memory read in C order, so matrices come transposed:
``JwT`` = data.J^T (nv x 6, row k = joint k's world-frame column [v_o; w]), ``dJwT`` = data.dJ^T,
``MT`` = M^T (its lower triangle is M's upper one, the triangle Pinocchio always fills), and
``R_T`` the frames' rotations transposed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from hlrobot.model.arm_model import ArmModel


@dataclass(frozen=True, eq=False)
class DataViews:
    JwT: np.ndarray  # data.J^T: world-frame joint Jacobians, one joint per row [v_o; w]
    dJwT: np.ndarray  # data.dJ^T: their time derivative
    MT: np.ndarray  # M^T [kg m^2]
    nle: np.ndarray  # c(q, qd) = C(q, qd) qd + g(q) [Nm]
    g: np.ndarray  # g(q) [Nm]
    p_ee: np.ndarray  # EE frame origin, world [m]
    R_ee_T: np.ndarray  # EE frame rotation, transposed
    p_elbow: np.ndarray  # elbow frame origin, world [m]


def frame_columns(model: ArmModel, fid: int) -> int:
    """How many leading joints move frame ``fid`` (its Jacobian's non-zero columns on a chain)."""
    joint = model.pin_model.joints[model.pin_model.frames[fid].parentJoint]
    return int(joint.idx_v + joint.nv)


def probe_postures(nq: int) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Two generic (q, qd) pairs at which every per-cycle quantity differs."""
    return ((np.linspace(-0.3, 0.4, nq), np.linspace(0.2, -0.1, nq)), (np.linspace(0.5, -0.2, nq), np.linspace(-0.3, 0.4, nq)))


def follows_compute(fetch: Callable[[], Sequence[np.ndarray]], compute: Callable[[np.ndarray, np.ndarray], None], nq: int) -> bool:
    """Do the arrays of a first ``fetch()`` show what later ``compute(q, qd)`` calls write? (Not
    where Pinocchio hands out copies.) Computes at two postures and compares with a second fetch."""
    (qa, qda), (qb, qdb) = probe_postures(nq)
    views = fetch()
    compute(qa, qda)
    before = [v.copy() for v in views]
    compute(qb, qdb)
    return all(np.array_equal(v, f) and not np.array_equal(v, b) for v, f, b in zip(views, fetch(), before))


def c_order(a: np.ndarray) -> np.ndarray:
    """The array's memory in C order (a view of Pinocchio's column-major matrices transposed)."""
    t = a.T
    return t if t.flags.c_contiguous else np.ascontiguousarray(t)


class ModelViews:
    """``ModelViews(model, ee_fid, elbow_fid)``; ``current()`` after each ``model.compute``."""

    def __init__(self, model: ArmModel, ee_fid: int, elbow_fid: int) -> None:
        pm = model.pin_model
        if not all(pm.joints[i].nv == 1 and pm.parents[i] == i - 1 for i in range(1, pm.njoints)):
            raise ValueError("ModelViews: the arm model must be a serial chain of one-DoF joints")
        self.model, self.ee_fid, self.elbow_fid = model, int(ee_fid), int(elbow_fid)
        self.ncol_ee, self.ncol_elbow = frame_columns(model, self.ee_fid), frame_columns(model, self.elbow_fid)
        names, fetched = list(DataViews.__dataclass_fields__), []

        def fetch() -> list[np.ndarray]:
            fetched.append(self._fetch())
            return [getattr(fetched[-1], f) for f in names]

        self.stable = follows_compute(fetch, model.compute, model.nq)
        self._views = fetched[0]

    def _fetch(self) -> DataViews:
        d = self.model.pin_data
        ee, el = d.oMf[self.ee_fid], d.oMf[self.elbow_fid]
        return DataViews(
            JwT=c_order(d.J), dJwT=c_order(d.dJ), MT=c_order(d.M), nle=np.ascontiguousarray(d.nle),
            g=np.ascontiguousarray(d.g), p_ee=np.ascontiguousarray(ee.translation), R_ee_T=c_order(ee.rotation),
            p_elbow=np.ascontiguousarray(el.translation),
        )

    def current(self) -> DataViews:
        """The arrays at the model's last compute: the views fetched once, or fresh copies."""
        return self._views if self.stable else self._fetch()


__all__ = ["DataViews", "ModelViews", "c_order", "follows_compute", "frame_columns"]
