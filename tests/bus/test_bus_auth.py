"""Security by default: the default bus (``bus.auth: usrpwd``) lets only the ``operator`` login
command; ``monitor`` watches; a peer without a login cannot even connect. Logins come from
``hlrobot bus init`` (here: the test session's folder, $HLROBOT_BUS_DIR, see conftest.py)."""

from __future__ import annotations

import dataclasses
import logging
import os
import stat

import pytest

from bus_helpers import ROBOT, Collector, LoopThread, bus_config, free_port, mock_runtime, tool_session, wait_until
from hlrobot.bus import credentials
from hlrobot.bus.codec import encode
from hlrobot.bus.session import BusConfigError, open_session
from hlrobot.cli.main import main
from hlrobot.config.bus import BusConfig
from hlrobot.safety.watchdog import TripReason

pytestmark = pytest.mark.bus


@pytest.fixture
def runtime():
    port = free_port()
    cfg = bus_config(port)
    assert BusConfig().auth == "usrpwd" and cfg.auth == "usrpwd"  # the default, not a test setting
    loop, bus, _ = mock_runtime(cfg)
    with LoopThread(loop):
        yield loop, cfg, port
    bus.close()


def test_anonymous_and_monitor_requests_are_dropped_the_operators_honoured(runtime):
    loop, cfg, _ = runtime
    sessions = []
    try:
        # no login: the handshake fails, nothing is received, its e-stop and goal never arrive
        anon = tool_session(cfg, login=None)
        sessions.append(anon)
        anon_col = Collector(anon, f"hlrobot/{ROBOT}/state")
        anon.put(f"hlrobot/{ROBOT}/cmd/goal", encode("goal", {"task": "reach", "id": "anon"}))
        anon.put(f"hlrobot/{ROBOT}/cmd/estop", encode("estop", {"source": "anonymous"}))
        anon_col.collect(1.0)
        assert not anon_col.samples and not list(anon.info.peers_zid())
        # the monitor login watches ...
        mon = tool_session(cfg, login="monitor")
        sessions.append(mon)
        Collector(mon, f"hlrobot/{ROBOT}/state").wait_for(lambda k, p: True, 10.0)
        # ... but its requests are dropped by the runtime's access control
        mon.put(f"hlrobot/{ROBOT}/cmd/goal", encode("goal", {"task": "reach", "id": "mon"}))
        mon.put(f"hlrobot/{ROBOT}/cmd/estop", encode("estop", {"source": "monitor"}))
        # the operator's requests arrive (after the monitor's, on another session: give those time)
        op = tool_session(cfg)
        sessions.append(op)
        Collector(op, f"hlrobot/{ROBOT}/state").wait_for(lambda k, p: True, 10.0)
        op.put(f"hlrobot/{ROBOT}/cmd/goal", encode("goal", {"task": "reach", "id": "op"}))
        wait_until(lambda: len(loop.inbox.goals) == 1, 10.0)
        assert loop.inbox.goals[0].payload["id"] == "op" and not loop.watchdog.tripped
        op.put(f"hlrobot/{ROBOT}/cmd/estop", encode("estop", {"source": "operator"}))
        wait_until(lambda: loop.watchdog.tripped, 10.0)
        assert loop.watchdog.trip_reason is TripReason.ESTOP
        assert [r.payload.get("source") for r in loop.inbox.history if r.kind == "estop"] == ["operator"]
        assert all(r.payload.get("id") != "mon" for r in loop.inbox.history)
    finally:
        for s in sessions:
            s.close()


def test_the_cli_tools_log_in_by_themselves(runtime, capsys):
    loop, _, port = runtime
    ep = f"tcp/127.0.0.1:{port}"
    assert main(["echo", "state", "--connect", ep, "--count", "1", "--duration", "20"]) == 0  # as monitor
    assert '"kind": "state"' in capsys.readouterr().out
    assert main(["estop", "--connect", ep, "--anonymous", "--timeout", "2"]) == 3
    assert not loop.watchdog.tripped
    assert main(["estop", "--connect", ep, "--reason", "auth test", "--timeout", "10"]) == 0  # as operator
    assert loop.watchdog.trip_reason is TripReason.ESTOP


def test_bus_init_writes_private_logins_and_keeps_them(tmp_path, capsys):
    folder = tmp_path / "logins"
    assert main(["bus", "init", "--dir", str(folder)]) == 0
    out = capsys.readouterr().out
    assert f"created bus logins in {folder}" in out and "zenoh --config" in out
    mode = {f.name: stat.S_IMODE(f.stat().st_mode) for f in folder.iterdir()}
    assert mode == {"passwords.txt": 0o600, "operator.json5": 0o600, "monitor.json5": 0o644}
    first = credentials.load(folder).passwords
    assert set(first) == {"runtime", "operator", "monitor"} and len(set(first.values())) == 3
    assert main(["bus", "init", "--dir", str(folder)]) == 0
    assert "kept the existing" in capsys.readouterr().out and credentials.load(folder).passwords == first
    assert main(["bus", "init", "--dir", str(folder), "--force"]) == 0
    again = credentials.load(folder).passwords
    assert all(again[u] != first[u] for u in first)
    # the tool logins are complete Zenoh configs with the new passwords
    import zenoh

    conf = zenoh.Config.from_file(str(folder / "operator.json5"))
    assert '"operator"' in conf.get_json("transport/auth/usrpwd/user") and again["operator"] in conf.get_json("transport/auth/usrpwd/password")


@pytest.mark.parametrize("text, what", [
    ("runtime:abc\n", "32-hex-digit password"),
    ("root:" + "0" * 32 + "\n", "user one of runtime, operator, monitor"),
    ("runtime:" + "0" * 32 + "\n", "no password for operator, monitor"),
    ("x" * 5000, "more than a credentials file holds"),
])
def test_malformed_logins_are_refused_with_the_reason(tmp_path, text, what):
    (tmp_path / "passwords.txt").write_text(text)
    with pytest.raises(credentials.CredentialsError, match=what):
        credentials.load(tmp_path)
    with pytest.raises(BusConfigError, match=what):  # the runtime names it too, instead of starting open
        open_session(bus_config(free_port(), credentials_dir=str(tmp_path)), "runtime")


def test_a_runtime_creates_the_logins_on_first_use_and_a_tool_without_them_says_what_to_do(tmp_path, caplog):
    folder = tmp_path / "fresh"
    cfg = bus_config(free_port(), credentials_dir=str(folder))
    with pytest.raises(BusConfigError, match="run `hlrobot bus init`"):
        open_session(cfg, "tool")
    with caplog.at_level(logging.WARNING, logger="hlrobot.bus"):
        s = open_session(cfg, "runtime")
    s.close()
    assert f"created the bus logins in {folder}" in caplog.text
    assert (folder / "passwords.txt").is_file() and os.stat(folder / "passwords.txt").st_mode & 0o077 == 0


def test_auth_none_is_open_to_anyone():
    cfg = bus_config(free_port(), auth="none")
    runtime = open_session(cfg, "runtime")
    try:
        anon = open_session(dataclasses.replace(cfg), "tool", login=None)
        col = Collector(anon, f"hlrobot/{ROBOT}/x")
        pub = runtime.declare_publisher(f"hlrobot/{ROBOT}/x")
        for _ in range(100):
            pub.put(encode("x", {}))
            try:
                col.wait_for(lambda k, p: True, 0.05)
                break
            except AssertionError:
                continue
        assert col.samples
        anon.close()
    finally:
        runtime.close()


def test_tools_that_reach_nobody_say_so_with_the_endpoint_and_login(capsys):
    ep = f"tcp/127.0.0.1:{free_port()}"  # nobody listens there
    assert main(["estop", "--connect", ep, "--timeout", "0.5"]) == 3
    err = capsys.readouterr().err
    assert f"no runtime subscribes to hlrobot/lwr/cmd/estop within 0.5 s ({ep}, login operator)" in err
    assert main(["echo", "state", "--connect", ep, "--duration", "6"]) == 0
    err = capsys.readouterr().err
    assert f"no sample on hlrobot/lwr/state in 5 s ({ep}, login monitor); still listening" in err


def test_a_bus_that_cannot_be_opened_is_one_line_not_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.json5"
    bad.write_text("{ mode: ")
    assert main(["echo", "state", "--zenoh-config", str(bad), "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hlrobot echo: bus: ") and "not a valid Zenoh config" in err and "Traceback" not in err
