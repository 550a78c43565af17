"""Forward kinematics and point Jacobians of named frames over many joint samples at once.

The obstacle term needs, at every time sample of a trajectory, the positions of the arm's
link end points and their position Jacobians. :class:`~hlrobot.model.arm_model.ArmModel`
answers that one configuration at a time (Pinocchio calls per sample dominate a solve);
this module evaluates the same chain -- read from the model's description, mount
(``T_world_base``) and tool -- for an (N, nq) batch with a handful of numpy operations.
Tests check it against the ArmModel (positions and Jacobians).

Revolute joints only (what :class:`~hlrobot.model.description.ChainDescription` allows):
the position Jacobian column of joint i for a point p downstream of it is z_i x (p - o_i),
with z_i the joint axis and o_i the joint origin, both in the world.

The same steps run in C (``_chain_kernel.c``) when it is built: the numpy form below is the
definition, ~40 array calls per evaluation whose overhead (0.7 ms for 101 samples) was a fifth
of Alg. 1's time; :func:`use_compiled_chain` switches between them (tests compare the two).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from hlrobot.geometry.se3 import transform_from_xyz_rpy
from hlrobot.model.arm_model import ArmModel, UnknownFrameError

try:
    from hlrobot.planning.avoidance import _chain_kernel
except ImportError:  # pragma: no cover - a broken install: the numpy definition still works
    _chain_kernel = None

_compiled = _chain_kernel is not None


def use_compiled_chain(enabled: bool) -> bool:
    """Evaluate chains in C (True, the default when built) or with the numpy definition (False,
    for tests and comparisons); returns the previous setting."""
    global _compiled
    if enabled and _chain_kernel is None:
        raise RuntimeError("the compiled chain kinematics is not built (reinstall: pip install -e .)")
    previous, _compiled = _compiled, bool(enabled)
    return previous


@dataclass(frozen=True)
class FrameBatch:
    """Frame positions and position Jacobians over samples.

    Attributes:
        positions_m: (F, N, 3) world positions [m] of the requested frames.
        jacobians: (F, N, 3, nq) d position / d q [m/rad].
    """

    positions_m: np.ndarray
    jacobians: np.ndarray


class ChainKinematics:
    """Batched FK of the frames ``frames`` of ``model`` (names as the ArmModel knows them)."""

    def __init__(self, model: ArmModel, frames: Sequence[str]) -> None:
        desc = model.description
        if not frames:
            raise ValueError("ChainKinematics needs at least one frame name")
        self.nq = desc.nq
        self.frames = tuple(frames)
        self._T_world_base = np.asarray(model.T_world_base, dtype=float)
        self._origins = np.stack([transform_from_xyz_rpy(j.origin_xyz_m, j.origin_rpy_rad) for j in desc.joints])
        self._axes = np.array([j.axis for j in desc.joints], dtype=float)
        links = {desc.base.name: -1} | {j.link.name: i for i, j in enumerate(desc.joints)}
        named = {f.name: (links[f.link], transform_from_xyz_rpy(f.xyz_m, f.rpy_rad)) for f in desc.frames}
        if model.T_parent_tool is not None and desc.tool_parent is not None:
            parent, T = named[desc.tool_parent]
            named["tool"] = (parent, T @ model.T_parent_tool)
        valid = ["world"] + list(links) + list(named)
        self._frame_spec: list[tuple[int, np.ndarray]] = []
        for name in self.frames:
            if name == "world":
                self._frame_spec.append((-2, np.eye(4)))
            elif name in named:
                self._frame_spec.append(named[name])
            elif name in links:
                self._frame_spec.append((links[name], np.eye(4)))
            else:
                raise UnknownFrameError(name, valid)
        # the kernel's inputs, contiguous once
        self._k_T = np.ascontiguousarray(self._T_world_base)
        self._k_origins = np.ascontiguousarray(self._origins)
        self._k_axes = np.ascontiguousarray(self._axes)
        self._k_links = np.array([float(link) for link, _ in self._frame_spec])
        self._k_X = np.ascontiguousarray(np.stack([X for _, X in self._frame_spec]))

    def reach_bounds_m(self) -> np.ndarray:
        """(F, nq): an upper bound, over every configuration, of the distance from frame f to the
        origin of joint j [m] (0 where joint j does not move the frame).

        Joint i's origin sits at a fixed offset t_i from joint i-1's frame and a frame at a fixed
        offset from its link, so |p_f - o_j| <= sum_{i=j+1..link} |t_i| + |offset_f|. Joint j moves
        the frame at |z_j x (p_f - o_j)| <= that per radian: along any straight path from q to q',
        the frame moves at most sum_j R[f, j] |q'_j - q_j|.
        """
        steps = np.linalg.norm(self._origins[:, :3, 3], axis=1)  # |t_i|
        R = np.zeros((len(self.frames), self.nq))
        for f, (link, X) in enumerate(self._frame_spec):
            for j in range(link + 1):  # link < 0 (world, base): no joint moves the frame
                R[f, j] = steps[j + 1 : link + 1].sum() + np.linalg.norm(X[:3, 3])
        return R

    def positions_m(self, q_rad: np.ndarray) -> np.ndarray:
        """(F, N, 3): the positions of :meth:`evaluate` without the Jacobians [m]."""
        q = self._checked(q_rad)
        if _compiled and len(q):
            pos = np.empty((len(self.frames), len(q), 3))
            _chain_kernel.chain(self._k_T, self._k_origins, self._k_axes, np.ascontiguousarray(q), self._k_links, self._k_X, pos, None)
            return pos
        return self.evaluate(q).positions_m

    def _checked(self, q_rad: np.ndarray) -> np.ndarray:
        q = np.asarray(q_rad, dtype=float)
        if q.ndim != 2 or q.shape[1] != self.nq:
            raise ValueError(f"q_rad: shape {q.shape}, expected (N, {self.nq})")
        return q

    def evaluate(self, q_rad: np.ndarray) -> FrameBatch:
        """Positions and Jacobians of the frames at every row of ``q_rad`` (N, nq)."""
        q = self._checked(q_rad)
        n = len(q)
        if _compiled and n:
            nf = len(self.frames)
            pos = np.empty((nf, n, 3))
            jac = np.empty((nf, n, 3, self.nq))
            _chain_kernel.chain(self._k_T, self._k_origins, self._k_axes, np.ascontiguousarray(q), self._k_links, self._k_X, pos, jac)
            return FrameBatch(pos, jac)
        T = np.broadcast_to(self._T_world_base, (n, 4, 4))
        link_T = []
        z = np.empty((self.nq, n, 3))
        o = np.empty((self.nq, n, 3))
        for i in range(self.nq):
            T = T @ self._origins[i]
            z[i] = T[:, :3, :3] @ self._axes[i]
            o[i] = T[:, :3, 3]
            T = T @ _rotation_batch(self._axes[i], q[:, i])
            link_T.append(T)
        nf = len(self.frames)
        pos = np.empty((nf, n, 3))
        jac = np.zeros((nf, n, 3, self.nq))
        for f, (link, X) in enumerate(self._frame_spec):
            if link == -2:
                pos[f] = 0.0
                continue
            base = np.broadcast_to(self._T_world_base, (n, 4, 4)) if link == -1 else link_T[link]
            pos[f] = base[:, :3, :3] @ X[:3, 3] + base[:, :3, 3]
            if link >= 0:
                # z_i x (p - o_i) for the joints upstream of the frame's link
                jac[f, :, :, : link + 1] = np.cross(z[: link + 1], pos[f][None] - o[: link + 1]).transpose(1, 2, 0)
        return FrameBatch(pos, jac)


def end_pullback(grad_a: np.ndarray, grad_b: np.ndarray, jac_a: np.ndarray, jac_b: np.ndarray) -> np.ndarray:
    """d/dq of a function of two points from its gradients w.r.t. them (..., 3) and their
    position Jacobians (..., 3, nq): grad_a @ jac_a + grad_b @ jac_b, shape (..., nq)."""
    if _compiled and grad_a.size:
        out = np.empty(jac_a.shape[:-2] + jac_a.shape[-1:])
        _chain_kernel.pullback(np.ascontiguousarray(grad_a), np.ascontiguousarray(grad_b), np.ascontiguousarray(jac_a),
                               np.ascontiguousarray(jac_b), out)
        return out
    return np.einsum("...i,...ij->...j", grad_a, jac_a) + np.einsum("...i,...ij->...j", grad_b, jac_b)


def _rotation_batch(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(N, 4, 4) rotations by ``angle`` about the unit ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    out = np.zeros((len(angle), 4, 4))
    out[:, :3, :3] = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    out[:, 3, 3] = 1.0
    return out
