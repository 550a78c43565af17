"""MODE: only joint impedance (torque) and joint position commands can be checked; and while the
robot is commanding, a command must be in the robot's active strategy. Otherwise: hold.

Cartesian impedance commands are refused because none of the limits below can be enforced on a
Cartesian setpoint the KRC interprets on its own. Event value/limit: the command mode and the
robot's strategy (``CommandMode`` values; limit 0 = "a checkable mode").
"""

from __future__ import annotations

from hlrobot.driver.command import Command, CommandMode
from hlrobot.driver.state import InterfaceMode, RobotState
from hlrobot.safety.checks.base import Check, CycleContext
from hlrobot.safety.events import SafetyAction, SafetyCheck

CHECKABLE_MODES = (CommandMode.JOINT_IMPEDANCE, CommandMode.JOINT_POSITION)


class ModeCheck(Check):
    kind = SafetyCheck.MODE

    @staticmethod
    def in_strategy(state: RobotState, mode: CommandMode) -> bool:
        """The mode is the robot's active strategy, or the robot is not commanding (or not saying)."""
        return not (state.mode is InterfaceMode.COMMAND and state.strategy and state.strategy != int(mode))

    def apply(self, ctx: CycleContext, command: Command) -> SafetyAction:
        mode = command.mode
        if mode not in CHECKABLE_MODES:
            self.violation(ctx, SafetyAction.HOLD, None, float(int(mode)), 0.0)
            return SafetyAction.HOLD
        st = ctx.state
        if not self.in_strategy(st, mode):
            self.violation(ctx, SafetyAction.HOLD, None, float(int(mode)), float(st.strategy))
            return SafetyAction.HOLD
        return SafetyAction.PASS
