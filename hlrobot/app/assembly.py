"""Build the whole runtime from one AppConfig (what `hlrobot run`, the demo and tests use)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from hlrobot.app.drivers import build_driver
from hlrobot.config.app import AppConfig
from hlrobot.config.runtime import WatchdogConfig
from hlrobot.control.base import Controller
from hlrobot.control.factory import build_controller
from hlrobot.control.joint_hold import JointHold
from hlrobot.driver.interface import Driver
from hlrobot.model.arm_model import ArmModel
from hlrobot.runtime.loop import ControlLoop, Inbox
from hlrobot.runtime.telemetry import TelemetrySink
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.watchdog import Watchdog


@dataclass
class Runtime:
    """Everything a run needs, built but not started."""

    config: AppConfig
    model: ArmModel
    driver: Driver
    controller: Controller
    loop: ControlLoop

    def __enter__(self) -> "Runtime":
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()

    def start(self, activate_timeout_s: float | None = None) -> None:
        """Configure the driver and bring the robot into command mode."""
        self.loop.configure()
        t = activate_timeout_s if activate_timeout_s is not None else self.config.driver.fri.activate_timeout_s
        self.loop.activate(t)

    def shutdown(self) -> None:
        """Leave command mode (answering while the robot switches) and release the link."""
        try:
            self.loop.deactivate()
        finally:
            self.loop.close()


def nominal_cycle_s(cfg: AppConfig) -> float:
    """The robot's expected cycle: the emulator's when configured, else FRI's usual 1 ms."""
    return cfg.driver.simulator.fri_cycle_s if cfg.driver.simulator is not None else 0.001


def build_safety(cfg: AppConfig, model: ArmModel) -> SafetyFilter:
    return SafetyFilter.from_config(cfg.safety, model, nominal_cycle_s(cfg))


def watchdog_config(cfg: AppConfig) -> WatchdogConfig:
    """The watchdog settings for this robot.

    Against the emulator in lockstep timing the robot's clock is simulated: a cycle takes as
    long as the slower side needs, so the host-clock checks (late periods, stale state by age,
    compute overruns) say nothing about the link and are switched off; sequence gaps,
    timeouts, frozen robot timestamps, quality and mode are still checked.
    """
    wd = cfg.runtime.watchdog
    sim = cfg.driver.simulator
    if sim is not None and sim.timing == "lockstep":
        wd = dataclasses.replace(wd, host_clock_checks=False)
    return wd


def build_watchdog(cfg: AppConfig) -> Watchdog:
    return Watchdog.from_config(watchdog_config(cfg))


def robot_clock_waits(cfg: AppConfig) -> bool:
    """The robot's clock waits for each answer: the emulator in lockstep."""
    return cfg.driver.simulator is not None and cfg.driver.simulator.timing == "lockstep"


def lockstep_driver_config(cfg: AppConfig) -> AppConfig:
    """In lockstep the one wall-clock limit is the emulator's stall timeout: the runtime's reads
    wait twice as long (plus 0.1 s), so a measurement lost on the way is the emulator's timeout
    first (it sends the next one: a sequence gap here), and only an emulator that sends nothing at
    all is a stall of the robot's side; activation waits at least as long."""
    if not robot_clock_waits(cfg):
        return cfg
    stall = cfg.driver.simulator.lockstep_answer_timeout_s  # type: ignore[union-attr]
    fri = cfg.driver.fri
    read_s = max(fri.receive_timeout_s, 2.0 * stall + 0.1)
    fri = dataclasses.replace(fri, receive_timeout_s=read_s, activate_timeout_s=max(fri.activate_timeout_s, 2.0 * read_s))
    return dataclasses.replace(cfg, driver=dataclasses.replace(cfg.driver, fri=fri))


def build_runtime(
    cfg: AppConfig,
    *,
    controller: Controller | None = None,
    telemetry: TelemetrySink | None = None,
    inbox: Inbox | None = None,
    driver: Driver | None = None,
) -> Runtime:
    cfg = lockstep_driver_config(cfg)
    model = cfg.robot.build_model()
    ctrl = controller or build_controller(cfg.controller, model, cfg.robot.ee_frame)
    drv = driver or build_driver(cfg.driver)
    hold = JointHold(model.nq, cfg.driver.fri.hold_stiffness_nm_rad, cfg.driver.fri.hold_damping, mode=ctrl.mode)
    loop = ControlLoop(
        drv, model, ctrl,
        safety=build_safety(cfg, model), watchdog=build_watchdog(cfg), telemetry=telemetry, inbox=inbox, hold=hold,
        read_timeout_s=cfg.driver.fri.receive_timeout_s, timing_ring_size=cfg.runtime.timing_ring_size, ee_frame=cfg.robot.ee_frame,
        max_tracking_error_m=cfg.runtime.max_tracking_error_m, tracking_error_cycles=cfg.runtime.tracking_error_cycles,
        robot_clock_waits=robot_clock_waits(cfg), max_silence_s=cfg.runtime.max_silence_s,
    )
    return Runtime(cfg, model, drv, ctrl, loop)
