"""The view draws the robot's own collision capsules where forward kinematics puts them."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hlrobot.config.robot import RobotConfig
from hlrobot.view.robot_shapes import RobotShapes


def _R_from_wxyz(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_each_capsule_spans_its_segment_of_the_description_at_the_measured_posture():
    model = RobotConfig().build_model()
    shapes = RobotShapes(model)
    d = model.description
    assert len(shapes.capsules) == sum(len(link.collision) for link in [d.base] + [j.link for j in d.joints])
    rng = np.random.default_rng(7)
    pm, pd = model.pin_model, model.pin_model.createData()
    for _ in range(5):
        q = rng.uniform(model.limits.q_min_rad, model.limits.q_max_rad)
        pin.framesForwardKinematics(pm, pd, q)  # an independent pass of Pinocchio
        for c, (p, wxyz) in zip(shapes.capsules, shapes.placements(q)):
            T = pd.oMf[pm.getFrameId(c.link)].homogeneous
            a, b = (T @ np.append(c.a_m, 1.0))[:3], (T @ np.append(c.b_m, 1.0))[:3]
            R = _R_from_wxyz(wxyz)
            # the drawn capsule: centre between the segment's ends, local z along it, as long as it
            np.testing.assert_allclose(p, 0.5 * (a + b), atol=1e-12)
            if c.length_m > 1e-9:
                np.testing.assert_allclose(R[:, 2] * c.length_m, b - a, atol=1e-9)
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)


def test_the_flange_capsule_ends_at_the_flange():
    model = RobotConfig().build_model()
    shapes = RobotShapes(model)
    q = np.array([0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0])
    ends = [T[:3, 3] + 0.5 * c.length_m * T[:3, 2] for c, T in zip(shapes.capsules, shapes.poses(q))]
    flange = model.fk(q, "flange")[:3, 3]
    assert min(np.linalg.norm(e - flange) for e in ends) < 0.02  # the last link reaches the flange
