"""``hlrobot bench loop|plan|controller|codec|sim``: the project's benchmarks, one subcommand each.

Each benchmark is a library function returning a JSON-able dict; this module only parses
arguments, calls it, and prints a table (or ``--json``). To add one: write an entry in
``BENCHMARKS`` -- a help line, a function adding its arguments, and a runner from the parsed
arguments to ``(report, text)``. A plugin adds its own through the ``hlrobot.benchmarks`` entry
points (the FRI codec's ``codec``, the emulator's ``sim``). Every report gets the machine it ran on.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from hlrobot.cli.arg_types import positive_float, positive_int


@dataclass(frozen=True)
class Benchmark:
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], tuple[dict[str, Any], str]]


# ---- plan ---------------------------------------------------------------------------------------
def _plan_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", default="configs/sim.yaml", help="application config (default configs/sim.yaml)")
    p.add_argument("--tasks", default=None, help="comma-separated task names (default: every task of the tasks file)")
    p.add_argument("--scene", default="paper", help="obstacle scene (default paper)")
    p.add_argument("--repeats", type=int, default=3, help="runs per planner and task; the median is reported (default 3)")
    p.add_argument("--baseline-coefficients", type=int, default=10, help="B-spline coefficients per joint of the baseline (default 10)")
    p.add_argument("--always-optimize", action="store_true", help="optimize even where the free motion is clear (the paper's Alg. 1; planner.free_if_clear: false)")
    p.add_argument("--random", type=positive_int, default=None, metavar="N",
                   help="instead of --scene: N random scenes of 1-3 obstacles (spheres, cylinders, boxes) across the free paths of the tasks, "
                        "each planned once by Alg. 1 and the baseline (hlrobot/planning/metrics/random_scenes.py)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random scenes (default 0; the same seed gives the same scenes)")


def _plan_run(args: argparse.Namespace) -> tuple[dict[str, Any], str]:
    from hlrobot.planning.metrics.bench import format_plan_benchmark, run_plan_benchmark

    tasks = [t.strip() for t in args.tasks.split(",") if t.strip()] if args.tasks else None
    if args.random is not None:
        from hlrobot.planning.metrics.bench import format_random_plan_benchmark, run_random_plan_benchmark

        report = run_random_plan_benchmark(args.config, args.random, args.seed, tasks, args.baseline_coefficients)
        return report, format_random_plan_benchmark(report)
    report = run_plan_benchmark(args.config, tasks, args.scene, args.repeats, args.baseline_coefficients, free_if_clear=False if args.always_optimize else None)
    return report, format_plan_benchmark(report)


# ---- controller ---------------------------------------------------------------------------------
def _controller_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", default="configs/sim.yaml", help="application config (default configs/sim.yaml)")
    p.add_argument("--motions", type=int, default=4, help="standard test motions, back and forth (default 4: 8 s of cycles)")
    p.add_argument("--no-paced", action="store_true", help="skip the two passes paced at the robot's cycle (only back-to-back cycles)")


def _controller_run(args: argparse.Namespace) -> tuple[dict[str, Any], str]:
    bench = importlib.import_module("hlrobot.app.bench_controller")
    report = bench.run_controller_benchmark(args.config, args.motions, paced=not args.no_paced)
    return report, json.dumps(report, indent=2)


# ---- loop ---------------------------------------------------------------------------------------
def _loop_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", default="configs/sim.yaml")
    p.add_argument("--duration", type=float, default=60.0, help="robot time per run [s] (default 60)")
    p.add_argument("--repeat", type=int, default=1, help="runs, each a fresh session (default 1)")
    p.add_argument("--load", type=int, default=0, metavar="N", help="start N CPU-bound processes beside the benchmark (default 0)")
    p.add_argument("--floor", action="store_true", help="also run the bare Python exchange (shared rt_floor tool) before and after")
    p.add_argument("--plan", default=None, metavar="TASK",
                   help="after the motions: answer rate and compute holding still, then while the worker plans TASK again and again (as serve plans a goal)")
    p.add_argument("--plan-scene", default="paper", help="obstacle scene for --plan (default paper)")
    p.add_argument("--plan-window", type=positive_float, default=10.0, help="robot time of each --plan window [s] (default 10)")


def _loop_run(args: argparse.Namespace) -> tuple[dict[str, Any], str]:
    bench = importlib.import_module("hlrobot.app.bench_loop")
    report = bench.run_loop_benchmark(args.config, args.duration, repeat=args.repeat, load=args.load, floor=args.floor,
                                      plan=args.plan, plan_scene=args.plan_scene, plan_window_s=args.plan_window)
    lines = [json.dumps(report, indent=2), ""]
    for i, r in enumerate(report["runs"], 1):
        t = r["runtime_timing_us"]
        lines.append(
            f"run {i}: {'completed' if r['completed'] else 'NOT completed'} ({r['motions_completed']}/{r['motions']} motions, "
            f"trip: {r['watchdog_trip_reason']}), answer rate in CMD {r['answer_rate_cmd']}, compute p50/p99 "
            f"{t.get('compute_us_p50', 0):.0f}/{t.get('compute_us_p99', 0):.0f} us, read-to-write p50/p99 "
            f"{t.get('read_to_write_us_p50', 0):.0f}/{t.get('read_to_write_us_p99', 0):.0f} us"
            + (f", worker jobs on the other CPUs/beside the loop {r['worker_placement'].get('others', 0)}/{r['worker_placement'].get('loop', 0)}"
               if r.get("worker_placement") else "")
        )
    lines.append(f"{report['runs_completed']} of {report['repeat']} runs completed; answer rate in CMD min {report['answer_rate_cmd_min']}, "
                 f"mean {report['answer_rate_cmd_mean']}; {report['load_processes']} CPU-bound processes beside")
    for name, j in report.get("worker_jobs", {}).items():
        lines.append(f"worker job {name}: alone {j['standalone_s']:.3f} s, beside the loop at most {j['in_loop_max_s']} s (x{j['slowdown_max']})")
    for i, r in enumerate(report["runs"], 1):
        pl = r.get("planning")
        if pl:
            h, w = pl["holding"], pl["planning"]
            lines.append(f"run {i}: holding still {h['answer_rate']} answered, compute p50/p99 {_us(h['compute_us_p50'])}/{_us(h['compute_us_p99'])} us; "
                         f"planning {pl['task']} ({pl['scene']}) x{pl['plans']}, median {pl['plan_time_median_s']} s: {w['answer_rate']} answered, "
                         f"compute p50/p99 {_us(w['compute_us_p50'])}/{_us(w['compute_us_p99'])} us")
    if "floor" in report:
        lines.append(f"floor (bare Python exchange): before {report['floor']['before']}, after {report['floor']['after']}")
    return report, "\n".join(lines)


BENCHMARKS: dict[str, Benchmark] = {
    "loop": Benchmark("runtime + controller against the emulator at 1 kHz (latency, jitter, link quality)", _loop_args, _loop_run),
    "plan": Benchmark("planning time per task: Eq. 3, Alg. 1 with obstacles, and a free B-spline baseline", _plan_args, _plan_run),
    "controller": Benchmark("the configured controller + safety filter alone on the standard motion (no link)", _controller_args, _controller_run),
}

#: entry-point group of plugins' benchmarks: name -> a :class:`Benchmark` (FRI's codec, the emulator's sim)
BENCHMARKS_GROUP = "hlrobot.benchmarks"


def benchmarks() -> dict[str, Benchmark]:
    """The core's benchmarks, then the installed plugins' (sorted by name)."""
    from importlib.metadata import entry_points

    out = dict(BENCHMARKS)
    for ep in sorted(entry_points(group=BENCHMARKS_GROUP), key=lambda e: e.name):
        if ep.name in out:
            raise RuntimeError(f"benchmark {ep.name!r} of entry point {ep.value!r} clashes with hlrobot's own")
        out[ep.name] = ep.load()
    return out


def _us(v: float | None) -> str:
    return "-" if v is None else f"{v:.0f}"


def register(sub: argparse._SubParsersAction) -> None:
    found = benchmarks()
    p = sub.add_parser("bench", help=f"run a benchmark ({', '.join(found)})")
    s = p.add_subparsers(dest="bench_command", metavar="BENCHMARK", required=True)
    for name, bench in found.items():
        b = s.add_parser(name, help=bench.help)
        bench.add_arguments(b)
        b.add_argument("--json", type=Path, metavar="PATH", help="also write the report (with the machine it ran on) as JSON to PATH")
        b.set_defaults(func=_run, benchmark=name, benchmark_entry=bench)


def _run(args: argparse.Namespace) -> int:
    from hlrobot.app.machine import machine_info

    bench = args.benchmark_entry
    machine = machine_info()
    try:
        report, text = bench.run(args)
    except (KeyError, ValueError, RuntimeError) as exc:
        print(f"hlrobot bench {args.benchmark}: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        return 2
    own = report.get("machine")
    report = {"benchmark": args.benchmark, **report, "machine": {**machine, **own} if isinstance(own, dict) else machine}
    m = report["machine"]
    print(text)
    print(f"machine: {m.get('cpu', m.get('machine'))}, {m.get('cpus')} CPUs, Python {m.get('python')}, load average {m.get('load_average_1min')} ({m.get('host')})")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2, default=float))
        print(f"report written to {args.json}")
    return 0
