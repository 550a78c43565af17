"""`hlrobot demo`: the paper's T.1 with its two obstacles, planned, mapped and executed end to end.

1. plan T.1 around the paper's cylinder and box for the human arm (Alg. 1);
2. retarget it onto the LWR 4+ in the config's mount (anthropomorphic in configs/sim.yaml) and
   place the obstacles, scaled like the motion, into the emulator's scene;
3. start the MuJoCo KRC emulator in a subprocess, bring the runtime into command mode over FRI,
   approach the start (IK + joint impedance) and execute the motion with Eq. 9. Timing ``auto``
   (the default) runs the emulator in realtime, as the robot runs, when a 3 s link check
   (:mod:`hlrobot.app.link_check`) shows this host answering >= 0.999 of the measurements,
   and in lockstep otherwise (load-proof; the check's numbers are reported);
4. report the metrics, compare them with the demo's targets, and write the figures.
The demo succeeds (exit code 0) only when every target is met.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hlrobot.app.robot_clearance import robot_clearance_m
from hlrobot.app.execute import ExecutionError
from hlrobot.app.assembly import isolated_config, plugin_of, simulated_clock
from hlrobot.app.link_check import DEFAULT_MIN_ANSWER_RATE, DEFAULT_WINDOW_S, check_link
from hlrobot.app.session import no_simulator_error, robot_session, with_simulator_timing
from hlrobot.app.task_references import plan_task_references
from hlrobot.config import load_app_config
from hlrobot.runtime.loop import MotionStatus
from hlrobot.safety.watchdog import TripReason

#: what the demo must achieve (ours, stricter than the paper's reported < 5e-2 m and < 1e-1 rad
#: mean errors). Smoothness: the executed EE speed keeps the planned profile (as many peaks as
#: the reference: the mapping adds none); whether the plan itself is bell-shaped is reported.
TARGETS = {
    "ee_position_error_mean_m": 5e-3,
    "ee_orientation_error_mean_rad": 0.02,
}


@dataclass
class DemoOptions:
    config: Path = Path("configs/sim.yaml")
    task: str = "T1"
    #: the experiment's obstacle scene: the paper's two obstacles placed as its Fig. 5 suggests
    scene: str = "fig5"
    out_dir: Path = Path("out/demo")
    #: "auto", "realtime", "lockstep", or None: the config's own
    timing: str | None = "auto"
    plots: bool = True
    settle_s: float = 0.5


def _present(v: Any) -> bool:
    return v is not None and not (isinstance(v, float) and not np.isfinite(v))


def _target_rows(result: dict) -> list[dict]:
    """The demo's targets. A value that is missing where the target applies fails ("no data");
    the clearance and contact targets apply only to a scene with obstacles (``n/a`` otherwise)."""
    m, plan, sim = result["metrics"], result["plan"], result.get("simulator") or {}
    margin = plan.get("clearance_margin_m", 0.0)
    contacts = (sim.get("contacts") or {}).get("cycles_in_contact")
    scene = bool(result.get("n_obstacles"))
    hand, robot = plan.get("min_clearance_m"), result.get("robot_clearance_m")
    rows = [
        ("plan status", plan["status"], "ok", plan["status"] == "ok"),
        ("planned hand clearance [m]", hand, f">= {margin}", (_present(hand) and hand >= margin) if scene else None),
        ("motion", result["motion_status"], "completed", result["motion_status"] == "completed"),
        ("EE position error mean [m]", m["ee_position_error_mean_m"], f"< {TARGETS['ee_position_error_mean_m']}", m["ee_position_error_mean_m"] < TARGETS["ee_position_error_mean_m"]),
        ("EE orientation error mean [rad]", m["ee_orientation_error_mean_rad"], f"< {TARGETS['ee_orientation_error_mean_rad']}", m["ee_orientation_error_mean_rad"] < TARGETS["ee_orientation_error_mean_rad"]),
        ("EE speed peaks (executed, reference)", f"{m['ee_speed_peaks']}, {m['ee_reference_speed_peaks']}", "equal", m["ee_speed_peaks"] == m["ee_reference_speed_peaks"]),
        ("robot clearance to the scene [m]", robot, "> 0", (_present(robot) and robot > 0.0) if scene else None),
        ("robot contacts with the scene [cycles]", contacts, "0", (contacts == 0) if scene else None),
        ("watchdog trips", result["watchdog_trips"], "0", result["watchdog_trips"] == 0),
    ]
    out = []
    for name, value, required, ok in rows:
        applies = ok is not None
        out.append({"target": name, "value": value, "required": required if applies else "n/a: no obstacles",
                    "met": bool(ok) if applies else True, "applies": applies,
                    "missing": applies and not _present(value)})
    return out


#: watchdog trips that say the host did not keep the robot's pace (not the controller, not the plan)
HOST_TIMING_TRIPS = frozenset({
    TripReason.MISSED_CYCLES, TripReason.STALE_STATE, TripReason.LATE_CYCLES, TripReason.LOW_QUALITY,
    TripReason.LEFT_COMMAND_MODE, TripReason.COMPUTE_OVERRUN,
})


def _lockstep(cfg: Any, refs: Any) -> Any:
    """``cfg`` with the emulator in lockstep, on fresh free ports, with the demo's scene."""
    return isolated_config(with_simulator_timing(cfg, "lockstep"), scene=list(refs.obstacles_world))


def run_demo(opts: DemoOptions, say: Callable[[str], None] = print, progress=None) -> dict[str, Any]:
    """Run the demo; returns the JSON-able result (``result["ok"]``: every target met)."""
    from hlrobot.app.progress import Progress

    if opts.timing not in (None, "auto", "realtime", "lockstep"):
        raise ValueError(f"demo timing {opts.timing!r} not allowed; allowed: auto, realtime, lockstep")
    cfg = load_app_config(opts.config)
    base_clock = simulated_clock(cfg)
    # auto: only a simulator that keeps its own pace over the robot's link can miss it; an
    # in-process one (the Panda) steps with the loop, and lockstep is the same motion
    auto = opts.timing == "auto" and base_clock is not None and base_clock.paced_link
    mode = ("realtime" if auto else "lockstep") if opts.timing == "auto" else opts.timing
    cfg = with_simulator_timing(cfg, mode)
    clock = simulated_clock(cfg)
    if clock is None:  # checked before anything is written or planned
        raise no_simulator_error(cfg)
    cfg.tasks.task(opts.task)  # KeyError naming the valid tasks, before the output folder exists
    cfg.tasks.scene(opts.scene)
    opts.out_dir.mkdir(parents=True, exist_ok=True)
    say(f"hlrobot demo: task {opts.task}, obstacles '{opts.scene}', mount {cfg.robot.mount.preset}, "
        f"simulator {'auto (realtime if this host holds 1 kHz, else lockstep)' if auto else clock.timing}; output in {opts.out_dir}")

    with Progress(f"[1/4] planning {opts.task} (Alg. 1)") as p:
        refs = plan_task_references(cfg, opts.task, opts.scene, allow_infeasible=True)
        plan = refs.summary["plan"]
        clear = "none (no obstacles)" if plan["min_clearance_m"] is None else f"{plan['min_clearance_m']:.4f} m"
        p.done(f"{plan['status']}, {plan['components_enrolled']} fPCs, clearance {clear}, {plan['solve_time_s']:.2f} s")
    plan["clearance_margin_m"] = cfg.planner.clearance_margin_m

    # the emulator's scene: the obstacles placed and scaled like the motion
    # on free UDP ports: the embedded emulator is found by its port number, not the default (a
    # running hlrobot or robot link may hold 49937/49938)
    cfg = isolated_config(cfg, scene=list(refs.obstacles_world))

    link_check = None
    timing_mode = "realtime" if auto else clock.timing
    realtime_attempts: list[dict[str, Any]] = []
    while True:
        with Progress("[2/4] starting the simulator and the runtime") as p:
            session_cm = robot_session(cfg, with_sim=True, bus=cfg.bus.enabled, events_prefix="hlrobot demo")
            s = session_cm.__enter__()
            note = ""
            if auto and link_check is None:
                try:
                    link_check = check_link(s, DEFAULT_WINDOW_S, DEFAULT_MIN_ANSWER_RATE)
                except BaseException as exc:
                    session_cm.__exit__(type(exc), exc, exc.__traceback__)
                    raise
                if not link_check.ok:
                    # this host does not keep the robot's pace now: the same exchange in simulated time
                    session_cm.__exit__(None, None, None)
                    timing_mode, cfg = "lockstep", _lockstep(cfg, refs)
                    session_cm = robot_session(cfg, with_sim=True, bus=cfg.bus.enabled, events_prefix="hlrobot demo")
                    s = session_cm.__enter__()
                note = f"; link check {link_check.reason} -> {timing_mode}"
            p.done(plugin_of(cfg).describe(cfg.driver.settings) + note)
        try:
            traj = refs.trajectory
            loop = s.loop
            res, failure = None, ""
            with Progress(f"[3/4] executing ({traj.duration_s:.1f} s motion, approach first, {timing_mode})") as p:
                try:
                    res = s.execute(traj, settle_s=opts.settle_s, name=opts.task, obstacles=refs.obstacles_world, plan_summary=plan)
                except ExecutionError as exc:  # the approach did not complete
                    if not (auto and timing_mode == "realtime" and loop.watchdog.trip_reason in HOST_TIMING_TRIPS):
                        raise
                    failure = str(exc)
                    p.done(f"stopped: {failure}")
                else:
                    p.done(res.motion.status.value + (f": {res.motion.reason}" if res.motion.reason else ""))
                    failure = res.motion.reason if res.motion.status is not MotionStatus.COMPLETED else ""
            timing = loop.timing.summary()
            link = s.runtime.driver.link_stats()
            trips = loop.watchdog.trips
            trip = loop.watchdog.trip_reason
        finally:
            session_cm.__exit__(None, None, None)
        if auto and timing_mode == "realtime" and failure and trip in HOST_TIMING_TRIPS:
            # the host lost the robot's pace mid-run (the arm held safely): say so, then show the
            # motion in lockstep, where the host's timing cannot decide the outcome
            realtime_attempts.append({"failure": failure, "watchdog_trip": trip.value, "krc": link.get("krc"), "seq_gaps": link.get("seq_gaps")})
            say(f"hlrobot demo: the realtime run stopped on this host's timing ({failure}); running it again in lockstep")
            timing_mode, cfg = "lockstep", _lockstep(cfg, refs)
            continue
        assert res is not None
        break
    metrics = res.motion.metrics()
    rec = res.motion.recorder.arrays()
    robot_clear = robot_clearance_m(s.runtime.model, rec["q_rad"][::10], refs.obstacles_world)
    result: dict[str, Any] = {
        "task": opts.task, "scene": opts.scene, "mount": cfg.robot.mount.preset,
        "plan": plan, "retarget_scale": refs.retargeter.map.scale,
        "motion_status": res.motion.status.value, "motion_reason": res.motion.reason, "motion_digest": res.motion.recorder.digest(),
        "metrics": metrics.to_dict(), "robot_clearance_m": robot_clear, "n_obstacles": len(refs.obstacles_world),
        "timing_us": timing, "watchdog_trips": trips,
        "simulator_timing": timing_mode, "link_check": link_check.to_dict() if link_check is not None else None,
        "realtime_attempts": realtime_attempts,
        "link": {"krc": link.get("krc"), "seq_gaps": link.get("seq_gaps"), "rejects_total": link.get("rejects_total")},
        "simulator": s.sim_summary, "figures": {},
    }
    result["targets"] = _target_rows(result)
    result["ok"] = all(r["met"] for r in result["targets"])

    if opts.plots:
        with Progress("[4/4] writing figures") as p:
            result["figures"] = write_figures(opts, refs, rec)
            p.done(", ".join(str(v) for v in result["figures"].values()))
    (opts.out_dir / "demo.json").write_text(json.dumps(result, indent=2, default=_json_default))
    return result


def write_figures(opts: DemoOptions, refs, rec: dict) -> dict[str, str]:
    from hlrobot.app.figures import render_hand_path_png
    from hlrobot.bus.tracking import TrackingSeries
    from hlrobot.app.tracking_figure import render_tracking_png
    from hlrobot.planning.metrics.plan_report import hand_path

    out = {}
    tracking = opts.out_dir / f"{opts.task}_tracking.png"
    render_tracking_png(TrackingSeries.from_motion(rec), tracking, f"{opts.task} with obstacles '{opts.scene}': EE reference vs real")
    out["tracking"] = str(tracking)
    t, p_hand = hand_path(refs.plan.trajectory, refs.retargeter.human)
    hand = opts.out_dir / f"{opts.task}_hand_path.png"
    scene = _planning_scene(opts)
    render_hand_path_png(t, p_hand, scene, hand, title=f"{opts.task}: planned human hand path (planning frame)")
    out["hand_path"] = str(hand)
    return out


def _planning_scene(opts: DemoOptions):
    cfg = load_app_config(opts.config)
    return cfg.tasks.scene(opts.scene)


def _json_default(o: Any) -> Any:
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def format_targets(result: dict) -> str:
    rows = result["targets"]
    w = max(len(r["target"]) for r in rows)
    lines = []
    for r in rows:
        v = r["value"]
        vs = "no data" if r.get("missing") else (f"{v:.4g}" if isinstance(v, float) else str(v))
        mark = "n/a " if not r.get("applies", True) else ("ok  " if r["met"] else "MISS")
        lines.append(f"  {mark} {r['target']:<{w}}  {vs:>12}  (target {r['required']})")
    return "\n".join(lines)
