"""Helpers for the bus tests: loopback sessions on free ports, a runtime loop on the mock driver,
and waiting for samples without fixed sleeps."""

from __future__ import annotations

import dataclasses
import queue
import socket
import time
from typing import Callable

import numpy as np
import zenoh

from hlrobot.bus.codec import PayloadError, decode
from hlrobot.bus.runtime_bus import RuntimeBus
from hlrobot.bus.session import open_session
from hlrobot.config.bus import BusConfig
from hlrobot.config.runtime import WatchdogConfig
from hlrobot.config.safety import SafetyConfig
from hlrobot.control.base import TorqueController
from hlrobot.driver.mock import MockDriver
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.runtime.loop import ControlLoop
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import Watchdog

Q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])
ROBOT = "lwr"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bus_config(port: int, **over) -> BusConfig:
    """Runtime listens on 127.0.0.1:port, no multicast; tools connect there."""
    return dataclasses.replace(BusConfig(listen=[f"tcp/127.0.0.1:{port}"]), **over)


class Collector:
    """A tool-side subscriber that collects decoded samples (callback into a queue)."""

    def __init__(self, session: zenoh.Session, keyexpr: str) -> None:
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self.samples: list[tuple[str, dict, str]] = []
        self._sub = session.declare_subscriber(keyexpr, lambda s: self._q.put((str(s.key_expr), s.payload.to_bytes(), str(s.encoding))))

    def _drain(self, timeout: float) -> bool:
        try:
            key, payload, enc = self._q.get(timeout=timeout)
        except queue.Empty:
            return False
        try:
            body = decode(payload)
        except PayloadError:
            body = {"_raw": payload}  # e.g. a malformed request the test itself sent
        self.samples.append((key, body, enc))
        return True

    def wait_for(self, pred: Callable[[str, dict], bool], timeout_s: float = 5.0) -> tuple[str, dict, str]:
        """The first collected (key, payload, encoding) matching ``pred``, waiting up to ``timeout_s``."""
        seen = 0
        deadline = time.monotonic() + timeout_s
        while True:
            for item in self.samples[seen:]:
                if pred(item[0], item[1]):
                    return item
            seen = len(self.samples)
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"no matching sample within {timeout_s} s; got keys {sorted({k for k, _, _ in self.samples})}")
            self._drain(min(left, 0.05))

    def collect(self, duration_s: float) -> None:
        end = time.monotonic() + duration_s
        while (left := end - time.monotonic()) > 0:
            self._drain(left)

    def keys(self, suffix: str) -> list[dict]:
        return [p for k, p, _ in self.samples if k.endswith("/" + suffix)]

    def close(self) -> None:
        self._sub.undeclare()


class Zero(TorqueController):
    name = "zero"

    def update(self, state, reference, dt_s, command):
        return self._emit(state, np.zeros(7), command)


def mock_runtime(cfg: BusConfig, *, controller=None, driver=None, safety_cfg: SafetyConfig | None = None, watchdog=None):
    """(loop, bus, driver): a loop on the mock driver with a RuntimeBus attached, activated."""
    arm = lwr4_model("industrial")
    drv = driver or MockDriver(Q0)
    safety = SafetyFilter.from_config(safety_cfg or SafetyConfig(), arm, 0.001)
    # the tests step the mock (1 ms of robot time per read) at irregular wall-clock intervals, so the
    # host-clock checks (late periods, stale state, compute budget) are relaxed unless a test sets them
    relaxed = Watchdog(config=WatchdogConfig(late_factor=100.0, stale_state_s=1.0, compute_budget_s=0.1))
    loop = ControlLoop(drv, arm, controller or Zero(), safety=safety, watchdog=watchdog or relaxed)
    bus = RuntimeBus.open(cfg, ROBOT, model=arm)
    bus.attach(loop)
    loop.configure()
    loop.activate()
    return loop, bus, drv


def tool_session(cfg: BusConfig, **kw) -> zenoh.Session:
    """A tool's session, logged in as the operator unless ``login="monitor"``."""
    return open_session(cfg, "tool", **kw)


def wait_until(pred: Callable[[], bool], timeout_s: float = 5.0, step: Callable[[], None] | None = None) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError("condition not met in time")
        if step is not None:
            step()
        else:
            time.sleep(0.005)


class LoopThread:
    """Run ``loop`` in a background thread (the mock paces it at its cycle with ``realtime=True``)."""

    def __init__(self, loop: ControlLoop) -> None:
        import threading

        self.loop = loop
        self._stop = False
        self.error: BaseException | None = None
        self._t = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        try:
            self.loop.run(stop=lambda: self._stop)
        except BaseException as exc:  # reported by stop()
            self.error = exc

    def __enter__(self) -> "LoopThread":
        self._t.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self) -> None:
        self._stop = True
        self._t.join(10.0)
        if self.error is not None:
            raise self.error


def write_json_config(conf: zenoh.Config, path) -> str:
    """A Zenoh config written back as a (JSON) file, for tools that take ``--zenoh-config``."""
    from pathlib import Path

    Path(path).write_text(str(conf))
    return str(path)
