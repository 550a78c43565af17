"""`hlrobot experiment`: the sweep of Sec. IV — tasks x mounts x obstacle scenes on the emulator.

Each task is planned once per scene for the human arm (the plan does not depend on the robot),
then retargeted onto the robot in each mount and executed against its simulator in lockstep
timing (deterministic, as fast as the two processes allow). Each cell runs in a session of its
own, on a fresh simulated arm that starts at the cell's start posture (the IK branch that
follows the whole mapped path, solved in a worker one cell ahead) with that scene's obstacles,
placed and scaled like the motion: no approach from the previous cell, and a cell's result
(its ``motion_digest``) is the same whichever cells run with it.

Per cell: plan status and fPCs enrolled, the human arm's planned clearance, the robot's own
clearance along the executed motion, EE position / orientation error (mean, max), elbow error,
speed peaks (executed and reference), dimensionless jerk, and whether the paper's reported
figures hold: mean EE position error < 5e-2 m, mean orientation error < 1e-1 rad,
bell-shaped (single-peak) speed. Status: ``completed``, ``aborted`` (a safety hold or the
watchdog ended it), ``infeasible`` (IK along the mapped path cannot follow it inside the joint
limits from any start branch tried: refused before the arm moves), ``not executable`` (the
start pose is out of reach), ``plan failed``.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hlrobot.app.execute import ExecutionError, InfeasiblePathError, check_path_feasible, path_waypoints_of
from hlrobot.app.robot_clearance import robot_clearance_m
from hlrobot.app.assembly import isolated_config, plugin_of
from hlrobot.app.session import robot_session, with_simulator_timing
from hlrobot.app.task_references import PlanningFailed, plan_task_references
from hlrobot.config import load_app_config
from hlrobot.config.robot import MountConfig
from hlrobot.planning.task_setup import load_planning_inputs
from hlrobot.runtime.worker import Worker

#: the figures the paper reports for its experiment (Sec. IV)
PAPER = {"ee_position_error_mean_m": 5e-2, "ee_orientation_error_mean_rad": 1e-1, "speed_peaks": 1}
#: EE poses along a cell's path its start posture must follow (as :func:`hlrobot.app.execute.execute`)
PATH_WAYPOINTS = 12


@dataclass
class ExperimentOptions:
    config: Path = Path("configs/sim.yaml")
    tasks: tuple[str, ...] = ("T1", "T2", "T3", "T4")
    mounts: tuple[str, ...] = ("anthropomorphic", "industrial")
    #: free, and the Fig. 5-like placement of the paper's two obstacles (configs/tasks/paper.yaml
    #: says why not hlrobot's first placement, ``paper``: its two corrections give T.1 two peaks)
    scenes: tuple[str, ...] = ("none", "fig5")
    timing: str = "lockstep"
    settle_s: float = 0.3
    #: write the paper's figures here (Fig. 4 for T1 with obstacles and T4 free, Fig. 5-like
    #: strips for T1 and T4 free and with obstacles), each from the first mount that completes it
    figures_dir: Path | None = None


#: (task, free or obstacles) -> which figures of the paper it gets (every obstacle scene of the sweep gets its own)
FIGURE_CASES = {("T1", "obstacles"): ("fig4", "fig5"), ("T4", "free"): ("fig4", "fig5"), ("T1", "free"): ("fig5",), ("T4", "obstacles"): ("fig5",)}


def figure_case(task: str, scene: str) -> tuple[str, ...]:
    """The paper's figures a cell gets (none for most)."""
    return FIGURE_CASES.get((task, "free" if scene == "none" else "obstacles"), ())
SNAPSHOTS = 6


@dataclass
class Cell:
    task: str
    mount: str
    scene: str
    status: str = "not run"
    detail: str = ""
    plan: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    motion_digest: str = ""  # sha256 of the recorded motion (equal across lockstep runs)
    robot_clearance_m: float | None = None
    paper_figures_met: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _paper_check(m: dict) -> dict:
    return {
        "ee_position_error_mean": m["ee_position_error_mean_m"] < PAPER["ee_position_error_mean_m"],
        "ee_orientation_error_mean": m["ee_orientation_error_mean_rad"] < PAPER["ee_orientation_error_mean_rad"],
        "bell_shaped_speed": m["ee_speed_peaks"] == PAPER["speed_peaks"],
    }


@dataclass
class _Group:
    """One (mount, scene) pair: its config, the robot model, the planned references, the scene."""

    mount: str
    scene: str
    cfg: Any
    robot: Any
    refs: dict
    world: list
    cells: list


def _plan_groups(opts: ExperimentOptions, base: Any, inputs: Any, cells: list) -> list[_Group]:
    groups = []
    for mount in opts.mounts:
        cfg = dataclasses.replace(base, robot=dataclasses.replace(base.robot, mount=MountConfig(preset=mount, **MountConfig.PRESETS[mount])))
        robot = cfg.robot.build_model()
        for scene in opts.scenes:
            group = [c for c in cells if c.mount == mount and c.scene == scene]
            refs = {}
            for c in group:
                try:
                    refs[c.task] = plan_task_references(cfg, c.task, scene, inputs=inputs, robot_model=robot, allow_infeasible=True)
                    c.plan = refs[c.task].summary["plan"]
                except PlanningFailed as exc:
                    c.status, c.detail = "plan failed", str(exc)
            world = list(next(iter(refs.values())).obstacles_world) if refs else []
            groups.append(_Group(mount, scene, cfg, robot, refs, world, group))
    return groups


def _start_posture_job(worker: Worker, g: _Group, cell: Cell) -> Any:
    """Submit the IK of a cell's start posture (the branch that follows its whole path, seeded
    with where the simulated arm starts and the mount's ready posture): the job
    :func:`hlrobot.app.execute.execute` runs before an approach, here for a fresh arm."""
    cfg = g.cfg
    ready = cfg.robot.description().mount_defaults(cfg.robot.mount.preset).ready_posture_rad
    q0 = plugin_of(cfg).initial_posture_rad(cfg.driver.settings)
    q0 = ready if q0 is None else q0
    if q0 is None:
        raise ValueError(f"experiment: the driver kind {cfg.driver.kind!r} names no initial posture and mount {g.mount!r} no ready posture")
    Ts, elbows, elbow0 = path_waypoints_of(g.refs[cell.task].trajectory, PATH_WAYPOINTS)
    return worker.submit(
        "hlrobot.app.jobs:start_posture", cfg.robot, Ts, np.asarray(q0, float), p_world_elbow=elbows, elbow0=elbow0,
        ee_frame=cfg.robot.ee_frame, extra_seeds=[] if ready is None else [np.asarray(ready, float)], choose_branch=True,
    )


def run_experiment(opts: ExperimentOptions, progress: Callable[[int, int, Cell], None] | None = None) -> dict[str, Any]:
    base = with_simulator_timing(load_app_config(opts.config), opts.timing)
    inputs = load_planning_inputs(base)
    cells = [Cell(t, m, s) for m in opts.mounts for s in opts.scenes for t in opts.tasks]
    total = len(cells)
    figures: dict[tuple[str, str], dict[str, str]] = {}
    if opts.figures_dir is not None:
        Path(opts.figures_dir).mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    groups = _plan_groups(opts, base, inputs, cells)
    done = sum(1 for c in cells if c.status == "plan failed")
    runnable = [(g, c) for g in groups for c in g.cells if c.task in g.refs]
    # each cell runs on a fresh simulated arm that starts at the cell's start posture: no approach
    # from the previous cell (they were 2/3 of the sweep's robot time), and a cell's result does
    # not depend on which cells ran before it. The start postures are solved one cell ahead, in a
    # worker beside the running cell
    with Worker.start() as ik_worker:
        job = _start_posture_job(ik_worker, *runnable[0]) if runnable else None
        for i, (g, c) in enumerate(runnable):
            ik, path = job.result()
            job = _start_posture_job(ik_worker, *runnable[i + 1]) if i + 1 < len(runnable) else None
            tc = time.monotonic()
            ref = g.refs[c.task]
            try:
                if not ik.success:
                    raise ExecutionError(f"{c.task}: the start pose of the trajectory is not reachable: {ik.message}")
                check_path_feasible(c.task, path, g.robot, PATH_WAYPOINTS)
                cfg_c = isolated_config(g.cfg, scene=g.world, q_initial_rad=ik.q_rad)
                # on the bus like every command that moves the robot (e-stop, re-arm, state lines)
                with robot_session(cfg_c, with_sim=True, bus=cfg_c.bus.enabled, events_prefix="hlrobot experiment") as s:
                    res = s.execute(ref.trajectory, settle_s=opts.settle_s, name=c.task, obstacles=g.world, plan_summary=ref.summary,
                                    choose_branch=False)
                    c.status = res.motion.status.value
                    c.detail = res.motion.reason
                    c.motion_digest = res.motion.recorder.digest()
                    try:
                        c.metrics = res.motion.metrics().to_dict()
                    except ValueError as exc:  # aborted within its first cycles: nothing to measure
                        c.detail += f" (no metrics: {exc})"
                    if res.motion.recorder.n:
                        c.robot_clearance_m = robot_clearance_m(g.robot, res.motion.recorder.arrays()["q_rad"][::10], g.world)
                    if opts.figures_dir is not None and c.status == "completed" and figure_case(c.task, g.scene) and (c.task, g.scene) not in figures:
                        figures[(c.task, g.scene)] = _paper_figures(opts.figures_dir, c, res.motion.recorder.arrays(), ref, g.robot, g.scene, inputs)
                    # the paper's figures are about whole motions: judged on completed ones only
                    c.paper_figures_met = _paper_check(c.metrics) if c.status == "completed" else {}
            except InfeasiblePathError as exc:  # refused before moving
                c.status, c.detail = "infeasible", str(exc)
            except ExecutionError as exc:
                c.status, c.detail = "not executable", str(exc)
            c.wall_s = time.monotonic() - tc
            done += 1
            if progress:
                progress(done, total, c)
    rows = [c.to_dict() for c in cells]
    executed = [c for c in cells if c.metrics]
    return {
        "cells": rows,
        "wall_s": round(time.monotonic() - t0, 1),
        "timing": opts.timing,
        "summary": {
            "cells": total,
            "completed": sum(c.status == "completed" for c in cells),
            "paper_figures_met": sum(all(c.paper_figures_met.values()) for c in executed if c.paper_figures_met),
            "mean_ee_position_error_m": float(np.mean([c.metrics["ee_position_error_mean_m"] for c in executed])) if executed else None,
            "mean_ee_orientation_error_rad": float(np.mean([c.metrics["ee_orientation_error_mean_rad"] for c in executed])) if executed else None,
        },
        "paper": PAPER,
        "figures": {f"{t}/{s}": f for (t, s), f in figures.items()},
    }


def _paper_figures(folder: Path, c: Cell, rec: dict, refs: Any, robot: Any, scene: str, inputs: Any) -> dict[str, str]:
    """Fig. 4 and/or the Fig. 5-like strip of one completed cell; returns {figure: path}."""
    from hlrobot.app.paper_figures import render_fig4_png
    from hlrobot.app.snapshot_strip import render_snapshot_strip

    out: dict[str, str] = {}
    label = f"{c.task} {c.mount} mount, obstacles '{scene}'"
    if "fig4" in figure_case(c.task, scene):
        out["fig4"] = str(render_fig4_png(rec, Path(folder) / f"fig4_{c.task}_{scene}.png", f"Fig. 4, {label}"))
    if "fig5" in figure_case(c.task, scene):
        duration = float(refs.plan.trajectory.duration_s)
        times = np.linspace(0.0, duration, SNAPSHOTS)
        t_rec = rec["t_s"] - rec["t_s"][0]
        idx = np.minimum(np.searchsorted(t_rec, times), len(t_rec) - 1)
        out["fig5"] = str(render_snapshot_strip(
            robot, rec["q_rad"][idx], refs.retargeter.human, refs.plan.trajectory.q(times), Path(folder) / f"fig5_{c.task}_{scene}.png",
            title=f"Fig. 5, {label}", obstacles_world=refs.obstacles_world, obstacles_human=inputs.scene(scene),
            labels=[f"t = {t:.1f} s" for t in times],
        ))
    return out


def format_table(report: dict) -> str:
    head = f"{'task':4} {'mount':15} {'obst.':5} {'status':14} {'fPCs':>4} {'clr.h':>6} {'clr.r':>6} {'e_pos':>7} {'e_max':>7} {'e_rot':>6} {'elbow':>6} {'peaks':>5} {'DJ':>7} {'paper':>5}"
    units = f"{'':4} {'':15} {'':5} {'':14} {'':>4} {'[m]':>6} {'[m]':>6} {'[mm]':>7} {'[mm]':>7} {'[rad]':>6} {'[mm]':>6} {'ex/rf':>5} {'ex':>7} {'':>5}"
    lines = [head, units]
    for c in report["cells"]:
        m, p = c["metrics"], c["plan"]
        f = lambda v, s=1.0, d=1: "-" if v is None else f"{v * s:.{d}f}"  # noqa: E731
        lines.append(
            f"{c['task']:4} {c['mount']:15} {c['scene']:5} {c['status'][:14]:14} {p.get('components_enrolled', '-') if p else '-':>4} "
            f"{f(p.get('min_clearance_m') if p else None, 1, 3):>6} {f(c['robot_clearance_m'], 1, 3):>6} "
            f"{f(m.get('ee_position_error_mean_m'), 1e3):>7} {f(m.get('ee_position_error_max_m'), 1e3):>7} {f(m.get('ee_orientation_error_mean_rad'), 1, 3):>6} "
            f"{f(m.get('elbow_error_mean_m'), 1e3, 0):>6} {(str(m['ee_speed_peaks']) + '/' + str(m['ee_reference_speed_peaks'])) if m else '-':>5} "
            f"{f(m.get('ee_dimensionless_jerk'), 1, 0):>7} {('yes' if c['paper_figures_met'] and all(c['paper_figures_met'].values()) else 'no') if c['paper_figures_met'] else '-':>5}"
        )
    s = report["summary"]
    lines.append(
        f"\n{s['completed']}/{s['cells']} cells completed; paper's figures met in {s['paper_figures_met']} "
        f"(paper: mean EE position error < {PAPER['ee_position_error_mean_m']} m, orientation < {PAPER['ee_orientation_error_mean_rad']} rad, bell-shaped speed); "
        f"{report['wall_s']} s"
    )
    return "\n".join(lines)


#: the README's experiment table lies between these lines; ``hlrobot experiment --readme`` rewrites it
README_BEGIN = "<!-- experiment table: written by `hlrobot experiment --readme README.md` -->"
README_END = "<!-- end of experiment table -->"


def _status_text(c: dict) -> str:
    if c["status"] in ("infeasible", "not executable", "plan failed"):
        return f"{c['status']} (refused before moving)" if c["status"] != "plan failed" else c["status"]
    if c["status"] == "aborted":
        return f"aborted: {c['detail'].split(' (')[0]}" if c["detail"] else "aborted"
    return c["status"]


def markdown_table(report: dict) -> str:
    """The cells as the README's Markdown table, with the summary line and the sweep's wall time."""
    rows = [
        "| task | mount | obstacles | status | fPCs | hand clearance [m] | robot clearance [m] | EE error mean / max [mm] | orientation error mean [rad] "
        "| elbow error mean [mm] | speed peaks (executed/ref) | paper's figures met |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in report["cells"]:
        m, p = c["metrics"], c["plan"]
        f = lambda v, s=1.0, d=1: "-" if v is None else f"{v * s:.{d}f}"  # noqa: E731
        err = f"{f(m.get('ee_position_error_mean_m'), 1e3)} / {f(m.get('ee_position_error_max_m'), 1e3)}" if m else "-"
        peaks = f"{m['ee_speed_peaks']}/{m['ee_reference_speed_peaks']}" if m else "-"
        met = ("yes" if all(c["paper_figures_met"].values()) else "no") if c["paper_figures_met"] else "-"
        rows.append(
            f"| {c['task']} | {c['mount']} | {c['scene']} | {_status_text(c)} | {p.get('components_enrolled', '-') if p else '-'} "
            f"| {f(p.get('min_clearance_m') if p else None, 1, 3)} | {f(c['robot_clearance_m'], 1, 3)} | {err} "
            f"| {f(m.get('ee_orientation_error_mean_rad'), 1, 3)} | {f(m.get('elbow_error_mean_m'), 1e3, 0)} | {peaks} | {met} |"
        )
    s = report["summary"]
    rows.append("")
    rows.append(f"{s['completed']}/{s['cells']} cells completed, the paper's figures met in {s['paper_figures_met']}; "
                f"the sweep took {report['wall_s']:.0f} s (lockstep emulator, this machine).")
    return "\n".join(rows)


def replace_readme_table(text: str, table: str) -> str:
    """``text`` with the part between README_BEGIN and README_END replaced by ``table``."""
    try:
        head, rest = text.split(README_BEGIN, 1)
        _old, tail = rest.split(README_END, 1)
    except ValueError:
        raise ValueError(f"the README has no experiment table between the lines {README_BEGIN!r} and {README_END!r}") from None
    return f"{head}{README_BEGIN}\n{table}\n{README_END}{tail}"
