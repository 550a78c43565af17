"""``hlrobot bus init``: create the bus logins (outside the repo) and print how to use them.

The default bus (``bus.auth: usrpwd``) accepts only peers that log in; the runtime creates the
logins on first use too, so ``init`` is for setting them up ahead, for regenerating them
(``--force``: every old password stops working) and for finding them. Files and permissions:
hlrobot/bus/credentials.py. Exit code 0, or 2 for a bad config or folder.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bus", help="the bus logins: `hlrobot bus init` creates them (operator may command, monitor may watch)")
    bus_sub = p.add_subparsers(dest="bus_command", metavar="ACTION", required=True)
    init = bus_sub.add_parser("init", help="create the bus logins if missing (--force: new passwords) and print where they are")
    init.add_argument("--config", type=Path, help="app config whose bus section to use (folder, endpoints), e.g. configs/sim.yaml")
    init.add_argument("--dir", type=Path, help="folder for the logins (default: bus.credentials_dir, $HLROBOT_BUS_DIR, ~/.config/hlrobot/bus)")
    init.add_argument("--force", action="store_true", help="replace existing logins with new passwords (restart runtimes and tools after)")
    init.set_defaults(func=_init)


def _init(args: argparse.Namespace) -> int:
    import dataclasses

    from hlrobot.bus import credentials
    from hlrobot.bus.session import runtime_listen_endpoints
    from hlrobot.config.bus import BusConfig

    bus, robot = BusConfig(), "lwr"
    if args.config is not None:
        from hlrobot.config.app import load_app_config

        app = load_app_config(args.config)
        bus, robot = app.bus, app.robot.name
    if args.dir is not None:
        bus = dataclasses.replace(bus, credentials_dir=str(args.dir.expanduser().resolve()))
    folder = credentials.default_folder(bus.credentials_dir)
    try:
        creds, created = credentials.init(folder, runtime_listen_endpoints(bus) or list(bus.connect), force=args.force)
    except credentials.CredentialsError as exc:
        print(f"hlrobot bus init: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"hlrobot bus init: cannot write the logins in {folder}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"{'created' if created else 'kept the existing'} bus logins in {folder}")
    print(f"  {creds.dictionary_file}  the runtime's dictionary (user:password; only you may read it)")
    print(f"  {creds.tool_file('operator')}  login 'operator': may command (estop, rearm, goals, mode; only you may read it)")
    print(f"  {creds.tool_file('monitor')}  login 'monitor': may watch, not command (readable by every local user)")
    if bus.auth != "usrpwd":
        print("note: this config has bus.auth: none, so its runtime does not ask for these logins")
    print("hlrobot's own tools use them by default; generic tools:")
    print(f"  zenoh --config {creds.tool_file('monitor')} subscribe -k '{bus.key_prefix}/{robot}/state' --decoder json")
    print(f"  zenoh --config {creds.tool_file('operator')} put -k '{bus.key_prefix}/{robot}/cmd/estop' -v '{{\"v\":1}}'")
    return 0
