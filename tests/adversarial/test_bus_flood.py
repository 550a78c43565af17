"""Back-pressure on the bus: a flood of 10 000 goals from another process is answered (queued up
to the bound, the rest refused), never silently dropped in the runtime, and an e-stop sent right
after it holds the arm within 10 cycles (counted as in tests/bus/test_bus_estop_latency.py: the
cycle in progress at publication to the first cycle answered with the hold). A goal queued
before the e-stop is dropped with a reply; one sent during it is refused; a re-arm applies now."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bus"))

from bus_helpers import Collector, LoopThread, bus_config, free_port, mock_runtime, tool_session, wait_until  # noqa: E402
from test_bus_estop_latency import HoldProbe  # noqa: E402

from hlrobot.bus.codec import encode  # noqa: E402
from hlrobot.bus.session import bus_credentials  # noqa: E402
from hlrobot.driver.mock import MockDriver  # noqa: E402
from hlrobot.driver.state import InterfaceMode  # noqa: E402
from hlrobot.safety.watchdog import TripReason  # noqa: E402

pytestmark = pytest.mark.bus
HERE = Path(__file__).resolve().parent
N_FLOOD = 10_000


def test_a_flood_of_goals_is_answered_and_an_estop_after_it_holds_within_10_cycles():
    port = free_port()
    cfg = bus_config(port)
    loop, bus, _ = mock_runtime(cfg, driver=MockDriver([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0], realtime=True))
    probe = HoldProbe(loop.telemetry, loop)
    loop.telemetry = probe
    try:
        with LoopThread(loop):
            # an authorised peer gone wrong (an anonymous one cannot even connect: test_bus_auth.py)
            login = bus_credentials(cfg, create=False).tool_file("operator")
            out = subprocess.run([sys.executable, str(HERE / "flood_peer.py"), f"tcp/127.0.0.1:{port}", str(N_FLOOD), str(login)],
                                 capture_output=True, text=True, timeout=120)
            assert out.returncode == 0, out.stderr
            report = json.loads(out.stdout.strip().splitlines()[-1])
            wait_until(lambda: len(probe.first_hold) == 1, 5.0)
        n = min(loop.timing.count, loop.timing.size)
        c_pub = int(np.searchsorted(loop.timing.t_recv_ns[:n], report["t_estop_ns"], side="right"))
        latency = probe.first_hold[0] - c_pub
    finally:
        bus.close()
    answered = report["queued"] + report["refused"]
    print(f"\nflood of {N_FLOOD} goals in {report['put_s']} s: {report['queued']} queued, {report['refused']} refused, {report['dropped']} dropped by the "
          f"e-stop, {N_FLOOD - answered} unanswered; e-stop -> hold {latency} cycles; inbox refused {bus.inbox.refused}")
    assert loop.watchdog.trip_reason is TripReason.ESTOP and report["estop_acked"]
    assert 1 <= latency <= 10, latency
    assert report["queued"] == cfg.max_pending_goals and report["dropped"] == cfg.max_pending_goals  # queued, then dropped by the e-stop
    assert answered == N_FLOOD  # every goal got an answer
    assert not loop.inbox.goals


def test_goals_during_an_estop_are_refused_and_a_refused_rearm_is_never_applied_later():
    port = free_port()
    cfg = bus_config(port)
    loop, bus, drv = mock_runtime(cfg)
    tool = tool_session(cfg.__class__(connect=[f"tcp/127.0.0.1:{port}"], listen=[]))
    try:
        col = Collector(tool, "hlrobot/lwr/ack")
        wait_until(lambda: bool(tool.info.peers_zid()), 5.0, step=loop.step)
        tool.put("hlrobot/lwr/cmd/estop", encode("estop", {"id": "e"}))
        wait_until(lambda: loop.watchdog.tripped, 5.0, step=loop.step)
        tool.put("hlrobot/lwr/cmd/goal", encode("goal", {"task": "T1", "id": "during"}))
        wait_until(lambda: any(r.kind == "goal" for r in loop.inbox.history), 5.0, step=loop.step)
        _, ack, _ = col.wait_for(lambda k, p: p.get("id") == "during", 5.0)
        assert not ack["ok"] and "re-arm first" in ack["detail"] and not loop.inbox.goals
        drv.mode = InterfaceMode.MONITOR  # the robot dropped out of command mode: re-arming must wait
        loop.run(max_cycles=5)
        tool.put("hlrobot/lwr/cmd/rearm", encode("rearm", {"id": "r"}))
        wait_until(lambda: any(r.kind == "rearm" for r in loop.inbox.history), 5.0, step=loop.step)
        _, ack, _ = col.wait_for(lambda k, p: p.get("id") == "r", 5.0)
        assert not ack["ok"] and loop.watchdog.tripped
        drv.mode = InterfaceMode.COMMAND  # the cause goes away: the refused re-arm is not applied now
        loop.run(max_cycles=500)
        assert loop.watchdog.tripped and loop.holding
    finally:
        tool.close()
        bus.close()
