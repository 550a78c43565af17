"""Driver plugins: what a robot link brings to hlrobot besides its :class:`Driver`.

A plugin owns its config section (the app config's ``driver`` mapping without ``kind``), builds
the driver from it, and says what the runtime needs to know about the link: how long reads and
the handshake may take, the gains of a safe hold, the robot's cycle. A plugin whose robot can be
simulated (the KRC emulator) also starts that simulator for a session and reports its clock.

Plugins are found through the ``hlrobot.drivers`` entry points (:mod:`hlrobot.driver.registry`);
the core never imports a driver package. A plugin subclasses :class:`DriverPlugin` and defines
``kind``, ``config_type`` and :meth:`~DriverPlugin.build`; everything else has a default that
fits a link without a simulator.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Protocol, Sequence

from hlrobot.config.robot import RobotConfig
from hlrobot.driver.interface import Driver


@dataclass(frozen=True)
class LinkSettings:
    """What the runtime takes from a driver's config, whatever the link."""

    read_timeout_s: float
    """longest one read may block [s]"""
    activate_timeout_s: float
    """longest the handshake to command mode may take [s]"""
    hold_stiffness_nm_rad: float
    """joint stiffness of a safe hold [Nm/rad]"""
    hold_damping: float
    """normalized joint damping of a safe hold"""
    cycle_s: float = 0.001
    """the robot's expected cycle [s]"""


@dataclass(frozen=True)
class SimulatedClock:
    """How a plugin's simulated robot keeps time (None from :meth:`DriverPlugin.simulator` when
    the link has no simulator)."""

    timing: Literal["realtime", "lockstep"]
    """realtime: the robot's wall-clock cycle; lockstep: the robot waits for each answer"""
    stall_timeout_s: float
    """in lockstep, the one wall-clock limit: longest the simulator waits for an answer [s]"""
    cpu_affinity: tuple[int, ...] | None
    """CPUs the simulator pins itself to (None: the session decides)"""
    paced_link: bool = False
    """the simulator is a separate robot controller that keeps its own cycle over the robot's link
    and counts the answers it missed (the FRI emulator): only then can realtime fail on the host's
    pace, and a link check (`hlrobot.app.link_check`) measure it"""


class SimulatorProcess(Protocol):
    """A running simulator, as :meth:`DriverPlugin.start_simulator` returns it."""

    @property
    def alive(self) -> bool: ...

    @property
    def pid(self) -> int | None: ...  # None: the simulator runs in this process

    @property
    def returncode(self) -> int | None: ...

    def stop(self) -> dict:
        """Stop it and return its summary (JSON-able)."""
        ...


class DriverPlugin(ABC):
    """One robot link. Subclasses set ``kind``, ``summary`` and ``config_type`` and define
    :meth:`build` and :meth:`link_settings`; simulator hooks are optional."""

    kind: ClassVar[str]
    """the value of ``driver.kind`` that selects this plugin"""
    summary: ClassVar[str]
    """one line for error messages and ``hlrobot config check``"""
    simulated: ClassVar[bool] = False
    """True when the plugin can start a simulated robot (its configs have a simulator)"""
    config_type: ClassVar[type]
    """dataclass of the ``driver`` section's keys other than ``kind`` (decoded and checked by
    hlrobot.schema.decode, so errors name the file and the key)"""

    @abstractmethod
    def build(self, settings: Any, *, robot: RobotConfig) -> Driver:
        """The driver, not yet configured; ``robot`` is the app config's robot section (the arm's
        description, mount and tool), for drivers that need the arm (a simulator)."""

    @abstractmethod
    def link_settings(self, settings: Any) -> LinkSettings:
        """Timeouts, hold gains and cycle of this link."""

    def describe(self, settings: Any) -> str:
        """How the link reaches command mode, for progress lines."""
        return self.summary

    def initial_posture_rad(self, settings: Any) -> Sequence[float] | None:
        """Where the robot starts when the plugin knows it (a simulator's initial posture)."""
        return None

    # ---- a simulated robot (only plugins that have one override these) -------------------------
    def simulator(self, settings: Any) -> SimulatedClock | None:
        """The clock of the simulator this config describes, None without one."""
        return None

    def with_timing(self, settings: Any, timing: str) -> Any:
        """``settings`` with the simulator's timing replaced."""
        raise self._no_simulator("change the simulator's timing")

    def for_lockstep(self, settings: Any) -> Any:
        """``settings`` adjusted for a simulator in lockstep (the driver's waits outlast the
        simulator's stall limit); unchanged by default."""
        return settings

    def isolated(self, settings: Any, *, scene: Sequence[Any] | None = None, q_initial_rad: Sequence[float] | None = None) -> Any:
        """``settings`` for a session of its own: free ports on both sides, ``scene`` (world-
        frame obstacles) in the simulator when given, so runs side by side do not meet, and the
        simulated arm starting at ``q_initial_rad`` when given."""
        raise self._no_simulator("isolate a simulated session")

    def start_simulator(
        self, settings: Any, *, driver: Driver, mount: Any, cpus: tuple[int, ...] | None, overrides: dict[str, Any] | None = None,
    ) -> SimulatorProcess:
        """Start the simulator, pointed at ``driver`` (configured, so its port is bound); pinned
        to ``cpus`` unless its config names its own; ``overrides`` replace simulator fields."""
        raise self._no_simulator("start a simulator")

    def summary_warnings(self, settings: Any, summary: dict) -> list[str]:
        """Lines worth a warning in a stopped simulator's summary (lockstep stalls)."""
        return []

    def _no_simulator(self, what: str) -> NotImplementedError:
        return NotImplementedError(f"driver kind {self.kind!r} ({self.summary}) has no simulator: cannot {what}")

