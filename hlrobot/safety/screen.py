"""TorqueScreen: one compiled test that a torque command is clear of every limit, so the filter's
checks would all pass it untouched.

On the loop's usual command (Eq. 9's torque, well inside every limit) each of the eight checks
of :mod:`hlrobot.safety.checks` passes; finding that out in Python took ~16 us a cycle (~30 us
inside the loop). The screen asks the same questions in one C call (``_screen_kernel.c``)
against thresholds tightened by :data:`MARGIN` (relative), and the filter skips the checks only
when every answer is "clear": no value within the margin of a limit, every number finite and far
from overflow, the mode checkable and the robot's strategy, no re-seed pending. Everything else
goes through the checks, which stay the definition of what the filter does (tests hold the
filter with and without the screen to the same actions, commands and events).

Torque commands only (``JOINT_IMPEDANCE``): joint position commands are clamped relative to the
previous command, and those run the checks every cycle.
"""

from __future__ import annotations

import numpy as np

from hlrobot.safety.kinematics import FlangeKinematics
from hlrobot.safety.limits import SafetyLimits

try:
    from hlrobot.safety import _screen_kernel
except ImportError as exc:  # pragma: no cover - a broken install
    _screen_kernel = None
    SCREEN_IMPORT_ERROR = str(exc)
else:
    SCREEN_IMPORT_ERROR = ""

#: how far (relative, plus the same absolute) inside a limit a value must be for the screen to
#: call it clear; far above the rounding of the checks' arithmetic, far below anything physical
MARGIN = 1e-9


def _inside(limit: np.ndarray | float, upper: bool) -> np.ndarray:
    """The limit moved inside by the margin (an unbounded limit stays unbounded)."""
    x = np.asarray(limit, dtype=float)
    shift = MARGIN * (1.0 + np.abs(np.where(np.isfinite(x), x, 0.0)))
    return np.where(np.isfinite(x), x - shift if upper else x + shift, x)


def screen_thresholds(limits: SafetyLimits) -> np.ndarray:
    """The kernel's thresholds (6 n + 9 float64): q_hi, q_lo, 1 / (2 a_brake), qd_max, tau_max,
    rate_max (n each), workspace max, workspace min (3 each), the rest velocity [rad/s], the rest
    speed [m/s] and the EE speed limit [m/s], each limit tightened by the margin (rest speeds
    lowered: a joint moving slower than them is exempt from the braking and workspace checks)."""
    half_inv_a = 0.5 / np.asarray(limits.braking_decel_rad_s2, dtype=float)
    return np.ascontiguousarray(np.concatenate([
        _inside(limits.q_hi_rad, True), _inside(limits.q_lo_rad, False),
        half_inv_a * (1.0 + MARGIN),  # a longer braking distance: stops sooner counted near a limit
        _inside(limits.qd_max_rad_s, True), _inside(limits.tau_max_nm, True), _inside(limits.tau_rate_max_nm_s, True),
        _inside(limits.workspace_max_m, True), _inside(limits.workspace_min_m, False),
        _inside([limits.rest_velocity_rad_s, limits.rest_speed_m_s], True), _inside([limits.ee_speed_max_m_s], True),
    ]))


class TorqueScreen:
    """``clean(block, q, qd, kinematics, prev, dt)``: see the module docstring and ``_screen_kernel.c``."""

    def __init__(self, limits: SafetyLimits) -> None:
        if _screen_kernel is None:
            raise RuntimeError(f"the safety screen's kernel is not built ({SCREEN_IMPORT_ERROR}; reinstall with pip install -e .)")
        self.thresholds = screen_thresholds(limits)
        self.nq = limits.nq
        self._clean = _screen_kernel.clean

    def clean(self, block: np.ndarray, q: np.ndarray, qd: np.ndarray, kinematics: FlangeKinematics | None,
              prev: np.ndarray, dt_s: float) -> bool:
        """True when the command (its :attr:`~hlrobot.driver.command.Command.block`), the state
        and the checked frame (its :class:`FlangeKinematics` updated at this state; None without
        an arm model) are clear of every limit; then ``prev`` (q_rad, tau_nm of the command sent
        last) has been overwritten with this command's."""
        if kinematics is None:
            return self._clean(self.thresholds, block, q, qd, None, None, 0, prev, dt_s)
        return self._clean(self.thresholds, block, q, qd, kinematics.JwT, kinematics.p_m, kinematics.ncol, prev, dt_s)
