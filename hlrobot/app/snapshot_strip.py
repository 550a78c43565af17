"""Fig. 5-like snapshot strips: the human reference arm beside the robot executing it, rendered
offscreen with MuJoCo (``MUJOCO_GL=egl`` where no display is present: set here when unset).

The robot is the MJCF of its own description (hlrobot.model.mjcf) at the recorded joints, with
the world obstacles as geoms. The human arm (its description's capsules at the planned joints)
and its own obstacles, at human scale in the planning frame, stand ``human_offset_m`` beside the
robot, so both motions read side by side in every frame.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import numpy as np

from hlrobot.config.tasks import ObstacleConfig
from hlrobot.geometry.so3 import quat_wxyz_from_matrix, rpy_to_matrix
from hlrobot.model.arm_model import ArmModel
from hlrobot.model.mjcf import to_mjcf

OBSTACLE_RGBA = {"sphere": "0.8 0.2 0.2 0.8", "cylinder": "0.2 0.35 0.85 0.8", "capsule": "0.25 0.65 0.6 0.8", "box": "0.6 0.25 0.8 0.8"}
HUMAN_RGBA = (0.95, 0.78, 0.62, 1.0)
#: (from frame, to frame, radius [m]) of the human arm as drawn
HUMAN_SEGMENTS = (("shoulder", "elbow", 0.045), ("elbow", "wrist", 0.035), ("wrist", "hand", 0.03), ("hand", "fingertip", 0.015))
SKY = ('<asset><texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0.82 0.87 0.93" width="64" height="64"/></asset>'
       '<visual><headlight ambient="0.45 0.45 0.45" diffuse="0.45 0.45 0.45"/></visual>')


def _obstacle_geom(o: ObstacleConfig, offset: np.ndarray, name: str) -> str:
    pos = " ".join(repr(float(x)) for x in np.asarray(o.center_m) + offset)
    quat = " ".join(repr(float(x)) for x in quat_wxyz_from_matrix(rpy_to_matrix(o.rpy_rad)))
    if o.kind == "sphere":
        size = f"{o.radius_m!r}"
    elif o.kind in ("cylinder", "capsule"):
        size = f"{o.radius_m!r} {0.5 * o.length_m!r}"  # MuJoCo: half-length
    else:
        size = " ".join(repr(0.5 * float(x)) for x in o.size_m)  # MuJoCo: half-sizes
    return f'    <geom name="{name}" type="{o.kind}" pos="{pos}" quat="{quat}" size="{size}" rgba="{OBSTACLE_RGBA[o.kind]}" contype="0" conaffinity="0"/>'


def render_snapshot_strip(
    robot: ArmModel, q_robot: np.ndarray, human: ArmModel, q_human: np.ndarray, out: Path, *, title: str,
    obstacles_world: Sequence[ObstacleConfig] = (), obstacles_human: Sequence[ObstacleConfig] = (), labels: Sequence[str] = (),
    human_offset_m: Sequence[float] | None = None, size_px: tuple[int, int] = (360, 320),
) -> Path:
    """One PNG with a frame per row of ``q_robot`` (K, 7) / ``q_human`` (K, 7)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import mujoco

    q_robot, q_human = np.atleast_2d(q_robot), np.atleast_2d(q_human)
    if len(q_robot) != len(q_human) or not len(q_robot):
        raise ValueError(f"snapshot strip: {len(q_robot)} robot and {len(q_human)} human postures; give the same number, at least 1")
    shoulder = robot.fk(np.zeros(robot.nq), "shoulder")[:3, 3]
    off = np.array(human_offset_m if human_offset_m is not None else shoulder + np.array([0.0, 1.1, 0.0]), dtype=float)
    extra = ['    <light pos="2 0 4" dir="-0.4 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>',
             '    <geom name="floor" type="plane" size="3 3 0.01" rgba="0.92 0.92 0.92 1" contype="0" conaffinity="0"/>']
    extra += [_obstacle_geom(o, np.zeros(3), f"obstacle_robot_{i}") for i, o in enumerate(obstacles_world)]
    extra += [_obstacle_geom(o, off, f"obstacle_human_{i}") for i, o in enumerate(obstacles_human)]
    xml = to_mjcf(robot.description, robot.T_world_base, motors=False, worldbody_extra="\n".join(extra), extra=SKY)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    w, h = size_px
    renderer = mujoco.Renderer(model, h, w)
    cam = mujoco.MjvCamera()
    pts = [shoulder, off]
    center = 0.5 * (shoulder + off) + np.array([0.3, 0.0, -0.3])
    cam.lookat[:] = center
    # from in front of both (the virtual human faces +x), a little from above
    cam.distance, cam.azimuth, cam.elevation = 1.7 + 1.0 * float(np.linalg.norm(pts[1] - pts[0])), 180.0, -15.0
    # the human arm as segments between its joint centres (its description carries no collision shapes)
    chain = [f for f in HUMAN_SEGMENTS if human.has_frame(f[0]) and human.has_frame(f[1])]
    frames = []
    try:
        for k in range(len(q_robot)):
            data.qpos[:] = q_robot[k]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=cam)
            human.compute_frames(q_human[k])
            scn = renderer.scene
            for start, end, radius in chain:
                if scn.ngeom >= scn.maxgeom:
                    break
                a, b = human.position(start) + off, human.position(end) + off
                g = scn.geoms[scn.ngeom]
                mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), np.array(HUMAN_RGBA, np.float32))
                mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, a, b)
                scn.ngeom += 1
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    fig, axes = plt.subplots(1, len(frames), figsize=(2.6 * len(frames), 2.6 * h / w + 0.5), constrained_layout=True)
    for i, (ax, img) in enumerate(zip(np.atleast_1d(axes), frames)):
        ax.imshow(img)
        ax.set_axis_off()
        if i < len(labels):
            ax.set_title(labels[i], fontsize=9)
    fig.suptitle(f"{title}: robot (orange) executing the human reference arm (skin) beside it")
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
