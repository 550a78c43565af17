"""``hlrobot estop`` and ``hlrobot rearm``: operator requests to a running runtime over the bus.

``estop`` publishes on ``cmd/estop`` (reliable, blocking congestion control, real-time
priority, express) and waits for the runtime's ``ack``; the runtime latches a safe hold on the
cycle after it polls the request. ``rearm`` publishes on ``cmd/rearm``; the runtime refuses
while a trip cause persists and says why. Exit code: 0 acknowledged (and, for rearm,
re-armed), 1 refused, 3 no runtime answered within ``--timeout`` (none reachable, or this peer
is not authorised to publish on cmd/** — see configs/zenoh/README.md).
"""

from __future__ import annotations

import argparse
import os
import socket
import sys
import time
import uuid


def register(sub: argparse._SubParsersAction) -> None:
    from hlrobot.bus.tool_args import add_bus_arguments
    from hlrobot.cli.arg_types import positive_float

    for name, help_ in (("estop", "stop the arm: the runtime latches a safe hold (needs a re-arm to command again)"),
                        ("rearm", "clear a watchdog trip or e-stop (refused while its cause persists)")):
        p = sub.add_parser(name, help=help_)
        p.add_argument("--reason", default="", help="why (logged by the runtime and in the ack)")
        p.add_argument("--timeout", type=positive_float, default=5.0, help="seconds to wait for a runtime to acknowledge (default 5)")
        add_bus_arguments(p)
        p.set_defaults(func=_run, request=name)


def _run(args: argparse.Namespace) -> int:
    import queue

    import zenoh

    from hlrobot.bus.codec import PayloadError, decode, encode
    from hlrobot.bus.tool_args import open_tool_session

    session, bus, keys = open_tool_session(args, login="operator")
    key = keys.cmd_estop if args.request == "estop" else keys.cmd_rearm
    req_id = uuid.uuid4().hex
    try:
        inbox: queue.SimpleQueue = queue.SimpleQueue()
        acks = session.declare_subscriber(keys.ack, lambda s: inbox.put(s.payload.to_bytes()))
        pub = session.declare_publisher(
            key, encoding=zenoh.Encoding.APPLICATION_JSON, congestion_control=zenoh.CongestionControl.BLOCK,
            priority=zenoh.Priority.REAL_TIME, express=True, reliability=zenoh.Reliability.RELIABLE,
        )
        deadline = time.monotonic() + args.timeout
        while not pub.matching_status.matching and time.monotonic() < deadline:  # wait for the runtime's subscriber
            time.sleep(0.01)
        if not pub.matching_status.matching:
            from hlrobot.bus.session import runtime_listen_endpoints

            where = args.zenoh_config or ", ".join(list(bus.connect) + runtime_listen_endpoints(bus)) or "no endpoint"
            login = "its own file" if args.zenoh_config else ("none (--anonymous)" if args.anonymous else "operator")
            print(f"hlrobot {args.request}: no runtime subscribes to {key} within {args.timeout:g} s ({where}, login {login}): "
                  "not running, unreachable, or the login was refused (`hlrobot bus init` shows the logins)", file=sys.stderr)
            return 3
        source = f"hlrobot {args.request}@{socket.gethostname()}:{os.getpid()}"
        pub.put(encode(args.request, {"source": source, "reason": args.reason, "t_ns": time.monotonic_ns(), "id": req_id}))
        while (left := deadline - time.monotonic()) > 0:
            try:
                ack = decode(inbox.get(timeout=left))
            except queue.Empty:
                break
            except PayloadError:
                continue
            if ack.get("id") != req_id:
                continue
            ok = bool(ack.get("ok"))
            print(f"hlrobot {args.request}: {'acknowledged' if ok else 'refused'} at cycle {ack.get('cycle')}: {ack.get('detail', '')}")
            return 0 if ok else 1
        acks.undeclare()
        print(f"hlrobot {args.request}: no acknowledgement within {args.timeout:g} s "
              "(the runtime did not answer, or this peer is not authorised to publish on cmd/**)", file=sys.stderr)
        return 3
    finally:
        session.close()
