"""`hlrobot serve` against the emulator (lockstep) in a background thread, with a tool session
connected to its bus, for the serve tests."""

from __future__ import annotations

import dataclasses
import sys
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "runtime"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bus"))

from bus_helpers import free_port, tool_session  # noqa: E402
from runtime_sim_fixtures import sim_test_config  # noqa: E402

from hlrobot.app.serve import serve  # noqa: E402
from hlrobot.config.bus import BusConfig  # noqa: E402


@dataclass
class RunningServe:
    tool: object  # the tool's zenoh.Session
    thread: threading.Thread
    out: dict = field(default_factory=dict)  # what serve returned, once it ended
    errors: list = field(default_factory=list)  # what it raised
    port: int = 0  # the runtime's bus port (tcp/127.0.0.1:port)


@contextmanager
def running_serve(max_goals: int | None = None) -> Iterator[RunningServe]:
    """Serve on a free bus port; on exit it is stopped and joined (``thread.is_alive()`` tells whether it ended)."""
    port = free_port()
    bus = BusConfig(listen=[f"tcp/127.0.0.1:{port}"])
    cfg = dataclasses.replace(sim_test_config("lockstep"), bus=bus)
    stop = threading.Event()
    run = RunningServe(tool=None, thread=threading.Thread(target=lambda: None), port=port)

    def body() -> None:
        try:
            run.out.update(serve(cfg, with_sim=True, stop=stop, max_goals=max_goals, say=lambda _: None))
        except BaseException as exc:  # reported by the test
            run.errors.append(exc)

    run.thread = threading.Thread(target=body, daemon=True)
    run.thread.start()
    run.tool = tool_session(dataclasses.replace(bus, listen=[], connect=[f"tcp/127.0.0.1:{port}"]))
    try:
        yield run
    finally:
        stop.set()
        run.thread.join(60.0)
        run.tool.close()  # type: ignore[attr-defined]
