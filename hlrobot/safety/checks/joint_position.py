"""JOINT_POSITION: stay inside the joint range shrunk by the margin, aware of the braking distance.

Braking distance per joint: d = qd^2 / (2 a_brake). Torque commands: if a joint moving towards a
limit (faster than the rest velocity) would stop beyond the margin-shrunk limit, i.e.
q + sign(qd) d is outside [q_min + margin, q_max - margin], the command is replaced by a hold.
A joint at rest outside that range is not a violation by itself (the hold keeps it there and a
controller may pull it back); moving further out is. Joint impedance commands with stiffness on
a joint also get that joint's setpoint clamped into the range.

Joint position commands: the setpoint is clamped into the range, and its step towards a limit is
capped at the velocity from which it could still brake at a_brake before the limit,
sqrt(2 a_brake (limit - q_prev)) [rad/s]. Event value: the stopping position or the setpoint [rad].
"""

from __future__ import annotations

import math

from hlrobot.driver.command import Command
from hlrobot.safety.checks.base import Check, CycleContext
from hlrobot.safety.events import SafetyAction, SafetyCheck


class JointPositionCheck(Check):
    kind = SafetyCheck.JOINT_POSITION
    unit = "rad"

    def __init__(self, limits, log) -> None:
        super().__init__(limits, log)
        self._lo = limits.q_lo_rad.tolist()
        self._hi = limits.q_hi_rad.tolist()
        self._half_inv_a = (0.5 / limits.braking_decel_rad_s2).tolist()
        self._two_a = (2.0 * limits.braking_decel_rad_s2).tolist()
        self._rest = limits.rest_velocity_rad_s
        self._vmax = limits.qd_max_rad_s.tolist()

    def apply(self, ctx: CycleContext, command: Command) -> SafetyAction:
        if ctx.position_mode:
            return self._position_command(ctx, command)
        lo, hi, rest, held = self._lo, self._hi, self._rest, False
        for j, (qj, vj, k) in enumerate(zip(ctx.q, ctx.qd, self._half_inv_a)):
            stop = qj + vj * abs(vj) * k
            if vj > rest and stop > hi[j]:
                self.violation(ctx, SafetyAction.HOLD, j, stop, hi[j])
                held = True
            elif vj < -rest and stop < lo[j]:
                self.violation(ctx, SafetyAction.HOLD, j, stop, lo[j])
                held = True
        if held:
            return SafetyAction.HOLD
        return self._clamp_stiff_setpoints(ctx, command)

    def _clamp_stiff_setpoints(self, ctx: CycleContext, command: Command) -> SafetyAction:
        action, lo, hi, q = SafetyAction.PASS, self._lo, self._hi, command.q_rad
        stiffness = command.joint_stiffness.tolist()
        if max(stiffness) <= 0.0:  # a pure torque command (Eq. 9 on FRI): no spring to clamp
            return action
        for j, (qj, kj) in enumerate(zip(q.tolist(), stiffness)):
            if kj > 0.0 and not lo[j] <= qj <= hi[j]:
                lim = hi[j] if qj > hi[j] else lo[j]
                self.violation(ctx, SafetyAction.CLAMPED, j, qj, lim)
                q[j] = lim
                action = SafetyAction.CLAMPED
        return action

    def _position_command(self, ctx: CycleContext, command: Command) -> SafetyAction:
        action, lo, hi, dt, q, vmax = SafetyAction.PASS, self._lo, self._hi, ctx.dt_s, command.q_rad, self._vmax
        for j, (qj, pj, a2) in enumerate(zip(q.tolist(), ctx.prev_q_cmd_rad.tolist(), self._two_a)):
            target = qj
            if target > hi[j]:
                self.violation(ctx, SafetyAction.CLAMPED, j, target, hi[j])
                target = hi[j]
            elif target < lo[j]:
                self.violation(ctx, SafetyAction.CLAMPED, j, target, lo[j])
                target = lo[j]
            # braking-aware step: approach a limit no faster than one could still stop before it
            # (only where that is slower than the velocity limit, which JOINT_VELOCITY enforces)
            if target > pj:
                v_brake = math.sqrt(a2 * max(hi[j] - pj, 0.0))
                top = pj + v_brake * dt
                if v_brake < vmax[j] and target > top:
                    self.violation(ctx, SafetyAction.CLAMPED, j, target, top)
                    target = top
            elif target < pj:
                v_brake = math.sqrt(a2 * max(pj - lo[j], 0.0))
                bottom = pj - v_brake * dt
                if v_brake < vmax[j] and target < bottom:
                    self.violation(ctx, SafetyAction.CLAMPED, j, target, bottom)
                    target = bottom
            if target != qj:
                q[j] = target
                action = SafetyAction.CLAMPED
        return action
