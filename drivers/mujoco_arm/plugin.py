"""The ``mujoco_arm`` driver plugin: any described arm, simulated by MuJoCo in process."""

from __future__ import annotations

import dataclasses
from typing import Any, Sequence

from drivers.mujoco_arm.config import MujocoArmSettings
from hlrobot.config.robot import RobotConfig
from hlrobot.driver.interface import Driver
from hlrobot.driver.plugin import DriverPlugin, LinkSettings, SimulatedClock, SimulatorProcess


class InProcessSimulator:
    """The session's handle on a simulator that is the driver itself (nothing to start or stop)."""

    def __init__(self, driver: Any) -> None:
        self.driver = driver

    @property
    def alive(self) -> bool:
        return True

    @property
    def pid(self) -> None:
        return None

    @property
    def returncode(self) -> None:
        return None

    def stop(self) -> dict:
        return self.driver.summary()


class MujocoArmPlugin(DriverPlugin):
    kind = "mujoco_arm"
    summary = "an arm simulated by MuJoCo in process, torque commands with gravity compensated (no FRI)"
    config_type = MujocoArmSettings
    simulated = True

    def build(self, settings: MujocoArmSettings, *, robot: RobotConfig) -> Driver:
        from drivers.mujoco_arm.driver import MujocoArmDriver

        return MujocoArmDriver(settings, robot)

    def link_settings(self, settings: MujocoArmSettings) -> LinkSettings:
        return LinkSettings(read_timeout_s=0.1, activate_timeout_s=1.0, hold_stiffness_nm_rad=settings.hold_stiffness_nm_rad,
                            hold_damping=settings.hold_damping, cycle_s=settings.cycle_s)

    def describe(self, settings: MujocoArmSettings) -> str:
        return f"command mode on the simulated arm (MuJoCo in process, {settings.timing})"

    def initial_posture_rad(self, settings: MujocoArmSettings) -> Sequence[float] | None:
        return settings.q_initial_rad

    def simulator(self, settings: MujocoArmSettings) -> SimulatedClock:
        # lockstep: reads never wait, so there is no stall to time out; the loop's silence limit stays
        return SimulatedClock(timing=settings.timing, stall_timeout_s=10.0, cpu_affinity=None)

    def with_timing(self, settings: MujocoArmSettings, timing: str) -> MujocoArmSettings:
        return dataclasses.replace(settings, timing=timing)

    def isolated(self, settings: MujocoArmSettings, *, scene: Sequence[Any] | None = None,
                 q_initial_rad: Sequence[float] | None = None) -> MujocoArmSettings:
        if scene is not None:
            settings = dataclasses.replace(settings, scene=list(scene))
        if q_initial_rad is not None:
            settings = dataclasses.replace(settings, q_initial_rad=tuple(float(q) for q in q_initial_rad))
        return settings

    def start_simulator(self, settings: MujocoArmSettings, *, driver: Driver, mount: Any, cpus: tuple[int, ...] | None,
                        overrides: dict[str, Any] | None = None) -> SimulatorProcess:
        if overrides:
            raise ValueError(f"the in-process simulator takes no overrides (got {', '.join(overrides)}); set them in the driver section")
        return InProcessSimulator(driver)


PLUGIN = MujocoArmPlugin()
