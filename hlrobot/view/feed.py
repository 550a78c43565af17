"""What the view knows from the bus: the newest state, EE pose, reference, plan and link mode,
and the executed EE path, parsed strictly from untrusted samples.

Zenoh delivers samples on its own threads; :meth:`ViewFeed.accept` is called there and only
parses and stores under a lock. The view's drawing loop takes a :meth:`ViewFeed.snapshot`.
Nothing a sample carries can raise out of :meth:`accept`: a malformed one is counted by reason
and dropped, and the previous values stay.
"""

from __future__ import annotations

import math
import threading
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hlrobot.bus.codec import PayloadError, decode

#: largest payload taken per topic [bytes]: the full-rate ones are ~1 kB, a plan with its samples ~50 kB
MAX_PAYLOAD_BYTES = {"plan": 4 << 20}
MAX_SMALL_PAYLOAD_BYTES = 64 << 10
#: most plan samples and obstacles drawn (a plan at 50 samples/s: 20 000 = 400 s)
MAX_PLAN_SAMPLES = 20_000
MAX_OBSTACLES = 64
#: largest obstacle dimension drawn [m] (a forged 1e30 m box would hide the scene)
MAX_OBSTACLE_SIZE_M = 10.0
MAX_COORDINATE_M = 100.0
TOPICS = ("state", "ee", "reference", "plan", "motion", "link/mode", "watchdog")
SHAPES = {"sphere": ("radius_m",), "cylinder": ("radius_m", "length_m"), "capsule": ("radius_m", "length_m"), "box": ("size_m",)}


class SampleError(ValueError):
    """A sample the view does not draw; the message names the field and what is allowed."""


@dataclass(frozen=True)
class ObstacleShape:
    kind: str
    name: str
    center_m: np.ndarray
    rpy_rad: np.ndarray
    radius_m: float | None = None
    length_m: float | None = None
    size_m: np.ndarray | None = None


@dataclass(frozen=True)
class PlanView:
    name: str
    p_ee_m: np.ndarray  # (N, 3)
    p_elbow_m: np.ndarray | None  # (N, 3)
    duration_s: float  # of the samples; 0 when the plan carries no valid times
    obstacles: tuple[ObstacleShape, ...]
    serial: int  # grows with each accepted plan


@dataclass
class Snapshot:
    """A consistent copy of what the feed holds (arrays are copies)."""

    q_rad: np.ndarray | None = None
    p_ee_m: np.ndarray | None = None
    p_ee_ref_m: np.ndarray | None = None
    p_elbow_ref_m: np.ndarray | None = None
    executed_ee_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    plan: PlanView | None = None
    link_mode: str = "?"
    quality: str = "?"
    motion: str = ""
    watchdog: str = ""
    received: dict = field(default_factory=dict)
    rejected: dict = field(default_factory=dict)
    state_serial: int = 0


def _finite_vec(x: Any, n: int, what: str, bound: float = math.inf) -> np.ndarray:
    if not isinstance(x, list) or len(x) != n:
        raise SampleError(f"{what}: expected a list of {n} numbers, got {type(x).__name__}{f' of {len(x)}' if isinstance(x, list) else ''}")
    if not all(type(v) in (int, float) for v in x):
        raise SampleError(f"{what}: expected {n} numbers (null or other types are not drawn)")
    a = np.array(x, dtype=float)
    if not np.isfinite(a).all() or (np.abs(a) > bound).any():
        raise SampleError(f"{what}: values must be finite{f' and within +-{bound:g}' if bound < math.inf else ''}")
    return a


def _points(x: Any, what: str) -> np.ndarray:
    if not isinstance(x, list) or not 1 <= len(x) <= MAX_PLAN_SAMPLES:
        raise SampleError(f"{what}: expected a list of 1 to {MAX_PLAN_SAMPLES} points")
    return np.array([_finite_vec(p, 3, f"{what}[{i}]", MAX_COORDINATE_M) for i, p in enumerate(x)])


def _obstacle(o: Any, i: int) -> ObstacleShape:
    where = f"obstacles[{i}]"
    if not isinstance(o, dict):
        raise SampleError(f"{where}: expected an object")
    kind = o.get("kind")
    if kind not in SHAPES:
        raise SampleError(f"{where}.kind: {kind!r} is not a shape; valid: {', '.join(SHAPES)}")
    dims: dict[str, Any] = {}
    for key in SHAPES[kind]:
        if key == "size_m":
            dims[key] = _finite_vec(o.get(key), 3, f"{where}.size_m", MAX_OBSTACLE_SIZE_M)
            if (dims[key] <= 0).any():
                raise SampleError(f"{where}.size_m: edge lengths must be > 0")
        else:
            v = o.get(key)
            if type(v) not in (int, float) or not 0.0 < v <= MAX_OBSTACLE_SIZE_M:
                raise SampleError(f"{where}.{key}: expected a number in (0, {MAX_OBSTACLE_SIZE_M:g}] m, got {v!r}")
            dims[key] = float(v)
    name = o.get("name", "")
    return ObstacleShape(
        kind=kind, name=name[:64] if isinstance(name, str) else "",
        center_m=_finite_vec(o.get("center_m"), 3, f"{where}.center_m", MAX_COORDINATE_M),
        rpy_rad=_finite_vec(o.get("rpy_rad", [0.0, 0.0, 0.0]), 3, f"{where}.rpy_rad", 100.0), **dims,
    )


def _label(x: Any, limit: int = 80) -> str:
    return x[:limit] if isinstance(x, str) else ""


class ViewFeed:
    """The newest of each topic, and the executed EE path of the current motion.

    ``trail_points``: how many executed EE positions are kept (the oldest go first);
    ``trail_spacing_m``: a new point is kept once the EE moved this far from the last one.
    """

    def __init__(self, trail_points: int = 4000, trail_spacing_m: float = 0.002) -> None:
        if trail_points < 2:
            raise ValueError(f"trail_points must be >= 2, got {trail_points}")
        if not trail_spacing_m >= 0.0:
            raise ValueError(f"trail_spacing_m must be >= 0 [m], got {trail_spacing_m}")
        self._lock = threading.Lock()
        self._trail: deque[np.ndarray] = deque(maxlen=trail_points)
        self._spacing_m = trail_spacing_m
        self._s = Snapshot()
        self._received: Counter[str] = Counter()
        self._rejected: Counter[str] = Counter()
        self._plan_serial = 0
        self.last_error = ""

    # ---- from Zenoh's threads ------------------------------------------------------------
    def accept(self, topic: str, payload: bytes | bytearray | memoryview) -> bool:
        """Parse one sample of ``topic`` (a key relative to the robot's root); False if dropped."""
        try:
            limit = MAX_PAYLOAD_BYTES.get(topic, MAX_SMALL_PAYLOAD_BYTES)
            if len(payload) > limit:
                raise SampleError(f"{topic}: payload of {len(payload)} bytes is over the view's {limit} bytes")
            body = decode(payload)
            handler = _HANDLERS.get(topic)
            if handler is None:
                raise SampleError(f"{topic}: not a topic the view draws; valid: {', '.join(TOPICS)}")
            with self._lock:
                handler(self, body)
                self._received[topic] += 1
            return True
        except (PayloadError, SampleError, RecursionError, ValueError, TypeError, KeyError, AttributeError) as exc:
            with self._lock:
                self._rejected[f"{topic}: {type(exc).__name__}"] += 1
                self.last_error = str(exc)[:300]
            return False

    def _state(self, b: dict) -> None:
        q = _finite_vec(b.get("q"), 7, "state.q", 100.0)
        s = self._s
        s.q_rad, s.state_serial = q, s.state_serial + 1
        s.link_mode, s.quality = _label(b.get("mode")) or s.link_mode, _label(b.get("quality")) or s.quality

    def _ee(self, b: dict) -> None:
        pose = b.get("pose")
        p = _finite_vec(pose.get("p") if isinstance(pose, dict) else None, 3, "ee.pose.p", MAX_COORDINATE_M)
        self._s.p_ee_m = p
        if not self._trail or float(np.linalg.norm(p - self._trail[-1])) >= self._spacing_m:
            self._trail.append(p)

    def _reference(self, b: dict) -> None:
        s = self._s
        pose = b.get("pose")
        s.p_ee_ref_m = _finite_vec(pose.get("p"), 3, "reference.pose.p", MAX_COORDINATE_M) if b.get("cartesian") is True and isinstance(pose, dict) else None
        s.p_elbow_ref_m = _finite_vec(b.get("p_elbow"), 3, "reference.p_elbow", MAX_COORDINATE_M) if b.get("elbow") is True else None

    def _plan(self, b: dict) -> None:
        samples = b.get("samples")
        if not isinstance(samples, dict):
            raise SampleError("plan.samples: expected an object with p_ee_m (and p_elbow_m)")
        p_ee = _points(samples.get("p_ee_m"), "plan.samples.p_ee_m")
        elbow = samples.get("p_elbow_m")
        p_elbow = None if elbow is None else _points(elbow, "plan.samples.p_elbow_m")
        obstacles = b.get("obstacles", [])
        if not isinstance(obstacles, list) or len(obstacles) > MAX_OBSTACLES:
            raise SampleError(f"plan.obstacles: expected a list of at most {MAX_OBSTACLES} obstacles")
        shapes = tuple(_obstacle(o, i) for i, o in enumerate(obstacles))
        if p_elbow is not None and len(p_elbow) != len(p_ee):
            raise SampleError(f"plan.samples.p_elbow_m: {len(p_elbow)} points, but p_ee_m has {len(p_ee)}")
        t = samples.get("t_s")
        duration_s = 0.0
        if isinstance(t, list) and len(t) == len(p_ee) and len(t) > 1 and all(type(v) in (int, float) for v in (t[0], t[-1])):
            duration_s = float(t[-1] - t[0]) if math.isfinite(t[-1] - t[0]) and 0 < t[-1] - t[0] < 1e5 else 0.0
        self._plan_serial += 1
        self._s.plan = PlanView(_label(b.get("name")), p_ee, p_elbow, duration_s, shapes, self._plan_serial)
        self._trail.clear()  # a new motion: its executed path starts now

    def _motion(self, b: dict) -> None:
        name, status, reason = _label(b.get("name")), _label(b.get("status")), _label(b.get("reason"), 200)
        self._s.motion = f"{name}: {status}" + (f" ({reason})" if reason else "")
        if name.endswith("/approach") and status == "completed":
            self._trail.clear()  # the motion itself starts now: its executed path is drawn, not the approach

    def _link_mode(self, b: dict) -> None:
        self._s.link_mode = _label(b.get("mode")) or self._s.link_mode

    def _watchdog(self, b: dict) -> None:
        armed, reason = b.get("armed"), _label(b.get("reason"), 200)
        self._s.watchdog = "armed" if armed is True else (f"tripped: {reason}" if armed is False else "")

    # ---- from the drawing loop ------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        with self._lock:
            s = self._s
            return Snapshot(
                q_rad=None if s.q_rad is None else s.q_rad.copy(), p_ee_m=s.p_ee_m, p_ee_ref_m=s.p_ee_ref_m, p_elbow_ref_m=s.p_elbow_ref_m,
                executed_ee_m=np.array(self._trail) if self._trail else np.zeros((0, 3)), plan=s.plan, link_mode=s.link_mode,
                quality=s.quality, motion=s.motion, watchdog=s.watchdog, received=dict(self._received), rejected=dict(self._rejected),
                state_serial=s.state_serial,
            )


_HANDLERS = {
    "state": ViewFeed._state, "ee": ViewFeed._ee, "reference": ViewFeed._reference, "plan": ViewFeed._plan,
    "motion": ViewFeed._motion, "link/mode": ViewFeed._link_mode, "watchdog": ViewFeed._watchdog,
}
