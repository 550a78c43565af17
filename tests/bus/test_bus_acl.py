"""The access-control example (configs/zenoh/acl_example.json5): only an authorised peer can e-stop
or send goals; a logged-in monitor can watch but its requests are dropped; a peer without
credentials cannot even connect. Credentials are generated per test; the ACL block is the example's."""

from __future__ import annotations

import json
import secrets
import time
from pathlib import Path

import pytest
import zenoh

from bus_helpers import ROBOT, Collector, LoopThread, Zero, bus_config, free_port, tool_session, wait_until, write_json_config
from hlrobot.bus.codec import encode
from hlrobot.bus.runtime_bus import RuntimeBus
from hlrobot.bus.session import get_value, load_json5
from hlrobot.cli.main import main
from hlrobot.config.runtime import WatchdogConfig
from hlrobot.config.safety import SafetyConfig
from hlrobot.driver.mock import MockDriver
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.runtime.loop import ControlLoop
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import TripReason, Watchdog

pytestmark = pytest.mark.bus
EXAMPLES = Path(__file__).resolve().parents[2] / "configs" / "zenoh"


@pytest.fixture
def acl(tmp_path):
    """(runtime loop with the ACL session, port, tool config files by role)."""
    port = free_port()
    pw = {u: secrets.token_hex(8) for u in ("runtime", "operator", "monitor")}
    creds = tmp_path / "credentials.txt"
    creds.write_text("".join(f"{u}:{p}\n" for u, p in pw.items()))
    conf = load_json5(EXAMPLES / "acl_example.json5")
    assert get_value(conf, "access_control/enabled") is True and get_value(conf, "access_control/default_permission") == "deny"
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("transport/auth/usrpwd", json.dumps({"user": "runtime", "password": pw["runtime"], "dictionary_file": str(creds)}))
    tools = {}
    for role in ("operator", "monitor"):
        t = load_json5(EXAMPLES / f"{role}.json5")
        t.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
        t.insert_json5("transport/auth/usrpwd/password", json.dumps(pw[role]))
        tools[role] = write_json_config(t, tmp_path / f"{role}.json")
    arm = lwr4_model("industrial")
    wd = Watchdog(config=WatchdogConfig(late_factor=100.0, stale_state_s=1.0, compute_budget_s=0.1))
    loop = ControlLoop(MockDriver([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0], realtime=True), arm, Zero(), safety=SafetyFilter.from_config(SafetyConfig(), arm, 0.001), watchdog=wd)
    bus = RuntimeBus.open(bus_config(port), ROBOT, model=arm, session=zenoh.open(conf))
    bus.attach(loop)
    loop.configure()
    loop.activate()
    yield loop, port, tools
    bus.close()


def _open(path: str) -> zenoh.Session:
    return zenoh.open(zenoh.Config.from_file(path))


def test_only_the_authorised_peer_can_estop_or_send_goals(acl):
    loop, port, tools = acl
    with LoopThread(loop):
        # a logged-in monitor sees the telemetry ...
        mon = _open(tools["monitor"])
        col = Collector(mon, f"hlrobot/{ROBOT}/state")
        col.wait_for(lambda k, p: True, 10.0)
        # ... but its requests are dropped by the runtime's access control
        mon.put(f"hlrobot/{ROBOT}/cmd/goal", encode("goal", {"task": "reach", "id": "mon"}))
        mon.put(f"hlrobot/{ROBOT}/cmd/estop", encode("estop", {"source": "monitor"}))
        # a peer without credentials cannot connect at all
        anon = tool_session(bus_config(port), login=None)
        anon_col = Collector(anon, f"hlrobot/{ROBOT}/state")
        anon.put(f"hlrobot/{ROBOT}/cmd/estop", encode("estop", {"source": "anonymous"}))
        anon_col.collect(1.0)
        assert not anon_col.samples and not anon.info.peers_zid()
        assert not loop.watchdog.tripped and not loop.inbox.goals and loop.inbox.estops == 0
        # the operator's requests arrive
        op = _open(tools["operator"])
        op_col = Collector(op, f"hlrobot/{ROBOT}/state")
        op_col.wait_for(lambda k, p: True, 10.0)
        op.put(f"hlrobot/{ROBOT}/cmd/goal", encode("goal", {"task": "reach", "id": "op"}))
        wait_until(lambda: len(loop.inbox.goals) == 1, 10.0)
        assert loop.inbox.goals[0].payload["id"] == "op"
        op.put(f"hlrobot/{ROBOT}/cmd/estop", encode("estop", {"source": "operator"}))
        wait_until(lambda: loop.watchdog.tripped, 10.0)
        assert loop.watchdog.trip_reason is TripReason.ESTOP
        wait_until(lambda: not loop.inbox.goals, 10.0)  # the queued goal is dropped by the e-stop
        assert [r.payload.get("source") for r in loop.inbox.history if r.kind == "estop"] == ["operator"]
        for s in (mon, anon, op):
            s.close()


def test_hlrobot_estop_needs_operator_credentials(acl, capsys):
    loop, port, tools = acl
    with LoopThread(loop):
        assert main(["estop", "--zenoh-config", tools["monitor"], "--timeout", "2"]) == 3
        assert "not authorised" in capsys.readouterr().err
        assert not loop.watchdog.tripped
        assert main(["estop", "--zenoh-config", tools["operator"], "--reason", "acl test", "--timeout", "10"]) == 0
        assert "acknowledged" in capsys.readouterr().out
        assert loop.watchdog.trip_reason is TripReason.ESTOP
        time.sleep(0.05)
        assert main(["rearm", "--zenoh-config", tools["operator"], "--timeout", "10"]) == 0
        wait_until(lambda: not loop.watchdog.tripped, 5.0)


def test_the_example_spells_out_the_default_bus_rules():
    from hlrobot.bus.access import runtime_access_control

    default = zenoh.Config()
    default.insert_json5("access_control", json.dumps(runtime_access_control("hlrobot")))  # Zenoh's normal form
    assert get_value(load_json5(EXAMPLES / "acl_example.json5"), "access_control") == get_value(default, "access_control")
