"""The static scene from config (obstacles, optional floor) and what touches what.

Obstacles are world-frame geoms without joints. Collision filtering uses MuJoCo's bit masks:
robot geoms have contype 1, obstacles contype 2; robot geoms accept obstacles (conaffinity bit 1)
and, with ``self_collision``, each other (bit 0). MuJoCo itself skips parent-child link pairs.

:class:`ContactMonitor` reads the contacts MuJoCo solved in the last physics step and turns
them into the KRC's external-torque estimate: tau_ext = sum over contacts of J_c^T f_c, with
f_c the force the environment (or another link) exerts on the robot link at the contact point.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from hlrobot.config.tasks import ObstacleConfig
from hlrobot.geometry.so3 import quat_wxyz_from_matrix, rpy_to_matrix

ROBOT_CONTYPE = 1
OBSTACLE_CONTYPE = 2


def _f(v) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(v))


def obstacle_name(o: ObstacleConfig, index: int) -> str:
    return o.name or f"obstacle{index}"


def scene_mjcf(obstacles: list[ObstacleConfig], floor: bool) -> str:
    """``<worldbody>`` XML of the scene."""
    lines = []
    if floor:
        lines.append(f'    <geom name="floor" type="plane" size="0 0 0.05" rgba="0.8 0.8 0.8 1" contype="{OBSTACLE_CONTYPE}" conaffinity="{ROBOT_CONTYPE}" group="2"/>')
    for i, o in enumerate(obstacles):
        quat = quat_wxyz_from_matrix(rpy_to_matrix(o.rpy_rad))
        if o.kind == "sphere":
            size = [o.radius_m]
        elif o.kind in ("capsule", "cylinder"):
            size = [o.radius_m, 0.5 * o.length_m]
        else:
            size = [0.5 * s for s in o.size_m]
        lines.append(
            f'    <geom name="{obstacle_name(o, i)}" type="{o.kind}" pos="{_f(o.center_m)}" quat="{_f(quat)}" size="{_f(size)}" '
            f'rgba="0.3 0.5 0.8 0.6" contype="{OBSTACLE_CONTYPE}" conaffinity="{ROBOT_CONTYPE}" group="2"/>'
        )
    return "\n".join(lines)


def configure_robot_collisions(model: mujoco.MjModel, robot_bodies: set[int], self_collision: bool) -> None:
    """Set the robot geoms' collision masks (the MJCF emitter gives every geom 1/1)."""
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) in robot_bodies:
            model.geom_contype[g] = ROBOT_CONTYPE
            model.geom_conaffinity[g] = OBSTACLE_CONTYPE | (ROBOT_CONTYPE if self_collision else 0)


@dataclass
class ContactStats:
    """Accumulated over a run, for the summary."""

    cycles_in_contact: int = 0
    max_contacts: int = 0
    max_penetration_m: float = 0.0
    pairs: dict[str, int] = field(default_factory=dict)  # "bodyA|bodyB" -> cycles in contact

    def as_dict(self) -> dict[str, object]:
        return {
            "cycles_in_contact": self.cycles_in_contact,
            "max_contacts": self.max_contacts,
            "max_penetration_m": self.max_penetration_m,
            "pairs": dict(sorted(self.pairs.items(), key=lambda kv: -kv[1])),
        }


class ContactMonitor:
    """Per-cycle contact report and external joint torques from MuJoCo's solved contacts."""

    def __init__(self, model: mujoco.MjModel, robot_bodies: set[int]) -> None:
        self.model = model
        self.robot_bodies = robot_bodies
        self.tau_ext = np.zeros(model.nv)  # [Nm], force on the robot
        self.n_contacts = 0
        self.max_penetration_m = 0.0
        self.stats = ContactStats()
        self.touching = False  # the last update saw contacts (its outputs may be non-zero)
        self._f6 = np.zeros(6)
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._names = {g: (model.body(int(model.geom_bodyid[g])).name if int(model.geom_bodyid[g]) in robot_bodies else model.geom(g).name or f"geom{g}") for g in range(model.ngeom)}

    def update(self, data: mujoco.MjData) -> None:
        """Read the contacts of the last ``mj_step2`` (call before the next ``mj_step1``)."""
        if data.ncon == 0 and not self.touching:
            return  # nothing now, nothing to clear
        self.tau_ext[:] = 0.0
        self.n_contacts = 0
        self.max_penetration_m = 0.0
        self.touching = data.ncon > 0
        if data.ncon == 0:
            return
        m, f6 = self.model, self._f6
        touching = set()
        for i in range(data.ncon):
            c = data.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            r1, r2 = b1 in self.robot_bodies, b2 in self.robot_bodies
            if not (r1 or r2):
                continue
            self.n_contacts += 1
            self.max_penetration_m = max(self.max_penetration_m, -float(c.dist))
            touching.add("|".join(sorted((self._names[g1], self._names[g2]))))
            if c.efc_address < 0:  # excluded from the solver (e.g. margin-only contact): no force
                continue
            mujoco.mj_contactForce(m, data, i, f6)
            frame = c.frame.reshape(3, 3)
            f_w, t_w = frame.T @ f6[:3], frame.T @ f6[3:]  # on geom2, world frame
            for body, sign in ((b2, 1.0), (b1, -1.0)):
                if body in self.robot_bodies:
                    mujoco.mj_jac(m, data, self._jacp, self._jacr, c.pos, body)
                    self.tau_ext += sign * (self._jacp.T @ f_w + self._jacr.T @ t_w)
        s = self.stats
        if self.n_contacts:
            s.cycles_in_contact += 1
            s.max_contacts = max(s.max_contacts, self.n_contacts)
            s.max_penetration_m = max(s.max_penetration_m, self.max_penetration_m)
            for p in touching:
                s.pairs[p] = s.pairs.get(p, 0) + 1

