"""``hlrobot view``'s body: subscribe to the robot's topics, serve the viser scene, redraw it.

Zenoh's callback threads only parse into the :class:`~hlrobot.view.feed.ViewFeed`; the main thread
redraws at ``rate_hz`` (the runtime publishes state at its telemetry rate; the browser needs no
more than a screen's rate). This is a tool process, never the runtime's.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

from hlrobot.bus.keys import BusKeys
from hlrobot.model.arm_model import ArmModel
from hlrobot.view.feed import TOPICS, ViewFeed
from hlrobot.view.robot_shapes import RobotShapes


@dataclass(frozen=True)
class ViewOptions:
    host: str = "127.0.0.1"
    port: int = 8080
    rate_hz: float = 30.0
    duration_s: float = 0.0  # 0: until stopped
    trail_points: int = 4000

    def __post_init__(self) -> None:
        if not 0 <= self.port <= 65535:
            raise ValueError(f"port must be 0..65535, got {self.port}")
        if not 0.5 <= self.rate_hz <= 120.0:
            raise ValueError(f"rate_hz must be in [0.5, 120] [Hz], got {self.rate_hz}")
        if not self.duration_s >= 0.0:
            raise ValueError(f"duration_s must be >= 0 [s] (0: until stopped), got {self.duration_s}")


def check_host(host: str) -> None:
    """OSError unless a socket can be bound on ``host`` (viser retries a failed bind on the next
    port forever, so an address that is not this machine's would hang the view)."""
    import socket

    for family, kind, proto, _name, addr in socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM):
        with socket.socket(family, kind, proto) as s:
            s.bind(addr[:2] if family == socket.AF_INET else addr)
        return


def subscribe(session: Any, keys: BusKeys, feed: ViewFeed) -> list:
    """One subscriber per topic the view draws; their callbacks feed ``feed``."""
    subs = []
    for topic in TOPICS:
        subs.append(session.declare_subscriber(keys.key(topic), lambda s, t=topic: feed.accept(t, s.payload.to_bytes())))
    return subs


def serve_view(
    session: Any, keys: BusKeys, model: ArmModel, opts: ViewOptions, *, say: Callable[[str], None] = print,
    stop: Callable[[], bool] = lambda: False, silence_hint: str = "",
) -> dict:
    """Run the view until ``stop()``, ``opts.duration_s`` or Ctrl-C; returns what it received and
    dropped. ``silence_hint`` is said once when nothing arrived in SILENCE_HINT_S."""
    from hlrobot.bus.tool_args import SILENCE_HINT_S

    import viser

    from hlrobot.view.scene import LiveScene

    check_host(opts.host)
    feed = ViewFeed(trail_points=opts.trail_points)
    server = viser.ViserServer(host=opts.host, port=opts.port, label=f"hlrobot view: {keys.root}", verbose=False)
    subs = []
    try:
        scene = LiveScene(server, RobotShapes(model), f"hlrobot view · {keys.root}")
        subs = subscribe(session, keys, feed)
        say(f"hlrobot view: http://{opts.host}:{server.get_port()}/ (robot {keys.root}; Ctrl-C to stop)")
        period = 1.0 / opts.rate_hz
        t_end = time.monotonic() + opts.duration_s if opts.duration_s > 0 else None
        try:  # Ctrl-C is how a view is stopped: it ends with the summary like a --duration
            said_state, said_plan = False, 0
            next_t = time.monotonic()
            t_hint = next_t + SILENCE_HINT_S if silence_hint else None
            while not stop() and (t_end is None or time.monotonic() < t_end):
                snap = feed.snapshot()
                scene.draw(snap)
                if t_hint is not None and time.monotonic() > t_hint:
                    t_hint = None
                    if not snap.received:
                        say(silence_hint)
                if not said_state and snap.q_rad is not None:
                    said_state = True
                    say(f"hlrobot view: drawing the robot from {keys.state}")
                if snap.plan is not None and snap.plan.serial != said_plan:
                    said_plan = snap.plan.serial
                    say(f"hlrobot view: plan '{snap.plan.name}': {len(snap.plan.p_ee_m)} samples, {len(snap.plan.obstacles)} obstacles")
                next_t += period
                time.sleep(max(0.0, next_t - time.monotonic()))
                if time.monotonic() - next_t > 1.0:  # fell behind (a stopped process): no catch-up burst
                    next_t = time.monotonic()
        except KeyboardInterrupt:
            pass
        snap = feed.snapshot()
        return {"received": snap.received, "rejected": snap.rejected, "last_error": feed.last_error, "port": server.get_port()}
    finally:
        for sub in subs:
            sub.undeclare()
        server.stop()
