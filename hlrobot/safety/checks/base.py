"""The base every safety check shares, and the per-cycle context the checks read.

A check looks at one concept (one :class:`~hlrobot.safety.events.SafetyCheck`), and for each
violation it records an event through :meth:`Check.violation` and answers PASS, CLAMPED (it
modified the command in place) or HOLD (the command must be replaced by a safe hold). Checks
run on the hot path: no exceptions, no I/O. They work on Python floats (``tolist()`` of the 7-vectors):
for arrays this small that is about five times faster than numpy's per-call overhead.

Two kinds of command reach the driver (see :mod:`hlrobot.safety.filter`):

- torque commands (``JOINT_IMPEDANCE``: ``q_rad`` mirrors the measurement, ``tau_nm`` is added
  on top of the KRC's gravity compensation): position, velocity, workspace and EE-speed limits
  are judged from the *measured* state, and a violation asks for a hold;
- joint position commands (``JOINT_POSITION``): the commanded position is clamped and its step
  per cycle limited, relative to the previous command sent (:attr:`CycleContext.prev_q_cmd_rad`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from hlrobot.driver.command import Command, CommandMode
from hlrobot.driver.state import RobotState
from hlrobot.safety.event_log import SafetyEventLog
from hlrobot.safety.events import SafetyAction, SafetyCheck
from hlrobot.safety.kinematics import FlangeKinematics
from hlrobot.safety.limits import SafetyLimits


class CycleContext:
    """What the checks of one filter call share: the state, the timing, the previous command."""

    def __init__(self, nq: int, cycle_s: float, kinematics: FlangeKinematics | None) -> None:
        self.state = RobotState(nq=nq)  # replaced by the caller's state at each begin()
        self.q: list[float] = [0.0] * nq  # measured position [rad] (this cycle, as floats)
        self.qd: list[float] = [0.0] * nq  # measured velocity [rad/s]
        self.cycle = 0
        self.t_s = 0.0
        self.dt_s = float(cycle_s)
        self.nominal_cycle_s = float(cycle_s)
        self.position_mode = False
        # what was sent last, in the order the Command's block starts with (the screen copies both at once)
        self.prev = np.zeros(2 * nq)
        self.prev_q_cmd_rad = self.prev[:nq]  # joint position sent last (position commands)
        self.prev_tau_nm = self.prev[nq:]  # added torque sent last
        self._kin = kinematics
        self._kin_cycle = -1
        self._prev_mode: CommandMode | None = None
        self._reseed = True

    def begin(self, state: RobotState, command: Command, cycle: int) -> None:
        self.state, self.cycle, self.t_s = state, cycle, state.t_s
        self.q, self.qd = state.q_rad.tolist(), state.qd_rad_s.tolist()
        self.dt_s = state.cycle_s if state.cycle_s > 0.0 else self.nominal_cycle_s
        self.position_mode = command.mode is CommandMode.JOINT_POSITION
        if self._reseed or command.mode is not self._prev_mode:
            # start from where the robot is commanded to be (bumpless), else the measurement
            src = state.q_cmd_rad if np.isfinite(state.q_cmd_rad).all() and np.any(state.q_cmd_rad) else state.q_rad
            self.prev_q_cmd_rad[:] = src
            self.prev_tau_nm[:] = 0.0
            self._reseed = False
        self._prev_mode = command.mode

    def begin_screened(self, state: RobotState, command: Command, cycle: int) -> bool:
        """Start a cycle that the screen may decide alone: False when it may not (a re-seed is
        pending, the mode changed or is not a torque command); else the cycle's state is set as
        :meth:`begin` sets it for the Cartesian checks and :meth:`kinematics` (the per-check
        float lists are not: no check runs unless :meth:`begin` follows)."""
        if self._reseed or command.mode is not CommandMode.JOINT_IMPEDANCE or command.mode is not self._prev_mode:
            return False
        self.state, self.cycle, self.t_s = state, cycle, state.t_s
        self.dt_s = state.cycle_s if state.cycle_s > 0.0 else self.nominal_cycle_s
        self.position_mode = False
        return True

    def end(self, command: Command, action: SafetyAction) -> None:
        if action is SafetyAction.HOLD:
            # the runtime sends a hold (zero added torque, the KRC's own posture): restart from it
            self._reseed = True
            return
        self.prev_q_cmd_rad[:] = command.q_rad
        self.prev_tau_nm[:] = command.tau_nm

    def reset(self) -> None:
        self._reseed = True

    def kinematics(self) -> FlangeKinematics | None:
        """The checked frame at the measured state of this cycle (computed once, on first use)."""
        kin = self._kin
        if kin is not None and self._kin_cycle != self.cycle:
            kin.update(self.state.q_rad, self.state.qd_rad_s)
            self._kin_cycle = self.cycle
        return kin


class Check(ABC):
    """One safety concept. Subclasses set ``kind`` and ``unit`` and implement :meth:`apply`."""

    kind: ClassVar[SafetyCheck]
    unit: ClassVar[str] = ""
    per_axis: ClassVar[bool] = False  # event indices are Cartesian axes, not joints

    def __init__(self, limits: SafetyLimits, log: SafetyEventLog) -> None:
        self.limits = limits
        self.log = log

    @abstractmethod
    def apply(self, ctx: CycleContext, command: Command) -> SafetyAction:
        """Check (and possibly modify) ``command``; record each violation."""

    def violation(self, ctx: CycleContext, action: SafetyAction, index: int | None, value: float, limit: float) -> None:
        self.log.record(self.kind, action, index, value, limit, ctx.cycle, ctx.t_s, self.unit, self.per_axis)

