"""How the command-line tools (echo, record, estop, rearm) reach a runtime's bus.

``--config FILE`` (an app config such as configs/sim.yaml) gives the robot name and the
``bus`` section, whose runtime endpoints the tool connects to; ``--connect EP`` replaces those
endpoints; ``--zenoh-config FILE`` replaces everything with the tool's own Zenoh JSON5 (e.g.
credentials for a runtime with its own access control: configs/zenoh/operator.json5). Without
it a tool logs in with the bus logins of ``hlrobot bus init`` (hlrobot/bus/credentials.py).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from hlrobot.bus.keys import BusKeys
from hlrobot.config.bus import BusConfig


def add_bus_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("bus")
    g.add_argument("--config", type=Path, help="app config (robot name and bus section), e.g. configs/sim.yaml")
    g.add_argument("--robot", help="robot name in the keys (default: the config's robot.name, else 'lwr')")
    g.add_argument("--connect", action="append", metavar="ENDPOINT", help="Zenoh endpoint of the runtime or a router (repeatable)")
    g.add_argument("--zenoh-config", type=Path, metavar="FILE", help="this tool's own Zenoh JSON5 config (credentials, TLS)")
    g.add_argument("--anonymous", action="store_true",
                   help="connect without a bus login (an endpoint that does not authenticate: a plain router, bus.auth: none)")


def bus_settings(args: argparse.Namespace) -> tuple[BusConfig, BusKeys]:
    """The bus config and keys the arguments describe (errors name the file and key)."""
    bus, robot = BusConfig(), "lwr"
    if args.config is not None:
        from hlrobot.config.app import load_app_config

        app = load_app_config(args.config)
        bus, robot = app.bus, app.robot.name
    if args.connect:
        # explicit endpoints: connect there only, whatever the runtime's own file says
        bus = dataclasses.replace(bus, connect=list(args.connect), listen=[], zenoh_config=None)
    return bus, BusKeys.for_robot(args.robot or robot, bus.key_prefix)


def open_tool_session(args: argparse.Namespace, login: str = "monitor"):
    """(session, bus config, keys) for a tool, logged in as ``login`` (operator: may command;
    monitor: may watch) unless ``--zenoh-config`` brings its own login."""
    from hlrobot.bus.session import open_session

    bus, keys = bus_settings(args)
    return open_session(bus, "tool", args.zenoh_config, None if args.anonymous else login), bus, keys


#: a tool that has received nothing for this long says so once (it keeps listening)
SILENCE_HINT_S = 5.0


def silence_hint(tool: str, args: argparse.Namespace, bus: BusConfig, expr: str) -> str:
    """The one line a listening tool prints when nothing came in :data:`SILENCE_HINT_S`."""
    from hlrobot.bus.session import runtime_listen_endpoints

    where = args.zenoh_config or ", ".join(list(bus.connect) + runtime_listen_endpoints(bus)) or "no endpoint"
    login = "its own file" if args.zenoh_config else ("none (--anonymous)" if args.anonymous else "monitor")
    return (f"hlrobot {tool}: no sample on {expr} in {SILENCE_HINT_S:g} s ({where}, login {login}); still listening: "
            "is a runtime publishing there, and was the login accepted?")
