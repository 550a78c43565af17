"""Draws a :class:`~hlrobot.view.feed.Snapshot` with viser: the robot's capsules, the EE and elbow
references, the planned and the executed paths, the obstacles, and a status panel.

Node names (``/robot/...``, ``/reference/...``, ``/plan/...``, ``/executed/ee``, ``/obstacles/...``)
are stable, so a user can toggle them in the browser's scene tree. Colours are fixed by role
(:data:`COLORS`) and documented in the README.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
import viser

from hlrobot.geometry.so3 import quat_wxyz_from_matrix, rpy_to_matrix
from hlrobot.view.feed import ObstacleShape, PlanView, Snapshot
from hlrobot.view.robot_shapes import RobotShapes

#: RGB of each role: distinct hues, so a screenshot can be checked by colour
COLORS = {
    "robot": (255, 140, 0),  # orange links
    "ee_reference": (40, 180, 60),  # green sphere
    "elbow_reference": (220, 0, 160),  # magenta sphere
    "planned_ee": (120, 200, 120),  # light green dots, 10 per second
    "planned_elbow": (230, 140, 210),  # light magenta dots
    "executed_ee": (0, 190, 230),  # cyan line
    "sphere": (200, 50, 50),
    "cylinder": (50, 90, 220),
    "capsule": (60, 170, 150),
    "box": (150, 60, 200),
}
REFERENCE_RADIUS_M = 0.025
PATH_THICKNESS_M = 0.008
PLAN_DOTS_HZ = 10.0
PLAN_DOT_SIZE_M = 0.016


def _segments(points: np.ndarray) -> np.ndarray:
    """(N, 3) points -> (N-1, 2, 3) consecutive segments."""
    return np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)


@dataclass
class _Drawn:
    plan_serial: int = -1
    trail_len: int = -1
    trail_last: tuple = ()
    state_serial: int = -1


class LiveScene:
    """The viser scene of one view; :meth:`draw` brings it to a snapshot (only what changed is sent)."""

    def __init__(self, server: viser.ViserServer, shapes: RobotShapes, title: str) -> None:
        self.server, self.shapes = server, shapes
        sc = server.scene
        sc.set_up_direction("+z")
        sc.add_grid("/floor", width=4.0, height=4.0, cell_size=0.1, section_size=0.5)  # world z = 0
        self._links = []
        for i, c in enumerate(shapes.capsules):
            mesh = trimesh.creation.capsule(height=max(c.length_m, 1e-6), radius=c.radius_m, count=[16, 16])
            self._links.append(sc.add_mesh_simple(f"/robot/{c.link}_{i}", np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32),
                                                  color=COLORS["robot"], visible=False))
        self._ee_ref = sc.add_icosphere("/reference/ee", radius=REFERENCE_RADIUS_M, color=COLORS["ee_reference"], visible=False)
        self._elbow_ref = sc.add_icosphere("/reference/elbow", radius=REFERENCE_RADIUS_M, color=COLORS["elbow_reference"], visible=False)
        self._obstacles: list = []
        self._drawn = _Drawn()
        self._status = server.gui.add_markdown(f"**{title}**\n\nwaiting for the runtime's state ...")
        self._look_at_robot()

    # ---- camera --------------------------------------------------------------------------
    def _look_at(self, center: np.ndarray, extent_m: float) -> None:
        cam = self.server.initial_camera
        d = max(1.2, 2.2 * extent_m)
        cam.look_at = tuple(float(x) for x in center)
        cam.position = tuple(float(x) for x in center + d * np.array([0.75, -0.55, 0.45]))

    def _look_at_robot(self) -> None:
        base = self.shapes.model.T_world_base[:3, 3]
        self._look_at(base + np.array([0.3, -0.3, -0.3]), 0.9)

    def _look_at_plan(self, plan: PlanView) -> None:
        pts = [plan.p_ee_m, self.shapes.model.T_world_base[:3, 3][None]] + [o.center_m[None] for o in plan.obstacles]
        allp = np.concatenate(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        self._look_at(0.5 * (lo + hi), float(np.linalg.norm(hi - lo)) * 0.5)

    # ---- drawing -------------------------------------------------------------------------
    def draw(self, s: Snapshot) -> None:
        d = self._drawn
        with self.server.atomic():
            if s.q_rad is not None and s.state_serial != d.state_serial:
                d.state_serial = s.state_serial
                for h, (p, wxyz) in zip(self._links, self.shapes.placements(s.q_rad)):
                    h.position, h.wxyz, h.visible = p, wxyz, True
            self._marker(self._ee_ref, s.p_ee_ref_m)
            self._marker(self._elbow_ref, s.p_elbow_ref_m)
            if s.plan is not None and s.plan.serial != d.plan_serial:
                d.plan_serial = s.plan.serial
                self._draw_plan(s.plan)
                self._look_at_plan(s.plan)
            trail = s.executed_ee_m
            last = tuple(trail[-1]) if len(trail) else ()
            if (len(trail), last) != (d.trail_len, d.trail_last):
                d.trail_len, d.trail_last = len(trail), last
                if len(trail) >= 2:
                    self._line("/executed/ee", trail, COLORS["executed_ee"], PATH_THICKNESS_M)
                else:
                    self.server.scene.remove_by_name("/executed/ee")
        text = _status_text(s)
        if text != self._status.content:  # a GUI update only when something changed
            self._status.content = text

    @staticmethod
    def _marker(handle, p: np.ndarray | None) -> None:
        if p is None:
            handle.visible = False
        else:
            handle.position, handle.visible = p, True

    def _line(self, name: str, points: np.ndarray, color: tuple, thickness: float) -> None:
        seg = _segments(points)
        colors = np.broadcast_to(np.array(color, np.uint8), seg.shape).copy()
        self.server.scene.add_line_segments(name, seg, colors, thickness=thickness)

    def _draw_plan(self, plan: PlanView) -> None:
        sc = self.server.scene
        for h in self._obstacles:
            h.remove()
        self._obstacles = [self._obstacle(i, o) for i, o in enumerate(plan.obstacles)]
        # the plan as dots at PLAN_DOTS_HZ (their spacing shows the speed profile), the executed
        # path as a line through them: coincident lines would z-fight into a mix of both colours
        step = max(1, int(round(len(plan.p_ee_m) / max(1.0, plan.duration_s * PLAN_DOTS_HZ)))) if plan.duration_s > 0 else 5
        for name, pts, role in (("/plan/ee", plan.p_ee_m, "planned_ee"), ("/plan/elbow", plan.p_elbow_m, "planned_elbow")):
            if pts is None:
                sc.remove_by_name(name)
                continue
            dots = np.concatenate([pts[::step], pts[-1:]]).astype(np.float32)
            sc.add_point_cloud(name, dots, np.broadcast_to(np.array(COLORS[role], np.uint8), dots.shape).copy(), point_size=PLAN_DOT_SIZE_M,
                               point_shape="circle", precision="float32")

    def _obstacle(self, i: int, o: ObstacleShape):
        sc = self.server.scene
        name = f"/obstacles/{i}_{o.kind}" + (f"_{''.join(ch for ch in o.name if ch.isalnum() or ch in '-_')[:32]}" if o.name else "")
        pose = {"position": o.center_m, "wxyz": quat_wxyz_from_matrix(rpy_to_matrix(o.rpy_rad))}
        color = COLORS[o.kind]
        if o.kind == "sphere":
            return sc.add_icosphere(name, radius=o.radius_m, color=color, **pose)
        if o.kind == "cylinder":
            return sc.add_cylinder(name, radius=o.radius_m, height=o.length_m, color=color, **pose)
        if o.kind == "capsule":
            mesh = trimesh.creation.capsule(height=o.length_m, radius=o.radius_m, count=[16, 16])
            return sc.add_mesh_simple(name, np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32), color=color, **pose)
        return sc.add_box(name, color=color, dimensions=tuple(float(x) for x in o.size_m), **pose)


LEGEND = ("robot: orange · EE reference: green · elbow reference: magenta · planned EE / elbow path: light green / light magenta dots "
          "(10 per s) · executed EE path: cyan line · obstacles: sphere red, cylinder blue, capsule teal, box purple")


def _status_text(s: Snapshot) -> str:
    lines = [f"**link** {s.link_mode} · quality {s.quality}"]
    if s.watchdog:
        lines.append(f"**watchdog** {s.watchdog}")
    if s.plan is not None:
        lines.append(f"**plan** {s.plan.name or '(unnamed)'} · {len(s.plan.p_ee_m)} samples · {len(s.plan.obstacles)} obstacles")
    if s.motion:
        lines.append(f"**motion** {s.motion}")
    lines.append(f"samples: {sum(s.received.values())} · dropped: {sum(s.rejected.values())}")
    lines.append(LEGEND)
    return "\n\n".join(lines)
