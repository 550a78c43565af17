"""The two ways samples leave the runtime process.

- :class:`ReliablePublisher`: events (safety, watchdog, motions, plans, metrics, acks) must
  arrive, so they go out with reliability RELIABLE and congestion control BLOCK — which may
  wait when the network is congested, so never in the loop thread. The loop appends
  ``(key, kind, body)`` to a bounded deque and sets an Event; one daemon thread sleeps in
  ``Event.wait`` (GIL released) and encodes and puts. A full queue drops the oldest (counted).
- :class:`SampleThread` (``bus.publisher: thread``): the same hand-off for full-rate samples,
  whose publishers use congestion control DROP. Measured against encoding and putting directly
  in the loop (``bus.publisher: direct``, the default) by tests/bus/bench_telemetry.py.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any, Callable

import zenoh

from hlrobot.bus.codec import encode_any

_JSON = zenoh.Encoding.APPLICATION_JSON


class _Worker:
    """A bounded deque drained by one daemon thread that sleeps until woken."""

    def __init__(self, name: str, max_queue: int, handle: Callable[[tuple], None]) -> None:
        self._queue: deque[tuple] = deque(maxlen=max_queue)
        self._wake = threading.Event()
        self._stop = False
        self._handle = handle
        self.dropped = 0
        self.sent = 0
        self.errors = 0
        self.last_error = ""
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, item: tuple) -> None:
        """Loop thread: never blocks (a full queue drops its oldest item)."""
        q = self._queue
        if len(q) == q.maxlen:
            self.dropped += 1
        q.append(item)
        self._wake.set()

    def _run(self) -> None:
        q = self._queue
        while True:
            self._wake.wait()
            self._wake.clear()
            while q:
                item = q.popleft()
                try:
                    self._handle(item)
                    self.sent += 1
                except Exception as exc:  # a bad payload or a closed session must not kill the thread
                    self.errors += 1
                    self.last_error = f"{type(exc).__name__}: {exc}"
            if self._stop:
                return

    def close(self, timeout_s: float = 2.0) -> None:
        """Send what is queued, then stop the thread."""
        self._stop = True
        self._wake.set()
        self._thread.join(timeout_s)


class ReliablePublisher:
    def __init__(self, session: zenoh.Session, max_queue: int = 4096, observer: Callable[[str, str, Any], None] | None = None) -> None:
        self._session = session
        self._publishers: dict[str, Any] = {}
        #: sees every event this thread sends (hlrobot.bus.event_lines prints the operator's ones)
        self.observer = observer
        self._worker = _Worker("hlrobot-bus-events", max_queue, self._put)

    def _put(self, item: tuple) -> None:
        key, kind, body = item
        if self.observer is not None:
            try:
                self.observer(key, kind, body)
            except Exception:  # printing must never stop publishing
                pass
        pub = self._publishers.get(key)
        if pub is None:
            pub = self._publishers[key] = self._session.declare_publisher(
                key, encoding=_JSON, congestion_control=zenoh.CongestionControl.BLOCK,
                priority=zenoh.Priority.INTERACTIVE_HIGH, reliability=zenoh.Reliability.RELIABLE,
            )
        pub.put(encode_any(kind, body))

    def submit(self, key: str, kind: str, body: Any) -> None:
        self._worker.submit((key, kind, body))

    @property
    def stats(self) -> dict:
        w = self._worker
        return {"sent": w.sent, "dropped": w.dropped, "errors": w.errors, "last_error": w.last_error}

    def close(self) -> None:
        self._worker.close()
        for p in self._publishers.values():
            p.undeclare()
        self._publishers.clear()


class SampleThread:
    """Format and put full-rate samples off the loop thread, on already-declared DROP publishers."""

    def __init__(self, max_queue: int = 256) -> None:
        self._worker = _Worker("hlrobot-bus-samples", max_queue, self._put)

    @staticmethod
    def _put(item: tuple) -> None:
        publisher, fmt, args = item
        publisher.put(fmt(*args))

    def submit(self, publisher: Any, fmt: Callable[..., bytes], args: tuple) -> None:
        """``fmt(*args)`` is the payload; args must be copies (lists), not the loop's arrays."""
        self._worker.submit((publisher, fmt, args))

    @property
    def stats(self) -> dict:
        w = self._worker
        return {"sent": w.sent, "dropped": w.dropped, "errors": w.errors}

    def close(self) -> None:
        self._worker.close()
