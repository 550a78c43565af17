"""`hlrobot bench controller`: the configured controller and the safety filter alone, on the
standard test motion, without a robot link.

The arm is the mock driver integrating the robot's dynamics under the commanded torque (the
KRC's joint impedance with gravity compensated), so the controller sees the states of a real
tracking run. Per cycle the benchmark times what the runtime's compute window holds: the
reference sample, ``controller.update`` (model terms, both tasks, projector) and
``safety.filter``, and reports each and their sum. Three passes:

- ``back_to_back``: cycles run one after the other (caches and branch predictors stay warm: the
  cost of the code itself);
- ``paced``: one cycle per ``cycle_s`` of wall time, sleeping in between, as in a 1 kHz loop,
  with the process as it is (on a virtual machine a CPU that halts between cycles makes the next
  one slower: see the README);
- ``paced_session_setup``: the same inside the process set-up a session with this config applies
  to its loop (:func:`hlrobot.app.session.realtime_settings`: pinned to the loop's CPU, that CPU
  kept awake where the runtime runs its own emulator, ...; ``process_setup`` says what took effect).

The motion runs back and forth (``--motions``) from the simulator's initial posture.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from hlrobot.app.assembly import build_safety, plugin_of, simulated_clock
from hlrobot.app.session import realtime_settings
from hlrobot.app.standard_motion import standard_motion
from hlrobot.config import load_app_config
from hlrobot.control.factory import build_controller
from hlrobot.control.reference import Reference
from hlrobot.control.reference_player import ReferencePlayer
from hlrobot.driver.command import Command
from hlrobot.driver.mock import MockDriver
from hlrobot.driver.state import RobotState
from hlrobot.runtime.realtime_setup import RealtimeSetup
from hlrobot.safety.events import SafetyAction


def _percentiles(ns: np.ndarray) -> dict[str, float]:
    us = ns / 1e3
    p50, p90, p99 = np.percentile(us, [50, 90, 99])
    return {"p50_us": round(float(p50), 2), "p90_us": round(float(p90), 2), "p99_us": round(float(p99), 2), "max_us": round(float(us.max()), 2)}


def _run(cfg, pacing: str, motions: int, cycle_s: float) -> dict[str, Any]:
    model = cfg.robot.build_model()
    ctrl = build_controller(cfg.controller, model, cfg.robot.ee_frame)
    safety = build_safety(cfg, model)
    q_start = plugin_of(cfg).initial_posture_rad(cfg.driver.settings)
    q0 = np.asarray(q_start if q_start is not None else np.zeros(model.nq), dtype=float)
    plant = MockDriver(q0, nq=model.nq, cycle_s=cycle_s, model=model)
    plant.configure()
    plant.activate(ctrl.mode, 1.0)
    state, cmd, ref = RobotState(nq=model.nq), Command(mode=ctrl.mode, nq=model.nq), Reference(nq=model.nq)
    plant.read(state, 1.0)
    ctrl.reset(state)
    safety.reset(state)
    per_motion = len(standard_motion(model, q0, ee_frame=cfg.robot.ee_frame, dt_s=cycle_s).t_s)
    n = motions * per_motion
    sample_ns, update_ns, filter_ns = (np.empty(n, dtype=np.int64) for _ in range(3))
    clock = time.perf_counter_ns
    i = 0
    holds = 0
    for m in range(motions):
        # back and forth, each motion from where the arm is (built outside the timed region)
        traj = standard_motion(model, state.q_rad.copy(), reverse=bool(m % 2), ee_frame=cfg.robot.ee_frame, dt_s=cycle_s)
        player = ReferencePlayer(traj)
        player.start(state.t_s)
        next_t = time.perf_counter()
        for _ in range(per_motion):
            if pacing == "paced":
                next_t += cycle_s
                delay = next_t - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            t0 = clock()
            player.sample(state.t_s, ref)
            t1 = clock()
            ctrl.update(state, ref, cycle_s, cmd)
            t2 = clock()
            if safety.filter(state, cmd) is SafetyAction.HOLD:
                holds += 1
            t3 = clock()
            sample_ns[i], update_ns[i], filter_ns[i] = t1 - t0, t2 - t1, t3 - t2
            i += 1
            plant.write(cmd)
            plant.read(state, 1.0)
    err = np.linalg.norm(ref.p_ee_m - model.fk(state.q_rad, cfg.robot.ee_frame)[:3, 3])
    return {
        "cycles": int(n),
        "reference_sample": _percentiles(sample_ns),
        "controller_update": _percentiles(update_ns),
        "safety_filter": _percentiles(filter_ns),
        "update_and_filter": _percentiles(update_ns + filter_ns),
        "compute_window": _percentiles(sample_ns + update_ns + filter_ns),
        "safety_holds": holds,
        "final_ee_error_m": round(float(err), 6),
    }


def run_controller_benchmark(config: Path | str = "configs/sim.yaml", motions: int = 4, paced: bool = True, cycle_s: float = 0.001) -> dict[str, Any]:
    """See the module docstring. ``paced`` False skips both paced passes."""
    if motions < 1:
        raise ValueError(f"motions must be >= 1, got {motions}")
    cfg = load_app_config(config)
    ctrl = cfg.controller
    out: dict[str, Any] = {
        "controller": ctrl.kind,
        "kernel": ctrl.cartesian_elbow.kernel if ctrl.kind == "cartesian_elbow" and ctrl.cartesian_elbow is not None else None,
        "motions": motions,
        "back_to_back": _run(cfg, "back_to_back", motions, cycle_s),
    }
    if paced:
        out["paced"] = _run(cfg, "paced", motions, cycle_s)
        with RealtimeSetup(realtime_settings(cfg, with_sim=simulated_clock(cfg) is not None)) as rt:
            out["paced_session_setup"] = _run(cfg, "paced", motions, cycle_s)
            out["paced_session_setup"]["process_setup"] = dict(rt.applied)
    return out
