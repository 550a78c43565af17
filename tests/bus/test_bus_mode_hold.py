"""A hold request on cmd/mode stops a running motion within 10 cycles (counted as in
test_bus_estop_latency.py: from the cycle in progress at publication to the cycle that polled
the request; the next cycle answers with the hold) and new motions end at once until released."""

from __future__ import annotations

import time

import numpy as np
import pytest

from bus_helpers import Collector, LoopThread, bus_config, free_port, mock_runtime, tool_session, wait_until
from hlrobot.bus.codec import encode
from hlrobot.control.minimum_jerk import minimum_jerk_task_trajectory
from hlrobot.control.reference_player import ReferencePlayer
from hlrobot.driver.mock import MockDriver
from hlrobot.runtime.loop import MotionStatus

pytestmark = pytest.mark.bus


def test_hold_on_cmd_mode_stops_a_running_motion_within_10_cycles():
    port = free_port()
    cfg = bus_config(port)
    drv = MockDriver([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0], realtime=True)
    loop, bus, _ = mock_runtime(cfg, driver=drv)
    bus.inbox.on_mode = lambda req, lp: (True, "held" if lp.block_motions("operator hold") else "no motion") if req["mode"] == "hold" else (lp.release_motions(), (True, "ready"))[1]
    tool = tool_session(bus_config(port, listen=[], connect=[f"tcp/127.0.0.1:{port}"]))
    try:
        acks = Collector(tool, "hlrobot/lwr/ack")
        arm = loop.model
        tr = minimum_jerk_task_trajectory(arm.fk(drv.q, "flange"), [0.0, 0.0, 0.05], [0.0, 0.0, 0.0], 20.0)
        with LoopThread(loop):
            wait_until(lambda: bool(tool.info.peers_zid()), 5.0)
            motion = loop.start_motion(ReferencePlayer(tr))
            wait_until(lambda: motion.t_start_s is not None, 5.0)
            time.sleep(0.2)
            t_pub = time.monotonic_ns()
            tool.put("hlrobot/lwr/cmd/mode", encode("mode", {"mode": "hold", "id": "h", "t_ns": t_pub}))
            ack = acks.wait_for(lambda k, b: b.get("id") == "h", 5.0)[1]
            wait_until(lambda: motion.status is MotionStatus.ABORTED, 5.0)
            time.sleep(0.05)
            again = loop.start_motion(ReferencePlayer(tr))  # refused while held
            assert again.status is MotionStatus.ABORTED and again.reason == "operator hold"
            time.sleep(0.05)
        n = min(loop.timing.count, loop.timing.size)
        c_pub = int(np.searchsorted(loop.timing.t_recv_ns[:n], t_pub, side="right"))
        latency = ack["cycle"] - c_pub + 1  # + 1: the hold is the next cycle's answer
        print(f"\nmode hold -> motion stopped and held: {latency} cycles")
        assert ack["ok"] and ack["detail"] == "held"
        assert motion.reason == "operator hold" and 1 <= latency <= 10, latency
        assert loop.holding and drv.last_command.joint_stiffness.min() > 0 and not drv.last_command.tau_nm.any()
    finally:
        tool.close()
        bus.close()
