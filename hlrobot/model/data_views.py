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


def _c_order(a: np.ndarray) -> np.ndarray:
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
        self._views = self._fetch()
        self.stable = self._views_follow_compute()

    def _fetch(self) -> DataViews:
        d = self.model.pin_data
        ee, el = d.oMf[self.ee_fid], d.oMf[self.elbow_fid]
        return DataViews(
            JwT=_c_order(d.J), dJwT=_c_order(d.dJ), MT=_c_order(d.M), nle=np.ascontiguousarray(d.nle),
            g=np.ascontiguousarray(d.g), p_ee=np.ascontiguousarray(ee.translation), R_ee_T=_c_order(ee.rotation),
            p_elbow=np.ascontiguousarray(el.translation),
        )

    def _views_follow_compute(self) -> bool:
        """Do the views fetched once show what a later compute wrote? (Not where Pinocchio copies.)"""
        m, v = self.model, self._views
        names = [f for f in DataViews.__dataclass_fields__]
        nq = m.nq
        m.compute(np.linspace(-0.3, 0.4, nq), np.linspace(0.2, -0.1, nq))
        before = [getattr(v, f).copy() for f in names]
        m.compute(np.linspace(0.5, -0.2, nq), np.linspace(-0.3, 0.4, nq))
        fresh = self._fetch()
        return all(
            np.array_equal(getattr(v, f), getattr(fresh, f)) and not np.array_equal(getattr(v, f), b)
            for f, b in zip(names, before)
        )

    def current(self) -> DataViews:
        """The arrays at the model's last compute: the views fetched once, or fresh copies."""
        return self._views if self.stable else self._fetch()


__all__ = ["DataViews", "ModelViews", "frame_columns"]
