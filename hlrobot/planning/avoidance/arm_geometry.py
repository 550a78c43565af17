"""The arm as capsules between named frames, and its signed clearance to obstacles.

Each link is a capsule: the segment between two frames of an
:class:`~hlrobot.model.arm_model.ArmModel` (forward kinematics), inflated by a radius. The
clearance of a link to an obstacle is the signed distance from the link's segment to the
obstacle minus the link radius (:mod:`~hlrobot.planning.avoidance.obstacles`): negative when they
overlap. Its derivative w.r.t. the joints is (1 - u*) g^T J_a + u* g^T J_b, with u* the
closest point on the segment, g the obstacle's sdf gradient there and J_a, J_b the position
Jacobians of the segment's end frames (:class:`~hlrobot.planning.avoidance.chain_kinematics.ChainKinematics`).

Human arm radii (:func:`human_link_capsules`), rounded up from adult male anthropometry
(ANSUR II-style means: upper-arm circumference ~31-33 cm, forearm ~27-29 cm at its widest
and ~17 cm at the wrist, hand breadth ~8.5-9 cm): upper arm 0.05 m, forearm 0.04 m, hand
0.04 m (half the hand breadth; the capsule also covers the hand's ~3 cm thickness). A
capsule has one radius, so the wider end sets it: the estimates are conservative.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from hlrobot.model.arm_model import ArmModel
from hlrobot.planning.avoidance.chain_kinematics import ChainKinematics, end_pullback
from hlrobot.planning.avoidance.obstacles import Obstacle

#: radii [m] of the human arm's capsules: upper arm, forearm, hand (see module docs)
HUMAN_LINK_RADII_M = (0.05, 0.04, 0.04)


@dataclass(frozen=True)
class LinkCapsule:
    """A link: the segment ``frame_a`` -> ``frame_b`` inflated by ``radius_m``."""

    frame_a: str
    frame_b: str
    radius_m: float
    name: str = ""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.radius_m) and 0.0 <= self.radius_m <= 0.5):
            raise ValueError(f"link {self.name or self.frame_a + '-' + self.frame_b!r}: radius_m {self.radius_m!r} not allowed; allowed: 0 <= x <= 0.5 [m]")
        if self.frame_a == self.frame_b:
            raise ValueError(f"link {self.name!r}: frame_a and frame_b are both {self.frame_a!r}; a link needs two frames")

    @property
    def label(self) -> str:
        return self.name or f"{self.frame_a}-{self.frame_b}"


def human_link_capsules(model: ArmModel, radii_m: Sequence[float] = HUMAN_LINK_RADII_M) -> tuple[LinkCapsule, ...]:
    """Upper arm (shoulder-elbow), forearm (elbow-wrist), hand (wrist-fingertip, or wrist-hand) of a human arm model."""
    if len(radii_m) != 3:
        raise ValueError(f"radii_m: {len(radii_m)} values; expected 3 (upper arm, forearm, hand) [m]")
    hand_end = "fingertip" if model.has_frame("fingertip") else "hand"
    up, fo, ha = (float(r) for r in radii_m)
    return (
        LinkCapsule("shoulder", "elbow", up, "upper_arm"),
        LinkCapsule("elbow", "wrist", fo, "forearm"),
        LinkCapsule("wrist", hand_end, ha, "hand"),
    )


@dataclass(frozen=True)
class Clearances:
    """Link-obstacle clearances at samples.

    Attributes:
        distance_m: (O, N, L) signed clearance of link l to obstacle o at sample k [m].
        jacobian: (O, N, L, nq) its derivative w.r.t. q at that sample [m/rad], or None.
        closest_m: (O, N, L, 3) the closest point on each link's axis [m].
    """

    distance_m: np.ndarray
    jacobian: np.ndarray | None
    closest_m: np.ndarray


class ArmClearance:
    """Clearances of the capsules ``links`` of ``model`` to ``obstacles``."""

    def __init__(self, model: ArmModel, links: Sequence[LinkCapsule], obstacles: Sequence[Obstacle]) -> None:
        if not links:
            raise ValueError("ArmClearance needs at least one link capsule")
        self.links = tuple(links)
        self.obstacles = tuple(obstacles)
        frames = sorted({f for link in self.links for f in (link.frame_a, link.frame_b)})
        self.kinematics = ChainKinematics(model, frames)  # raises UnknownFrameError for a bad name
        self._ia = np.array([frames.index(link.frame_a) for link in self.links])
        self._ib = np.array([frames.index(link.frame_b) for link in self.links])
        self._radii = np.array([link.radius_m for link in self.links])

    @property
    def n_obstacles(self) -> int:
        return len(self.obstacles)

    def link_reach_bounds_m(self) -> np.ndarray:
        """(L, 2, nq): :meth:`ChainKinematics.reach_bounds_m` of each link's two end frames (a, b).

        A link's clearance to a convex obstacle moves no more than the farther of its two ends
        (the closest point of the segment is a convex combination of them), so along a straight
        path from q to q' it changes by at most max over the ends of sum_j R[l, end, j] |q'_j - q_j|.
        """
        R = self.kinematics.reach_bounds_m()
        return np.stack([R[self._ia], R[self._ib]], axis=1)

    def segments(self, q_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link end points a, b, each (N, L, 3) [m], at joint samples (N, nq)."""
        p = self.kinematics.positions_m(q_rad).transpose(1, 0, 2)
        return p[:, self._ia], p[:, self._ib]

    def evaluate(
        self, q_rad: np.ndarray, jacobian: bool = True, exact_within_m: float | None = None, only: Sequence[int] | None = None
    ) -> Clearances:
        """Clearances at joint samples ``q_rad`` (N, nq) to every obstacle (or to those at the indices ``only``).

        ``exact_within_m``: see :meth:`~hlrobot.planning.avoidance.obstacles.Obstacle.segment_distance`
        (the link radius is added to it); None: exact for every link and sample.
        """
        fb = self.kinematics.evaluate(q_rad) if jacobian else None
        p = (fb.positions_m if fb is not None else self.kinematics.positions_m(q_rad)).transpose(1, 0, 2)  # (N, F, 3)
        a, b = p[:, self._ia], p[:, self._ib]  # (N, L, 3)
        n, nl = a.shape[:2]
        chosen = self.obstacles if only is None else tuple(self.obstacles[i] for i in only)
        no = len(chosen)
        dist = np.empty((no, n, nl))
        closest = np.empty((no, n, nl, 3))
        jac = np.empty((no, n, nl, self.kinematics.nq)) if jacobian else None
        if fb is not None:
            J = fb.jacobians.transpose(1, 0, 2, 3)  # (N, F, 3, nq)
            ja, jb = J[:, self._ia], J[:, self._ib]
        for o, obs in enumerate(chosen):
            within = None if exact_within_m is None else exact_within_m + float(self._radii.max())
            sd = obs.segment_distance(a, b, within)
            dist[o] = sd.distance_m - self._radii
            closest[o] = a + sd.u[..., None] * (b - a)
            if jacobian:
                jac[o] = end_pullback(sd.grad_a, sd.grad_b, ja, jb)  # type: ignore[index]
        return Clearances(dist, jac, closest)
