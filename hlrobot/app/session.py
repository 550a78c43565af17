"""A robot session: the runtime from a config, optionally with the emulator in a subprocess.

    with robot_session(cfg, with_sim=True) as s:
        s.execute(trajectory)          # IK in the session's worker process, then approach + motion

Order matters for ports: the driver binds first (port 0 = any free port), then the emulator
starts and is pointed at the driver's actual port, then the driver activates (handshake to
command mode). On exit the driver leaves command mode while answering, the socket closes, and
the emulator stops cleanly; its summary is kept in ``session.sim_summary``. With ``bus=True``
(and ``bus.enabled`` in the config) the runtime joins the Zenoh bus before activating: state,
commands, link, watchdog and safety events are published, ``cmd/estop`` etc. are polled.
"""

from __future__ import annotations

import dataclasses
import logging
import signal
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Iterator

from hlrobot.app.assembly import Runtime, build_runtime, link_settings, plugin_of, simulated_clock, with_simulator_timing  # noqa: F401 (re-exported)
from hlrobot.config.app import AppConfig
from hlrobot.control.base import Controller
from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.driver.errors import SimulatorError, SimulatorLostError
from hlrobot.runtime.loop import ControlLoop, Inbox
from hlrobot.app.execute import ExecutionResult, execute  # imported here, not between two cycles (scipy: ~0.3 s)
from hlrobot.app.jobs import run_in_process
from hlrobot.runtime.realtime_setup import RealtimeSettings, RealtimeSetup, allowed_cpus, loop_cpu
from hlrobot.runtime.worker_placement import WorkerPlacement
from hlrobot.runtime.worker import Worker, WorkerTimeout
from hlrobot.runtime.telemetry_sink import TelemetrySink

log = logging.getLogger("hlrobot.app")


#: GIL switch interval in the runtime process [s]: a thread (the bus's event publisher, Zenoh
#: callbacks) gives the GIL back to the loop within this, instead of Python's 5 ms default
RUNTIME_SWITCH_INTERVAL_S = 0.0002


def loop_cpus(cfg: AppConfig, with_sim: bool) -> tuple[int, ...] | None:
    """The CPUs of the control loop (and of an emulator it starts) from ``runtime.cpu_affinity``."""
    aff = cfg.runtime.cpu_affinity
    if aff == "none":
        return None
    if aff == "auto":
        return (loop_cpu(),) if with_sim else None
    return tuple(aff)


def realtime_settings(cfg: AppConfig, with_sim: bool) -> RealtimeSettings:
    cpus = loop_cpus(cfg, with_sim)
    awake = cfg.runtime.keep_cpu_awake
    sim = simulated_clock(cfg)
    if awake == "auto":  # the runtime and its own realtime emulator on one CPU
        keep = bool(cpus) and with_sim and cfg.runtime.cpu_affinity == "auto" and sim is not None and sim.timing == "realtime"
    else:
        keep = awake == "on" and bool(cpus)
    return RealtimeSettings(
        cpus=cpus, slice_us=cfg.runtime.scheduler_slice_us, freeze_gc=True, switch_interval_s=RUNTIME_SWITCH_INTERVAL_S, keep_awake=keep,
    )


@dataclass
class Session:
    runtime: Runtime
    sim: Any | None = None
    bus: Any | None = None
    sim_summary: dict | None = None
    info: dict = field(default_factory=dict)
    worker: Worker | None = None
    #: ``(job, seconds)`` of each job run in the worker, submit to result (the loop answered meanwhile)
    job_log: list = field(default_factory=list)
    #: where each job ran (runtime.worker_placement), None without a pinned loop
    placement: WorkerPlacement | None = None
    #: prints the runtime's state changes once (hlrobot.bus.event_lines), with the bus
    event_lines: Any = None
    _warm_up: Any = None

    @property
    def loop(self) -> ControlLoop:
        return self.runtime.loop

    def run_job(self, target: str, *args: Any, **kwargs: Any) -> Any:
        """Run a job (:mod:`hlrobot.app.jobs`) in the worker process while the loop keeps answering
        the robot (in lockstep the robot's time stands still instead); without a worker, here."""
        if self.worker is None:
            return run_in_process(target, *args, **kwargs)
        limit = self.runtime.config.runtime.job_timeout_s
        self.wait_warm_up()
        if self.placement is not None:
            self.placement.choose()  # beside the loop when someone else keeps the other CPUs busy
        job = self.worker.submit(target, *args, **kwargs)
        try:
            return self._wait_for(job, target, limit)
        finally:
            if len(self.job_log) < 10_000:
                self.job_log.append((target, job.elapsed_s))

    def wait_warm_up(self) -> None:
        """Let the worker's warm-up (imports, the robot model) finish while the loop answers."""
        if self.worker is not None and self._warm_up is not None:
            warm, self._warm_up = self._warm_up, None
            self._wait_for(warm, "hlrobot.app.jobs:warm_up", self.runtime.config.runtime.job_timeout_s)

    def _wait_for(self, job: Any, target: str, limit_s: float) -> Any:
        """The job's result; a hung worker is killed after ``limit_s`` and named in the error."""
        try:
            return self.loop.run_until(job, timeout_s=limit_s)
        except WorkerTimeout:
            pid = self.worker.proc.pid if self.worker is not None else None
            if self.worker is not None:
                self.worker.proc.kill()
            raise WorkerTimeout(
                f"job {target} did not finish within {limit_s:g} s (runtime.job_timeout_s); the worker process {pid} was killed"
            ) from None

    @property
    def ik_seeds(self) -> list:
        """Extra IK seeds for choosing a start branch: the mount's ready posture (if it has one)."""
        import numpy as np

        robot = self.runtime.config.robot
        q = robot.description().mount_defaults(robot.mount.preset).ready_posture_rad
        return [] if q is None else [np.array(q)]

    def execute(self, trajectory: Any, *, obstacles: Any = (), plan_summary: dict | None = None, **kwargs: Any) -> ExecutionResult:
        """:func:`hlrobot.app.execute.execute` on this session's loop, with its approach controller,
        IK seeds, EE frame, robot config and worker (keyword arguments override). With the bus, the
        motion's references and ``obstacles`` (world frame) go out on ``plan`` first."""
        cfg = self.runtime.config
        if self.bus is not None:
            from hlrobot.app.plan_topic import publish_plan

            publish_plan(self.bus.telemetry, kwargs.get("name", "motion"), plan_summary or {}, trajectory, list(obstacles))
        kwargs.setdefault("extra_seeds", self.ik_seeds)
        kwargs.setdefault("ee_frame", cfg.robot.ee_frame)
        kwargs.setdefault("approach", cfg.controller.approach)
        return execute(self.loop, trajectory, self.approach_controller, robot=cfg.robot, run_job=self.run_job, **kwargs)

    @property
    def approach_controller(self) -> JointImpedance:
        ji = self.runtime.config.controller.joint_impedance
        return JointImpedance(self.runtime.model, ji.stiffness, ji.damping, ji.feedforward)


@contextmanager
def robot_session(
    cfg: AppConfig,
    *,
    with_sim: bool = False,
    sim_overrides: dict[str, Any] | None = None,
    controller: Controller | None = None,
    telemetry: TelemetrySink | None = None,
    inbox: Inbox | None = None,
    activate: bool = True,
    bus: bool = False,
    events_prefix: str | None = None,
    stop_event: Any = None,
) -> Iterator[Session]:
    if with_sim and simulated_clock(cfg) is None:
        raise no_simulator_error(cfg)
    rt = build_runtime(cfg, controller=controller, telemetry=telemetry, inbox=inbox)
    session = Session(rt)
    sim = None
    runtime_bus = None
    settings = dataclasses.replace(realtime_settings(cfg, with_sim), stop_event=stop_event)
    setup = RealtimeSetup(settings)
    body_error: BaseException | None = None
    worker = None
    try:
        # the worker boots (imports, the robot model) while the bus, the emulator and the
        # handshake start; it runs beside the loop's CPU when the loop has one of its own
        others = tuple(c for c in allowed_cpus() if not settings.cpus or c not in settings.cpus) or None
        worker = session.worker = Worker.start(cpus=others if settings.cpus else None)
        if settings.cpus and others:
            session.placement = WorkerPlacement(cfg.runtime.worker_placement, settings.cpus, others, worker.proc.pid)
            session.info["worker_placement"] = session.placement.counts
        session._warm_up = worker.submit("hlrobot.app.jobs:warm_up", cfg.robot)
        if bus and cfg.bus.enabled:
            from hlrobot.bus.runtime_bus import RuntimeBus

            # before activation: opening a session takes longer than the robot waits for an answer
            lines = None
            if events_prefix is not None:
                from hlrobot.bus.event_lines import EventLines

                lines = session.event_lines = EventLines(events_prefix)
            runtime_bus = RuntimeBus.open(cfg.bus, cfg.robot.name, model=rt.model, ee_frame=cfg.robot.ee_frame, event_lines=lines)
            runtime_bus.attach(rt.loop)
            session.bus = runtime_bus
        rt.loop.configure()
        if with_sim:
            # auto: the simulator shares the loop's CPU (unless its own config pins it elsewhere)
            cpus = settings.cpus if cfg.runtime.cpu_affinity == "auto" else None
            sim = plugin_of(cfg).start_simulator(rt.config.driver.settings, driver=rt.driver, mount=cfg.robot.mount, cpus=cpus, overrides=sim_overrides)
            session.sim = sim
            if session.placement is not None and sim.pid is not None:
                session.placement.add_own(sim.pid)
        # after the bus's threads and the emulator started (they keep their own CPUs), before activation
        setup.__enter__()
        session.info["process_setup"] = setup.applied
        if activate:
            rt.loop.activate(link_settings(rt.config).activate_timeout_s)
        yield session
    except BaseException as exc:
        body_error = exc
        raise
    finally:
        _teardown(session, rt, setup, sim, worker, runtime_bus, body_error)


def _teardown(session: Session, rt: Any, setup: Any, sim: Any, worker: Any, runtime_bus: Any, body_error: BaseException | None) -> None:
    """Stop everything in order, each step even when an earlier one failed; then raise one error
    (a lost emulator first: it explains the others), the rest attached as notes, never a chain."""
    sim_lost = sim is not None and not sim.alive  # before the handshake, which would only time out
    t_last_s = rt.loop.state.t_s
    errors: list[BaseException] = []
    steps: list = [] if sim_lost else [rt.shutdown]
    if sim_lost:
        steps.append(rt.loop.close)
    steps.append(lambda: setup.__exit__(None, None, None))
    if sim is not None:
        steps.append(lambda: setattr(session, "sim_summary", sim.stop()))
    if worker is not None:
        steps.append(worker.close)
    if runtime_bus is not None:
        steps.append(runtime_bus.close)
    for step in steps:
        try:
            step()
        except Exception as exc:  # each step runs; the errors are reported together below
            errors.append(exc)
    _report_stalls(session, rt)
    if sim_lost:
        rc = sim.returncode
        how = f"killed by {signal.Signals(-rc).name}" if rc is not None and rc < 0 else f"exit status {rc}"
        then = "" if body_error is None or isinstance(body_error, GeneratorExit) else f"; the run ended with: {str(body_error)[:200]}"
        errors.insert(0, SimulatorLostError(f"lost the emulator: it exited ({how}) while the runtime ran; last measurement at robot time "
                                         f"{t_last_s:.3f} s; the runtime stopped without the MON handshake{then}"))
        errors = [errors[0]] + [e for e in errors[1:] if not isinstance(e, SimulatorError)]
    if not errors:
        return
    first = errors[0]
    for e in errors[1:]:
        first.add_note(f"also while stopping: {type(e).__name__}: {e}")
    if isinstance(body_error, (KeyboardInterrupt, SystemExit)):
        return  # interrupted: the emulator was stopped above (it runs in its own session); the interrupt propagates
    if body_error is not None and not sim_lost:
        body_error.add_note(f"while stopping: {type(first).__name__}: {first}")
        return  # the body's error propagates
    raise first from None


def _report_stalls(session: Session, rt: Any) -> None:
    """The simulator logs its lockstep stalls into its own log, which goes with it: say them here."""
    if session.sim_summary:
        for line in plugin_of(rt.config).summary_warnings(rt.config.driver.settings, session.sim_summary):
            log.warning("%s", line)


def no_simulator_error(cfg: AppConfig) -> Exception:
    """The error for a command that needs the driver's simulator when the config has none."""
    from hlrobot.schema.errors import ConfigError
    from hlrobot.driver.registry import driver_kinds, driver_plugin

    with_sim = [k for k in driver_kinds() if driver_plugin(k).simulated]
    return ConfigError(cfg.source, "driver.kind", cfg.driver.kind, f"a driver with a simulator ({', '.join(with_sim)}; configs/sim.yaml)",
                       "--with-sim needs it")
