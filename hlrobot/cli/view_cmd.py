"""``hlrobot view``: a live 3D view of the robot in the browser (viser), fed from the bus.

Shows the robot (its model's link capsules at the measured joints), the EE reference (green) and
the elbow reference (magenta), the planned EE and elbow paths (light green and light magenta dots,
ten per second: their spacing is the speed), the executed EE path (cyan line) and the obstacles of the plan (by kind: sphere red, cylinder blue, capsule
teal, box purple). It logs in as ``monitor``: it can watch, not command.

Examples:
    hlrobot view --config configs/sim.yaml            # then open http://127.0.0.1:8080/
    hlrobot view --config configs/sim.yaml --host 0.0.0.0 --port 8081   # reachable from other machines
"""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    from hlrobot.bus.tool_args import add_bus_arguments
    from hlrobot.cli.arg_types import non_negative_float, port_number, positive_float

    p = sub.add_parser(
        "view", help="live 3D view in the browser: robot, references, executed path, obstacles (from the bus)",
        description="Serve a 3D scene (viser) of the runtime on the bus: the robot from its model at the measured joints, "
        "the EE and elbow references, the planned and the executed paths and the obstacles of the current plan. "
        "The robot model comes from --config's robot section (mount and tool included; default configs/sim.yaml).",
    )
    p.add_argument("--host", default="127.0.0.1", help="address the web page is served on (default 127.0.0.1: this machine only; 0.0.0.0: every interface)")
    p.add_argument("--port", type=port_number, default=8080, help="web port (default 8080; the next free one if taken; 0: any free port)")
    p.add_argument("--rate", type=positive_float, default=30.0, help="redraws per second (default 30, at most 120)")
    p.add_argument("--duration", type=non_negative_float, default=0.0, help="stop after this many seconds (0: until Ctrl-C)")
    add_bus_arguments(p)
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from hlrobot.bus.tool_args import bus_settings, open_tool_session, silence_hint
    from hlrobot.view.live_view import ViewOptions, serve_view

    try:
        opts = ViewOptions(host=args.host, port=args.port, rate_hz=args.rate, duration_s=args.duration)
    except ValueError as exc:
        print(f"hlrobot view: {exc}", file=sys.stderr)
        return 2
    from pathlib import Path

    from hlrobot.config.app import load_app_config

    if args.config is None:  # like `hlrobot run`: the robot (model, mount, tool) of configs/sim.yaml
        args.config = Path("configs/sim.yaml")
        if not args.config.is_file():
            print("hlrobot view: --config is needed: an app config whose robot section (model, mount, tool) is the runtime's, "
                  "e.g. configs/sim.yaml (not found in this directory)", file=sys.stderr)
            return 2
    robot = load_app_config(args.config).robot
    bus_settings(args)  # a bad config or endpoint is reported before the model is built
    model = robot.build_model()
    session, bus, keys = open_tool_session(args)
    try:
        hint = silence_hint("view", args, bus, keys.key("**"))
        out = serve_view(session, keys, model, opts, say=lambda line: print(line, flush=True), silence_hint=hint)
    except OSError as exc:  # the web port could not be bound (an address not on this machine)
        print(f"hlrobot view: cannot serve on {args.host}:{args.port}: {exc}", file=sys.stderr)
        return 1
    finally:
        session.close()
    rejected = sum(out["rejected"].values())
    print(f"hlrobot view: {sum(out['received'].values())} samples drawn, {rejected} dropped" + (f" (last: {out['last_error']})" if rejected else ""))
    return 0
