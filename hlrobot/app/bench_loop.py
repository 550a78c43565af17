"""`hlrobot bench loop`: the runtime against the emulator in realtime mode at 1 kHz.

For ``duration_s`` of robot time the full Eq. 9 controller tracks the standard test motion
back and forth (2 s each way). A host that cannot hold the cycle well enough for the KRC to
grant command mode gets a report too (``reached_cmd`` false, what the link did meanwhile).
Reported: the KRC's answer rate and the quality it rated the link, the runtime's controller compute time and read-to-write latency (p50 / p99 / max), the
measurement period seen by the runtime, watchdog trips, and the machine.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any, Callable

from hlrobot.app.machine import machine_info
from hlrobot.app.session import Session, robot_session, with_simulator_timing
from hlrobot.config import load_app_config
from hlrobot.driver.errors import ActivationError
from hlrobot.runtime.loop import MotionStatus


def run_loop_benchmark(
    config: Path | str = "configs/sim.yaml", duration_s: float = 60.0, progress: Callable[[float], None] | None = None
) -> dict[str, Any]:
    cfg = with_simulator_timing(load_app_config(config), "realtime")
    fri = dataclasses.replace(cfg.driver.fri, local_port=0)
    sim = dataclasses.replace(cfg.driver.simulator, local_port=0)
    cfg = dataclasses.replace(cfg, driver=dataclasses.replace(cfg.driver, fri=fri, simulator=sim))
    before = machine_info()
    motions: list[dict] = []
    t_wall0 = time.monotonic()
    activation_error = None
    with robot_session(cfg, with_sim=True, activate=False) as s:
        loop = s.loop
        try:
            loop.activate(cfg.driver.fri.activate_timeout_s)
        except ActivationError as exc:
            # a host that cannot hold the cycle for quality OK: report what the link did meanwhile
            activation_error = str(exc).split(" (")[0]
        else:
            _run_motions(s, cfg.robot.ee_frame, duration_s, motions, progress)
        timing = loop.timing.summary()
        link = s.runtime.driver.link_stats()
        watchdog_trips = loop.watchdog.trips
    summary = s.sim_summary or {}
    sim_link = summary.get("link", {})
    quality = summary.get("quality_cycles", {})
    cmd_quality = {k: v for k, v in quality.items() if v}
    pacing = summary.get("pacing") if isinstance(summary.get("pacing"), dict) else {}
    return {
        "benchmark": "loop",
        "duration_s": duration_s,
        "wall_s": round(time.monotonic() - t_wall0, 2),
        "reached_cmd": activation_error is None,
        "activation_error": activation_error,
        "motions": len(motions),
        "motions_completed": sum(m["status"] == "completed" for m in motions),
        "answer_rate": sim_link.get("answer_rate"),
        "krc_miss_counter": sim_link.get("miss_counter"),
        "quality_cycles": cmd_quality,
        "quality_reached": max(cmd_quality, key=lambda k: ["UNACCEPTABLE", "BAD", "OK", "PERFECT"].index(k)) if cmd_quality else None,
        "emulator_overruns": pacing.get("overruns", summary.get("overruns")),
        "emulator_period_jitter_us": pacing.get("period_jitter"),
        "runtime_timing_us": timing,
        "driver": {k: link.get(k) for k in ("accepted", "answered", "seq_gaps", "duplicates", "rejects_total", "timeouts")},
        "watchdog_trips": watchdog_trips,
        "fallbacks": summary.get("fallbacks"),
        "machine": before,
    }


def _run_motions(s: Session, ee_frame: str, duration_s: float, motions: list[dict], progress: Callable[[float], None] | None) -> None:
    loop, model = s.loop, s.runtime.model
    loop.run(max_cycles=5)
    t0 = loop.state.t_s
    q_start = loop.state.q_rad.copy()
    # trajectories are built in the worker process (~20 ms each: the robot falls back to MON
    # after 10 missed answers, the watchdog trips after 5) while the loop keeps answering
    robot = s.runtime.config.robot
    reverse = False
    while loop.state.t_s - t0 < duration_s:
        q_from = q_start if not reverse else loop.state.q_rad.copy()
        traj = s.run_job("hlrobot.app.jobs:standard_motion", robot, q_from, reverse, ee_frame)
        res = s.execute(traj, settle_s=0.0, extra_seeds=[])
        motions.append({"status": res.motion.status.value, "reason": res.motion.reason})
        if res.motion.status is not MotionStatus.COMPLETED:
            break
        reverse = not reverse
        if progress:
            progress(min(1.0, (loop.state.t_s - t0) / duration_s))
