"""Build the whole runtime from one AppConfig (what `hlrobot run`, the demo and tests use)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from hlrobot.config.app import AppConfig
from hlrobot.config.runtime import WatchdogConfig
from hlrobot.control.base import Controller
from hlrobot.control.factory import build_controller
from hlrobot.control.joint_hold import JointHold
from hlrobot.driver.interface import Driver
from hlrobot.driver.plugin import DriverPlugin, LinkSettings, SimulatedClock
from hlrobot.driver.registry import driver_plugin
from hlrobot.model.arm_model import ArmModel
from hlrobot.runtime.loop import ControlLoop, Inbox
from hlrobot.runtime.telemetry_sink import TelemetrySink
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
        t = activate_timeout_s if activate_timeout_s is not None else link_settings(self.config).activate_timeout_s
        self.loop.activate(t)

    def shutdown(self) -> None:
        """Leave command mode (answering while the robot switches) and release the link."""
        try:
            self.loop.deactivate()
        finally:
            self.loop.close()


def plugin_of(cfg: AppConfig) -> DriverPlugin:
    """The driver plugin that ``driver.kind`` names."""
    return driver_plugin(cfg.driver.kind)


def link_settings(cfg: AppConfig) -> LinkSettings:
    """Timeouts, hold gains and cycle of the configured link."""
    return plugin_of(cfg).link_settings(cfg.driver.settings)


def simulated_clock(cfg: AppConfig) -> SimulatedClock | None:
    """The clock of the driver's simulator, None for a link without one."""
    return plugin_of(cfg).simulator(cfg.driver.settings)


def nominal_cycle_s(cfg: AppConfig) -> float:
    """The robot's expected cycle (the link's: the emulator's when configured, else FRI's usual 1 ms)."""
    return link_settings(cfg).cycle_s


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
    sim = simulated_clock(cfg)
    if sim is not None and sim.timing == "lockstep":
        wd = dataclasses.replace(wd, host_clock_checks=False)
    return wd


def build_watchdog(cfg: AppConfig) -> Watchdog:
    return Watchdog.from_config(watchdog_config(cfg))


def robot_clock_waits(cfg: AppConfig) -> bool:
    """The robot's clock waits for each answer: a simulator in lockstep."""
    sim = simulated_clock(cfg)
    return sim is not None and sim.timing == "lockstep"


def lockstep_driver_config(cfg: AppConfig) -> AppConfig:
    """``cfg`` with the driver's waits adjusted for a simulator in lockstep (the plugin's
    :meth:`~hlrobot.driver.plugin.DriverPlugin.for_lockstep`); unchanged otherwise."""
    if not robot_clock_waits(cfg):
        return cfg
    settings = plugin_of(cfg).for_lockstep(cfg.driver.settings)
    return dataclasses.replace(cfg, driver=dataclasses.replace(cfg.driver, settings=settings))


def with_simulator_timing(cfg: AppConfig, timing: str | None) -> AppConfig:
    """A copy of ``cfg`` with the simulator's timing mode replaced (``None`` or no simulator: unchanged)."""
    if timing is None or simulated_clock(cfg) is None:
        return cfg
    settings = plugin_of(cfg).with_timing(cfg.driver.settings, timing)
    return dataclasses.replace(cfg, driver=dataclasses.replace(cfg.driver, settings=settings))


def isolated_config(cfg: AppConfig, *, scene: list | None = None, q_initial_rad: Any = None) -> AppConfig:
    """``cfg`` for a simulated session of its own: free ports, ``scene`` in the simulator, and the
    simulated arm starting at ``q_initial_rad`` (when given)."""
    settings = plugin_of(cfg).isolated(cfg.driver.settings, scene=scene, q_initial_rad=q_initial_rad)
    return dataclasses.replace(cfg, driver=dataclasses.replace(cfg.driver, settings=settings))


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
    drv = driver or plugin_of(cfg).build(cfg.driver.settings, robot=cfg.robot)
    link = link_settings(cfg)
    hold = JointHold(model.nq, link.hold_stiffness_nm_rad, link.hold_damping, mode=ctrl.mode)
    loop = ControlLoop(
        drv, model, ctrl,
        safety=build_safety(cfg, model), watchdog=build_watchdog(cfg), telemetry=telemetry, inbox=inbox, hold=hold,
        read_timeout_s=link.read_timeout_s, timing_ring_size=cfg.runtime.timing_ring_size, ee_frame=cfg.robot.ee_frame,
        max_tracking_error_m=cfg.runtime.max_tracking_error_m, tracking_error_cycles=cfg.runtime.tracking_error_cycles,
        robot_clock_waits=robot_clock_waits(cfg), max_silence_s=cfg.runtime.max_silence_s,
    )
    return Runtime(cfg, model, drv, ctrl, loop)
