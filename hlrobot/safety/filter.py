"""SafetyFilter: the last stage before the driver write; a controller cannot bypass it.

The runtime calls ``filter(state, command)`` on every command it is about to send (the hold
included). The checks run in the fixed order of :data:`~hlrobot.safety.checks.CHECK_ORDER`
(= the order of :class:`~hlrobot.safety.events.SafetyCheck`):

1. ``non_finite``     — any NaN/inf in the command: hold;
2. ``mode``           — a command mode the filter cannot judge, or not the robot's strategy: hold;
3. ``joint_position`` — braking-distance-aware joint range (hold / clamp);
4. ``joint_velocity`` — joint speed (hold / step limit);
5. ``workspace``      — flange inside a world-frame box (hold);
6. ``ee_speed``       — flange speed (hold / step scaling);
7. ``joint_torque``   — added torque magnitude (clamp);
8. ``torque_rate``    — added torque change per cycle (clamp).

Torque commands (joint impedance) are judged by the measured state and replaced by a hold
(the robot's own stiff joint impedance at the current posture, which the runtime substitutes
when the answer is ``HOLD``); joint position commands are clamped. The first check that asks
for a hold ends the pass (the command is replaced anyway). A torque command that the compiled
screen finds clear of every limit by a margin passes without running the checks (nothing
would fire: :mod:`hlrobot.safety.screen`; ``screen=False`` runs them always). Every violation is counted in
:attr:`counts` and reported as a :class:`~hlrobot.safety.events.SafetyEvent` (at its onset
and then every ``event_repeat_s`` while it persists) in the bounded queue :attr:`events` that
telemetry drains. Never raises on the hot path.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from hlrobot.config.safety import SafetyConfig
from hlrobot.driver.command import Command
from hlrobot.driver.state import RobotState
from hlrobot.model.arm_model import ArmModel
from hlrobot.safety.checks import CHECK_ORDER, Check, CycleContext
from hlrobot.safety.checks.mode import ModeCheck
from hlrobot.safety.event_log import SafetyEventLog
from hlrobot.safety.events import SafetyAction, SafetyEvent
from hlrobot.safety.kinematics import FlangeKinematics
from hlrobot.safety.limits import SafetyLimits
from hlrobot.safety.screen import TorqueScreen


class SafetyFilter:
    """``SafetyFilter(limits, model, cycle_s=...)``; the runtime uses :meth:`from_config`.

    Args:
        limits: a :class:`SafetyLimits`, or a torque limit vector [Nm] alone (every other limit
            unbounded; for tests and tools).
        model: the arm model for the Cartesian checks (workspace, EE speed); without one they pass.
        cycle_s: nominal cycle [s], used when a state does not carry its own period.
        frame: the frame the Cartesian checks watch.
        max_events, event_repeat_cycles: see :class:`~hlrobot.safety.event_log.SafetyEventLog`.
        screen: pass torque commands clear of every limit without running the checks (the
            same answers, ~5x faster; False: the checks alone, e.g. without the compiled kernel).
    """

    def __init__(
        self, limits: SafetyLimits | np.ndarray | list[float], model: ArmModel | None = None, *,
        cycle_s: float = 0.001, frame: str = "flange", max_events: int = 1024, event_repeat_cycles: int = 1000,
        screen: bool = True,
    ) -> None:
        self.limits = limits if isinstance(limits, SafetyLimits) else SafetyLimits.torque_only(limits)
        nq = self.limits.nq
        if model is not None and model.nq != nq:
            raise ValueError(f"safety limits are for {nq} joints but the model has {model.nq}")
        self.log = SafetyEventLog(slots=nq, max_events=max_events, repeat_cycles=event_repeat_cycles)
        self.checks: tuple[Check, ...] = tuple(cls(self.limits, self.log) for cls in CHECK_ORDER)
        self.cartesian_checks = model is not None
        self.frame = frame
        self._ctx = CycleContext(nq, cycle_s, FlangeKinematics(model, frame) if model is not None else None)
        self.screen = TorqueScreen(self.limits) if screen else None
        self._in_strategy = ModeCheck.in_strategy
        self.cycle = 0
        self.last_action = SafetyAction.PASS
        self.holds = 0

    @classmethod
    def from_config(cls, cfg: SafetyConfig, model: ArmModel, cycle_s: float, frame: str = "flange") -> "SafetyFilter":
        repeat = max(1, int(round(cfg.event_repeat_s / cycle_s)))
        return cls(SafetyLimits.from_config(cfg), model, cycle_s=cycle_s, frame=frame, max_events=cfg.max_events, event_repeat_cycles=repeat)

    @property
    def events(self) -> deque[SafetyEvent]:
        return self.log.events

    @property
    def counts(self) -> dict[str, int]:
        """Violations per check (``SafetyCheck`` value -> count), every cycle and joint counted."""
        return self.log.counts

    def reset(self, state: RobotState) -> None:
        """Forget the previous command (the next one is limited relative to the robot's own)."""
        self._ctx.reset()

    def filter(self, state: RobotState, command: Command) -> SafetyAction:
        """Check ``command`` in place; PASS, CLAMPED (modified) or HOLD (send a hold instead)."""
        self.cycle += 1
        ctx = self._ctx
        screen = self.screen
        if screen is not None and ctx.begin_screened(state, command, self.cycle) and self._in_strategy(state, command.mode):
            if screen.clean(command.block, state.q_rad, state.qd_rad_s, ctx.kinematics(), ctx.prev, ctx.dt_s):
                self.last_action = SafetyAction.PASS
                return SafetyAction.PASS
        ctx.begin(state, command, self.cycle)
        action = SafetyAction.PASS
        for check in self.checks:
            a = check.apply(ctx, command)
            if a > action:
                action = a
                if a is SafetyAction.HOLD:
                    break
        ctx.end(command, action)
        if action is SafetyAction.HOLD:
            self.holds += 1
        self.last_action = action
        return action

    def frame_position_m(self) -> np.ndarray | None:
        """World position of the checked frame at the state of the last :meth:`filter` call (the
        filter's own forward kinematics, independent of the controller), or None without a model."""
        kin = self._ctx.kinematics()
        return None if kin is None else kin.p_m

    def pop_events(self) -> list[SafetyEvent]:
        return self.log.pop_events()

    def status(self) -> dict:
        """A snapshot for telemetry (not for the hot path)."""
        return {
            "last_action": self.last_action.name.lower(), "holds": self.holds, "counts": dict(self.counts),
            "cartesian_checks": self.cartesian_checks, "dropped_events": self.log.dropped,
        }

