"""Obstacle primitives and their signed distances to points and to segments.

Every primitive is a convex solid placed by a centre and a rotation (local frame); its
signed distance function (sdf) is exact: positive outside (the Euclidean distance to the
surface), negative inside (minus the depth to the nearest face), with its gradient (the
unit direction of steepest increase). Shapes (:class:`~hlrobot.config.tasks.ObstacleConfig`):

- ``sphere``: radius;
- ``capsule``: the points within radius of a segment of ``length_m`` along local z;
- ``cylinder``: a solid right circular cylinder, radius and height ``length_m`` along local z,
  centred on ``center_m`` (flat caps);
- ``box``: a cuboid with full edge lengths ``size_m`` along local x, y, z.

Segment distances (an arm link is a segment a-b with a radius) use that the sdf of a convex
solid is a convex function, so along a segment p(u) = a + u (b - a), u in [0, 1], it has
one minimum: spheres and capsules have it in closed form (point-segment, segment-segment);
boxes and cylinders find it by a vectorized golden-section search (``GOLDEN_ITERATIONS``
steps: the bracket shrinks to 0.618^n of the segment, 1e-5 of it by default -- a few
micrometres for an arm link, and the distance error is second order in that at an interior
minimum; the segment's ends are checked exactly; the search -- and for boxes and cylinders the
whole segment distance with its gradients -- runs in C, ``_segment_kernel.c``, with this
module's numpy form as its definition: ``use_compiled_search(False)``). The derivative of the minimum w.r.t. the segment's ends is
(1 - u*) g and u* g, g = grad sdf(p(u*)) (envelope theorem).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Sequence

import numpy as np

from hlrobot.geometry.so3 import rpy_to_matrix

if TYPE_CHECKING:
    from hlrobot.config.tasks import ObstacleConfig

try:
    from hlrobot.planning.avoidance import _segment_kernel
except ImportError:  # pragma: no cover - a broken install: the numpy definition still works
    _segment_kernel = None

GOLDEN_ITERATIONS = 24
_compiled = _segment_kernel is not None


def use_compiled_search(enabled: bool) -> bool:
    """Search boxes and cylinders in C (True, the default when built) or with the numpy
    definition (False, for tests and comparisons); returns the previous setting."""
    global _compiled
    if enabled and _segment_kernel is None:
        raise RuntimeError("the compiled segment search is not built (reinstall: pip install -e .)")
    previous, _compiled = _compiled, bool(enabled)
    return previous
_INV_PHI = (np.sqrt(5.0) - 1.0) / 2.0
_TINY = 1e-12


@dataclass(frozen=True)
class SegmentDistance:
    """Signed distances from segments to an obstacle and their gradients.

    Attributes:
        distance_m: (...) signed distance of the closest point of each segment [m].
        u: (...) where on the segment (0 at a, 1 at b) the closest point lies.
        gradient: (..., 3) grad sdf at that point (unit length outside the obstacle).
        grad_a, grad_b: (..., 3) d distance / d a and d distance / d b.
    """

    distance_m: np.ndarray
    u: np.ndarray
    gradient: np.ndarray
    grad_a: np.ndarray
    grad_b: np.ndarray


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A convex obstacle: centre [m] and rotation (world from local axes); subclasses add the size."""

    kind: ClassVar[str] = ""
    #: the size fields a subclass validates (> 0)
    _size_keys: ClassVar[tuple[str, ...]] = ()
    center_m: np.ndarray
    rotation: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        c = np.asarray(self.center_m, dtype=float)
        r = np.asarray(self.rotation, dtype=float)
        if c.shape != (3,) or not np.isfinite(c).all():
            raise ValueError(f"obstacle {self.name!r}: center_m must be 3 finite numbers [m]; got {self.center_m!r}")
        if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-9) or np.linalg.det(r) < 0.0:
            raise ValueError(f"obstacle {self.name!r}: rotation must be a proper 3x3 rotation matrix")
        object.__setattr__(self, "center_m", c)
        object.__setattr__(self, "rotation", r)
        for key in self._size_keys:
            v = np.asarray(getattr(self, key), dtype=float)
            if not (np.isfinite(v).all() and (v > 0.0).all()):
                raise ValueError(f"{self.kind} obstacle {self.name!r}: {key} {getattr(self, key)!r} not allowed; allowed: finite numbers > 0 [m]")

    def describe(self) -> dict:
        """JSON-able summary (kind, name, centre, sizes)."""
        out = {"kind": self.kind, "name": self.name, "center_m": self.center_m.tolist()}
        for key in self._size_keys:
            v = getattr(self, key)
            out[key] = np.asarray(v, dtype=float).tolist()
        return out

    # subclasses: sdf in the local frame
    def _local_sdf(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def signed_distance(self, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """sdf (...) [m] and its gradient (..., 3) at world points (..., 3)."""
        p = (np.asarray(points_m, dtype=float) - self.center_m) @ self.rotation
        d, g = self._local_sdf(p)
        return d, g @ self.rotation.T

    def segment_distance(self, a_m: np.ndarray, b_m: np.ndarray, exact_within_m: float | None = None) -> SegmentDistance:
        """Signed distance from each segment a-b (arrays (..., 3)) to the obstacle.

        ``exact_within_m``: search the closest point only on segments that may come within
        this distance (bounding-sphere test); farther ones take the point nearest to the
        obstacle's centre -- an upper bound on their distance that is exact to second order
        for a far obstacle, for a solver that only needs the near ones accurately. None:
        exact everywhere. Gradients are exact for either value (for the far ones they include
        how the point nearest to the centre moves along the segment).
        """
        a, b = np.asarray(a_m, dtype=float), np.asarray(b_m, dtype=float)
        if _compiled and self._kernel_kind is not None and a.size and (exact_within_m is None or exact_within_m >= 0.0):
            return self._compiled_distance(a, b, exact_within_m)
        ab = b - a
        if exact_within_m is None or not self._searched:
            u = self._segment_argmin(a, b)
            far = np.zeros(u.shape, dtype=bool)
        else:
            u = _point_segment_u(self.center_m, a, b)
            lower = np.linalg.norm(a + u[..., None] * ab - self.center_m, axis=-1) - self.bounding_radius_m
            far = lower >= exact_within_m
            near = ~far
            if near.any():
                u[near] = self._segment_argmin(a[near], b[near])
        d, g = self.signed_distance(a + u[..., None] * ab)
        grad_a = (1.0 - u)[..., None] * g
        grad_b = u[..., None] * g
        moving = far & (u > 0.0) & (u < 1.0)
        if moving.any():  # chain rule through u = ((c - a) . ab) / |ab|^2
            am, abm, gm, um = a[moving], ab[moving], g[moving], u[moving]
            den = np.maximum((abm * abm).sum(-1), _TINY)[..., None]
            du_db = (self.center_m - am) / den - 2.0 * um[..., None] * abm / den
            du_da = -(self.center_m - am) / den - abm / den + 2.0 * um[..., None] * abm / den
            gd = (gm * abm).sum(-1)[..., None]
            grad_a[moving] += gd * du_da
            grad_b[moving] += gd * du_db
        return SegmentDistance(d, u, g, grad_a, grad_b)

    #: True where :meth:`_segment_argmin` is a numerical search (not closed form)
    _searched: ClassVar[bool] = True

    @property
    def bounding_radius_m(self) -> float:
        """Radius of a sphere about the centre that contains the obstacle [m]."""
        raise NotImplementedError

    def _segment_argmin(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Golden-section search of the convex sdf along each segment (subclasses may do it in closed form)."""
        if _compiled and self._kernel_kind is not None:
            return self._compiled_argmin(self._kernel_kind, self._kernel_size(), a, b)
        # search in the local frame with the value-only sdf: half the work of the world-frame call
        a = (a - self.center_m) @ self.rotation
        ab = (b - self.center_m) @ self.rotation - a
        f = self._local_value
        lo = np.zeros(a.shape[:-1])
        hi = np.ones(a.shape[:-1])
        x1 = hi - _INV_PHI * (hi - lo)
        x2 = lo + _INV_PHI * (hi - lo)
        f1 = f(a + x1[..., None] * ab)
        f2 = f(a + x2[..., None] * ab)
        for _ in range(GOLDEN_ITERATIONS):
            left = f1 <= f2  # the minimum lies in [lo, x2]
            hi = np.where(left, x2, hi)
            lo = np.where(left, lo, x1)
            x2n = np.where(left, x1, lo + _INV_PHI * (hi - lo))
            x1n = np.where(left, hi - _INV_PHI * (hi - lo), x2)
            fnew = f(a + np.where(left, x1n, x2n)[..., None] * ab)
            f1, f2 = np.where(left, fnew, f2), np.where(left, f1, fnew)
            x1, x2 = x1n, x2n
        # the ends are candidates too (a minimum at u = 0 or 1 is only approached by the bracket)
        u = 0.5 * (lo + hi)
        cand = np.stack([np.zeros_like(u), u, np.ones_like(u)])
        vals = f(a[None] + cand[..., None] * ab[None])
        return np.take_along_axis(cand, np.argmin(vals, axis=0)[None], axis=0)[0]

    def _local_value(self, p: np.ndarray) -> np.ndarray:
        """sdf without its gradient, local frame (subclasses override when that is cheaper)."""
        return self._local_sdf(p)[0]

    #: the compiled kernel's kind for this shape (None: the numpy form)
    _kernel_kind: ClassVar[int | None] = None

    def _kernel_size(self) -> np.ndarray:
        raise NotImplementedError

    def _compiled_distance(self, a: np.ndarray, b: np.ndarray, exact_within_m: float | None) -> SegmentDistance:
        """segment_distance in C (``_segment_kernel.distance``: the same steps as the numpy form)."""
        a = np.ascontiguousarray(np.broadcast_to(a, np.broadcast_shapes(a.shape, b.shape)))
        b = np.ascontiguousarray(np.broadcast_to(b, a.shape))
        lead = a.shape[:-1]
        d, u = np.empty(lead), np.empty(lead)
        g, ga, gb = np.empty(a.shape), np.empty(a.shape), np.empty(a.shape)
        within = -1.0 if exact_within_m is None else float(exact_within_m)
        _segment_kernel.distance(self._kernel_kind, self._kernel_size(), self.center_m, np.ascontiguousarray(self.rotation), a, b, within,
                                 d, u, g, ga, gb, GOLDEN_ITERATIONS)
        return SegmentDistance(d, u, g, ga, gb)

    def _compiled_argmin(self, kind: int, size: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a, dtype=float)
        b = np.ascontiguousarray(b, dtype=float)
        u = np.empty(a.shape[:-1])
        _segment_kernel.argmin(kind, size, self.center_m, np.ascontiguousarray(self.rotation), a, b, u, GOLDEN_ITERATIONS)
        return u


@dataclass(frozen=True, eq=False)
class Sphere(Obstacle):
    kind: ClassVar[str] = "sphere"
    _size_keys: ClassVar[tuple[str, ...]] = ("radius_m",)
    radius_m: float = 0.0
    _searched: ClassVar[bool] = False

    @property
    def bounding_radius_m(self) -> float:
        return float(self.radius_m)

    def _local_sdf(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = np.linalg.norm(p, axis=-1)
        g = p / np.maximum(n, _TINY)[..., None]
        g = np.where((n > _TINY)[..., None], g, np.array([0.0, 0.0, 1.0]))
        return n - self.radius_m, g

    def _segment_argmin(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return _point_segment_u(self.center_m, a, b)


@dataclass(frozen=True, eq=False)
class Capsule(Obstacle):
    """Segment from -length/2 to +length/2 along local z, inflated by ``radius_m``."""

    kind: ClassVar[str] = "capsule"
    _size_keys: ClassVar[tuple[str, ...]] = ("radius_m", "length_m")
    radius_m: float = 0.0
    length_m: float = 0.0
    _searched: ClassVar[bool] = False

    @property
    def bounding_radius_m(self) -> float:
        return float(self.radius_m + 0.5 * self.length_m)

    def _local_sdf(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = 0.5 * self.length_m
        closest = np.zeros_like(p)
        closest[..., 2] = np.clip(p[..., 2], -h, h)
        v = p - closest
        n = np.linalg.norm(v, axis=-1)
        g = np.where((n > _TINY)[..., None], v / np.maximum(n, _TINY)[..., None], np.array([1.0, 0.0, 0.0]))
        return n - self.radius_m, g

    def _segment_argmin(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        axis = self.rotation[:, 2] * (0.5 * self.length_m)
        return _segment_segment_u(a, b, self.center_m - axis, self.center_m + axis)


@dataclass(frozen=True, eq=False)
class Cylinder(Obstacle):
    """Solid cylinder: radius ``radius_m``, height ``length_m`` along local z, centred."""

    kind: ClassVar[str] = "cylinder"
    _size_keys: ClassVar[tuple[str, ...]] = ("radius_m", "length_m")
    radius_m: float = 0.0
    length_m: float = 0.0

    @property
    def bounding_radius_m(self) -> float:
        return float(np.hypot(self.radius_m, 0.5 * self.length_m))

    def _local_sdf(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rho = np.linalg.norm(p[..., :2], axis=-1)
        radial = np.where((rho > _TINY)[..., None], p[..., :2] / np.maximum(rho, _TINY)[..., None], np.array([1.0, 0.0]))
        dr = rho - self.radius_m
        dz = np.abs(p[..., 2]) - 0.5 * self.length_m
        sz = np.where(p[..., 2] >= 0.0, 1.0, -1.0)
        out_r, out_z = np.maximum(dr, 0.0), np.maximum(dz, 0.0)
        outside = np.hypot(out_r, out_z)
        d = outside + np.minimum(np.maximum(dr, dz), 0.0)
        g = np.zeros(p.shape)
        is_out = outside > 0.0
        scale = np.where(is_out, 1.0 / np.maximum(outside, _TINY), 0.0)
        g[..., :2] = radial * (out_r * scale)[..., None]
        g[..., 2] = sz * out_z * scale
        # inside: the nearer of the mantle and the cap
        mantle = ~is_out & (dr >= dz)
        cap = ~is_out & (dr < dz)
        g[..., :2] = np.where(mantle[..., None], radial, g[..., :2])
        g[..., 2] = np.where(mantle, 0.0, np.where(cap, sz, g[..., 2]))
        g[..., :2] = np.where(cap[..., None], 0.0, g[..., :2])
        return d, g

    _kernel_kind: ClassVar[int | None] = None if _segment_kernel is None else _segment_kernel.CYLINDER

    def _kernel_size(self) -> np.ndarray:
        return np.array([self.radius_m, self.length_m, 0.0])

    def _local_value(self, p: np.ndarray) -> np.ndarray:
        # sqrt(x^2 + y^2) rather than hypot (no overflow at metre scale; hypot costs ~20 ns in C)
        dr = np.sqrt(p[..., 0] * p[..., 0] + p[..., 1] * p[..., 1]) - self.radius_m
        dz = np.abs(p[..., 2]) - 0.5 * self.length_m
        ro, zo = np.maximum(dr, 0.0), np.maximum(dz, 0.0)
        return np.sqrt(ro * ro + zo * zo) + np.minimum(np.maximum(dr, dz), 0.0)


@dataclass(frozen=True, eq=False)
class Box(Obstacle):
    """Cuboid with full edge lengths ``size_m`` along local x, y, z."""

    kind: ClassVar[str] = "box"
    _size_keys: ClassVar[tuple[str, ...]] = ("size_m",)
    size_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def bounding_radius_m(self) -> float:
        return float(np.linalg.norm(self._half))

    def _local_sdf(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        half = self._half
        s = np.where(p >= 0.0, 1.0, -1.0)
        q = np.abs(p) - half
        qo = np.maximum(q, 0.0)
        outside = np.linalg.norm(qo, axis=-1)
        inside = np.minimum(q.max(axis=-1), 0.0)
        is_out = outside > 0.0
        g_out = s * qo / np.maximum(outside, _TINY)[..., None]
        face = np.argmax(q, axis=-1)
        g_in = s * (np.arange(3) == face[..., None])
        return outside + inside, np.where(is_out[..., None], g_out, g_in)

    _kernel_kind: ClassVar[int | None] = None if _segment_kernel is None else _segment_kernel.BOX

    def _kernel_size(self) -> np.ndarray:
        return np.asarray(self.size_m, dtype=float)

    def _local_value(self, p: np.ndarray) -> np.ndarray:
        q = np.abs(p) - self._half
        return np.sqrt((np.maximum(q, 0.0) ** 2).sum(-1)) + np.minimum(q.max(axis=-1), 0.0)

    @property
    def _half(self) -> np.ndarray:
        return 0.5 * np.asarray(self.size_m, dtype=float)


def _point_segment_u(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    den = np.maximum((ab * ab).sum(-1), _TINY)
    return np.clip(((c - a) * ab).sum(-1) / den, 0.0, 1.0)


def _segment_segment_u(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Parameter on a-b of the closest pair between segments a-b and c-d (Ericson, Real-Time Collision Detection 5.1.9)."""
    d1, d2 = b - a, d - c
    r = a - c
    aa = (d1 * d1).sum(-1)
    ee = (d2 * d2).sum(-1)
    f = (d2 * r).sum(-1)
    cc = (d1 * r).sum(-1)
    bb = (d1 * d2).sum(-1)
    den = aa * ee - bb * bb
    s = np.where(den > _TINY, np.clip((bb * f - cc * ee) / np.maximum(den, _TINY), 0.0, 1.0), 0.0)
    t = (bb * s + f) / np.maximum(ee, _TINY)
    # t outside [0, 1]: clamp it and recompute s for that end of c-d
    s = np.where(t < 0.0, np.clip(-cc / np.maximum(aa, _TINY), 0.0, 1.0), s)
    s = np.where(t > 1.0, np.clip((bb - cc) / np.maximum(aa, _TINY), 0.0, 1.0), s)
    return s


def obstacle_from_config(cfg: "ObstacleConfig") -> Obstacle:
    """The primitive an :class:`~hlrobot.config.tasks.ObstacleConfig` describes."""
    cfg.check()
    rot = rpy_to_matrix(cfg.rpy_rad)
    center = np.asarray(cfg.center_m, dtype=float)
    if cfg.kind == "sphere":
        return Sphere(center, rot, cfg.name, radius_m=float(cfg.radius_m))  # type: ignore[arg-type]
    if cfg.kind == "capsule":
        return Capsule(center, rot, cfg.name, radius_m=float(cfg.radius_m), length_m=float(cfg.length_m))  # type: ignore[arg-type]
    if cfg.kind == "cylinder":
        return Cylinder(center, rot, cfg.name, radius_m=float(cfg.radius_m), length_m=float(cfg.length_m))  # type: ignore[arg-type]
    if cfg.kind == "box":
        return Box(center, rot, cfg.name, size_m=tuple(float(v) for v in cfg.size_m))  # type: ignore[union-attr]
    raise ValueError(f"obstacle kind {cfg.kind!r} not supported; allowed: sphere, capsule, cylinder, box")


def obstacles_from_config(cfgs: Sequence["ObstacleConfig"]) -> list[Obstacle]:
    return [obstacle_from_config(c) for c in cfgs]
