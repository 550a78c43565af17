"""NON_FINITE: a command with any NaN or inf is replaced by a hold (nothing else can judge it)."""

from __future__ import annotations

from hlrobot.driver.command import Command
from hlrobot.safety.checks.base import Check, CycleContext
from hlrobot.safety.events import SafetyAction, SafetyCheck


def command_is_finite(c: Command) -> bool:
    """Every field finite (:meth:`Command.is_finite`: one sum over the command's block)."""
    return c.is_finite()


class NonFiniteCheck(Check):
    kind = SafetyCheck.NON_FINITE

    def apply(self, ctx: CycleContext, command: Command) -> SafetyAction:
        if command_is_finite(command):
            return SafetyAction.PASS
        self.violation(ctx, SafetyAction.HOLD, None, float("nan"), 0.0)
        return SafetyAction.HOLD
