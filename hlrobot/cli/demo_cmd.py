"""``hlrobot demo``: what `make demo` runs (see :mod:`hlrobot.app.demo`)."""

from __future__ import annotations

import argparse
import sys
import json
from pathlib import Path

from hlrobot.cli.robot_choice import add_robot_arguments, config_path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help="plan the paper's T.1 with its two obstacles, map it onto the robot, run it in simulation, report",
        description="Plans the task with the paper's obstacles, retargets it onto the robot, executes it with the Eq. 9 "
        "controller in simulation, prints the metrics against the demo's targets and writes figures. LWR 4+ (default, "
        "configs/sim.yaml): the MuJoCo KRC emulator in a subprocess, command mode over FRI; --robot panda "
        "(configs/sim_panda.yaml): the Franka Emika Panda simulated in process, torque commands. Exit code 0 only when "
        "every target is met.",
    )
    add_robot_arguments(p)
    p.add_argument("--task", default="T1", help="task of the config's tasks file (default T1)")
    p.add_argument("--obstacles", default="fig5", help="obstacle scene of the tasks file (default: fig5, the paper's two obstacles placed as its Fig. 5 suggests, as the experiment runs them; paper: hlrobot's first placement)")
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder for demo.json and figures (default out/demo)")
    p.add_argument(
        "--timing", choices=["auto", "lockstep", "realtime"], default="auto",
        help="emulator timing (default auto: realtime when a 3 s link check in command mode shows this host answering "
        ">= 0.999 of the measurements, else lockstep, and the demo says which and why; a realtime run that loses the pace "
        "mid-run is run again in lockstep; the in-process Panda runs lockstep; realtime: the emulator keeps a "
        "wall-clock 1 kHz like the KRC, which needs a host that holds it, see `hlrobot bench loop`; lockstep: the same "
        "FRI exchange in simulated time, each cycle waits for the runtime's answer, so the result -- its motion digest "
        "included -- does not depend on this host's load)",
    )
    p.add_argument("--quick", action="store_true", help="shorter run for tests: no settle time, no figures")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--json", type=Path, help="also write the result JSON here")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from hlrobot.app.demo import DemoOptions, format_targets, run_demo
    from hlrobot.runtime.report import format_metrics
    from hlrobot.runtime.run_metrics import RunMetrics

    opts = DemoOptions(
        config=config_path(args), task=args.task, scene=args.obstacles, out_dir=args.out,
        timing=args.timing,
        plots=not (args.no_plots or args.quick), settle_s=0.0 if args.quick else 0.5,
    )
    try:
        result = run_demo(opts)
    except KeyError as exc:  # an unknown task or scene, named with the valid ones
        print(f"hlrobot demo: {exc.args[0]}", file=sys.stderr)
        return 2
    print("\nmetrics of the executed motion:")
    print(format_metrics(RunMetrics(**result["metrics"])))
    krc = result["link"].get("krc") or {}
    print(f"  {'simulator timing':<32}  {result.get('simulator_timing')}"
          + (f" (link check: {result['link_check']['reason']})" if result.get("link_check") else ""))
    print(f"  {'link (KRC report at the end)':<32}  quality {krc.get('quality')}, answer rate {krc.get('answer_rate')}")
    print(f"  {'planning time':<32}  {result['plan']['solve_time_s']:.2f} s ({result['plan']['components_enrolled']} fPCs)")
    clearance = result["robot_clearance_m"]
    print(f"  {'robot clearance to the scene':<32}  {'-' if clearance is None else f'{clearance:.3f} m'}")
    print("\ntargets:")
    print(format_targets(result))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text((args.out / "demo.json").read_text())
    print(f"\n{'demo met all targets' if result['ok'] else 'demo MISSED targets'}; results in {args.out}/demo.json")
    return 0 if result["ok"] else 1
