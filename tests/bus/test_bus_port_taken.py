"""A runtime whose listen endpoint is taken (a Zenoh router there) connects to it instead of failing."""

from __future__ import annotations

import json
import logging

import zenoh

from bus_helpers import Collector, bus_config, free_port, tool_session
from hlrobot.bus.codec import encode
from hlrobot.bus.session import open_session


def _router(port: int) -> zenoh.Session:
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


def test_runtime_connects_to_the_router_on_its_port_and_tools_still_reach_it(caplog):
    port = free_port()
    cfg = bus_config(port)
    router = _router(port)
    try:
        with caplog.at_level(logging.WARNING, logger="hlrobot.bus"):
            runtime = open_session(cfg, "runtime")
        assert f"tcp/127.0.0.1:{port} is already taken" in caplog.text
        assert "requests on cmd/** (estop, rearm, goals, mode) are refused" in caplog.text
        tool = tool_session(cfg, login=None)  # the router does not authenticate: a login cannot connect there
        try:
            got = Collector(tool, "hlrobot/test/**")
            pub = runtime.declare_publisher("hlrobot/test/state")
            for _ in range(100):  # until the route through the router exists
                pub.put(encode("state", {"q": [1.0]}))
                try:
                    _, body, _ = got.wait_for(lambda k, p: k == "hlrobot/test/state", 0.05)
                    break
                except AssertionError:
                    continue
            else:
                raise AssertionError("the tool never received what the runtime published through the router")
            assert body["kind"] == "state" and body["q"] == [1.0]
        finally:
            tool.close()
            runtime.close()
    finally:
        router.close()


def test_a_port_taken_by_something_else_is_a_clear_error():
    import socket

    import pytest

    from hlrobot.bus.session import BusConfigError

    holder = socket.socket()
    holder.bind(("127.0.0.1", 0))  # bound, not listening: nothing to connect to there
    port = holder.getsockname()[1]
    try:
        with pytest.raises(BusConfigError, match=rf"listen \['tcp/127.0.0.1:{port}'\] is taken .* connecting there failed too"):
            open_session(bus_config(port), "runtime")
    finally:
        holder.close()
