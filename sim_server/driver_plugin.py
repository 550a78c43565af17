"""The ``fri_emulator`` driver plugin: the FRI driver towards this package's KRC emulator.

configs/sim.yaml selects it. Its section has the FRI remote's keys (``fri``, as kind ``fri``)
and the emulator's (``simulator``, :class:`sim_server.config.SimulatorConfig`). Without
``--with-sim`` the driver talks to an emulator started elsewhere (``hlrobot sim``); a session
with the simulator starts one in a subprocess pointed at the driver's port.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Sequence

from drivers.fri.config import FriDriverConfig
from drivers.fri.plugin import FriPlugin
from hlrobot.schema.fields import param
from hlrobot.driver.interface import Driver
from hlrobot.driver.plugin import LinkSettings, SimulatedClock, SimulatorProcess
from sim_server.config import SimulatorConfig


@dataclass(frozen=True, kw_only=True)
class EmulatorSettings:
    """``driver`` keys of kind ``fri_emulator``."""

    fri: FriDriverConfig = param(FriDriverConfig())
    simulator: SimulatorConfig = param(SimulatorConfig(), doc="the MuJoCo KRC emulator a session with the simulator starts")


class EmulatorPlugin(FriPlugin):
    kind = "fri_emulator"
    summary = "KUKA FRI 1 over UDP to hlrobot's MuJoCo KRC emulator (sim_server)"
    config_type = EmulatorSettings  # type: ignore[assignment]
    simulated = True

    def link_settings(self, settings: EmulatorSettings) -> LinkSettings:  # type: ignore[override]
        return dataclasses.replace(super().link_settings(settings), cycle_s=settings.simulator.fri_cycle_s)  # type: ignore[arg-type]

    def initial_posture_rad(self, settings: EmulatorSettings) -> Sequence[float]:  # type: ignore[override]
        return settings.simulator.q_initial_rad

    def simulator(self, settings: EmulatorSettings) -> SimulatedClock:  # type: ignore[override]
        sim = settings.simulator
        return SimulatedClock(timing=sim.timing, stall_timeout_s=sim.lockstep_answer_timeout_s, cpu_affinity=sim.cpu_affinity, paced_link=True)

    def with_timing(self, settings: EmulatorSettings, timing: str) -> EmulatorSettings:  # type: ignore[override]
        sim = dataclasses.replace(settings.simulator, timing=timing)
        sim.check()
        return dataclasses.replace(settings, simulator=sim)

    def for_lockstep(self, settings: EmulatorSettings) -> EmulatorSettings:  # type: ignore[override]
        """In lockstep the one wall-clock limit is the emulator's stall timeout: the driver's reads
        wait twice as long (plus 0.1 s), so a measurement lost on the way is the emulator's timeout
        first (it sends the next one: a sequence gap here), and only an emulator that sends nothing
        at all is a stall of the robot's side; activation waits at least as long."""
        sim = settings.simulator
        if sim.timing != "lockstep":
            return settings
        fri = settings.fri
        read_s = max(fri.receive_timeout_s, 2.0 * sim.lockstep_answer_timeout_s + 0.1)
        fri = dataclasses.replace(fri, receive_timeout_s=read_s, activate_timeout_s=max(fri.activate_timeout_s, 2.0 * read_s))
        return dataclasses.replace(settings, fri=fri)

    def isolated(  # type: ignore[override]
        self, settings: EmulatorSettings, *, scene: Sequence[Any] | None = None, q_initial_rad: Sequence[float] | None = None,
    ) -> EmulatorSettings:
        extra: dict[str, Any] = {} if scene is None else {"scene": list(scene)}
        if q_initial_rad is not None:
            extra["q_initial_rad"] = tuple(float(q) for q in q_initial_rad)
        sim = dataclasses.replace(settings.simulator, local_port=0, **extra)
        sim.check()  # a start posture outside the joint limits is refused here, naming the joint
        return dataclasses.replace(settings, fri=dataclasses.replace(settings.fri, local_port=0), simulator=sim)

    def start_simulator(  # type: ignore[override]
        self, settings: EmulatorSettings, *, driver: Driver, mount: Any, cpus: tuple[int, ...] | None, overrides: dict[str, Any] | None = None,
    ) -> SimulatorProcess:
        from sim_server.process import start_sim_process

        port = driver.local_address[1]  # type: ignore[attr-defined]
        # the emulator shares the given CPUs unless its own config pins it elsewhere
        pin = {"cpu_affinity": cpus} if cpus and settings.simulator.cpu_affinity is None else {}
        return start_sim_process(settings.simulator, mount=mount, overrides={"remote_port": port, **pin, **(overrides or {})})

    def summary_warnings(self, settings: EmulatorSettings, summary: dict) -> list[str]:  # type: ignore[override]
        link = summary.get("link") if isinstance(summary, dict) else None
        stalls = link.get("stalls") if isinstance(link, dict) else None
        if not stalls:
            return []
        return [f"emulator: {stalls} lockstep stall(s): no answer within {settings.simulator.lockstep_answer_timeout_s:g} s "
                "(driver.simulator.lockstep_answer_timeout_s); each stalled cycle counted as missed"]


PLUGIN = EmulatorPlugin()
