"""The KRC's controller between FRI and the drives: setpoints, command checks, hold, limits.

Per FRI cycle the server calls :meth:`KrcController.apply_command` (in CMD, with the newest
fresh command or None when the answer was missed), then :meth:`begin_cycle`, and for each physics
substep :meth:`servo_torque` and :meth:`monitor`, then :meth:`end_cycle`. The servo runs at the
physics rate: the FRI command is held (zero-order) over the substeps, as the KRC's own joint
controllers run faster than FRI.

Documented choices:

- MON (and after any CMD -> MON) the KRC holds ``hold_q`` (its own command, ``cmdJntPos``) with
  its joint position control, whatever the selected strategy; leaving CMD sets ``hold_q`` to the
  measured position (clamped into the soft limits), so the arm stops where it is.
- Joint position: ``jntPos`` is clamped into the soft limits; the setpoint moves towards it at
  most ``command_velocity_fraction`` of the datasheet velocity (``command_velocity_policy``
  "limit"), or a faster step is a limit violation ("stop"). The setpoint is interpolated
  linearly over the substeps. A missed answer is bridged by extrapolating the last step.
- Joint / Cartesian impedance: missed answers keep the last command (zero-order hold).
- Fields the latched cmdFlags do not cover take the KRC's own values: ``hold_q`` (or its flange
  pose), the default stiffness and damping, zero added torque / wrench. Flags of fields the
  active strategy does not use are ignored; JNTVEL and CARTVEL (unsupported by the KRC) are
  dropped and counted.
- Commanded values are clamped (stiffness to [0, max], damping to [0, 1], addJntTrq to the
  datasheet torque, addTcpFT to the configured bounds); a cartPos whose rotation is not
  orthonormal within 1e-3 is rejected and the previous one kept. Each case is counted.
- The final torque is saturated at the datasheet limits (counted per physics step, and the
  drive's warning bit set for the cycle).
- Limit monitor (CMD only): a joint beyond half the soft margin from its hard stop, or whose
  velocity one physics step ahead exceeds ``velocity_stop_fraction`` of the datasheet, is a limit
  violation: the server switches to MON. The responsible drive's error bit stays set until the
  arm has come to rest in MON (the emulator's stand-in for the operator's acknowledgement) or
  the next CMD entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from drivers.fri.constants import CmdFlag, ControlStrategy
from hlrobot.config.simulator import SimulatorConfig
from sim_server import control_laws as law
from sim_server.inbox import ReceivedCommand

STRATEGY_BY_NAME = {
    "joint_position": ControlStrategy.JOINT_POSITION,
    "cartesian_impedance": ControlStrategy.CARTESIAN_IMPEDANCE,
    "joint_impedance": ControlStrategy.JOINT_IMPEDANCE,
}
UNSUPPORTED_FLAGS = CmdFlag.JNTVEL | CmdFlag.CARTVEL
#: the command fields each strategy reads (flags for other fields are latched but ignored)
STRATEGY_FIELDS = {
    ControlStrategy.JOINT_POSITION: CmdFlag.JNTPOS,
    ControlStrategy.JOINT_IMPEDANCE: CmdFlag.JNTPOS | CmdFlag.JNTTRQ | CmdFlag.JNTSTIFF | CmdFlag.JNTDAMP,
    ControlStrategy.CARTESIAN_IMPEDANCE: CmdFlag.CARTPOS | CmdFlag.TCPFT | CmdFlag.CARTSTIFF | CmdFlag.CARTDAMP,
}
#: largest deviation of R^T R from I accepted in a commanded cartPos
ROTATION_TOLERANCE = 1e-3
_EYE34 = np.eye(4)[:3]
#: joint speed below which a held arm counts as at rest [rad/s]
_REST_RAD_S = 1e-3


@dataclass
class CommandCounters:
    """What the KRC did to the commands it received (for the summary)."""

    applied: int = 0
    extrapolated_cycles: int = 0
    flags_change_refused: int = 0
    unsupported_flags: int = 0
    strategy_change_refused: int = 0
    jnt_pos_clamped: int = 0
    jnt_stiffness_clamped: int = 0
    jnt_damping_clamped: int = 0
    add_jnt_trq_clamped: int = 0
    cart_pos_invalid: int = 0
    cart_stiffness_clamped: int = 0
    cart_damping_clamped: int = 0
    add_tcp_ft_clamped: int = 0
    velocity_limited_cycles: int = 0
    saturated_steps: int = 0
    hard_stop_cycles: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


def _clip(x: np.ndarray, lo: list[float], hi: list[float], out: np.ndarray) -> bool:
    """``out[:] = clip(x, lo, hi)`` (per-entry bounds as lists); True when anything was clipped.

    Plain floats: np.clip plus a comparison cost ~7 us on a 7-vector, this ~2.5 us.
    """
    v = x.tolist()
    c = [a if e < a else b if e > b else e for e, a, b in zip(v, lo, hi)]
    out[:] = c
    return c != v


def _bounds(lo, hi, n: int) -> tuple[list[float], list[float]]:
    """Per-entry bounds as lists of floats (for :func:`_clip`)."""
    return np.broadcast_to(lo, (n,)).astype(float).tolist(), np.broadcast_to(hi, (n,)).astype(float).tolist()


# plain ints: IntFlag arithmetic is slow on the per-cycle path
_JNTPOS, _JNTTRQ, _JNTSTIFF, _JNTDAMP = int(CmdFlag.JNTPOS), int(CmdFlag.JNTTRQ), int(CmdFlag.JNTSTIFF), int(CmdFlag.JNTDAMP)
_CARTPOS, _TCPFT, _CARTSTIFF, _CARTDAMP = int(CmdFlag.CARTPOS), int(CmdFlag.TCPFT), int(CmdFlag.CARTSTIFF), int(CmdFlag.CARTDAMP)
_UNSUPPORTED = int(UNSUPPORTED_FLAGS)


def _mask(flags: np.ndarray) -> int:
    return int(np.dot(flags, 1 << np.arange(flags.shape[0]))) if flags.any() else 0


class KrcController:
    def __init__(
        self,
        cfg: SimulatorConfig,
        q_min: np.ndarray,
        q_max: np.ndarray,
        qd_max: np.ndarray,
        tau_max: np.ndarray,
        flange_pose_base: Callable[[np.ndarray], np.ndarray],
        joint_names: list[str],
    ) -> None:
        self.cfg = cfg
        self.n = len(q_min)
        self.joint_names = joint_names
        margin = math.radians(cfg.soft_limit_margin_deg)
        self.q_soft_min, self.q_soft_max = q_min + margin, q_max - margin
        self.q_trip_min, self.q_trip_max = q_min + 0.5 * margin, q_max - 0.5 * margin
        self.qd_max = qd_max
        self.tau_max = tau_max
        self.qd_cmd_max = cfg.command_velocity_fraction * qd_max
        self.qd_stop = cfg.velocity_stop_fraction * qd_max
        self.cycle_s = cfg.cycle_s
        self.substeps = cfg.substeps
        self.omega = law.omega_of(cfg.position_bandwidth_hz)
        self.zeta = cfg.position_damping_ratio
        self._fk = flange_pose_base
        self.strategy = STRATEGY_BY_NAME[cfg.initial_strategy]
        self.commanding = False
        self.flags = CmdFlag.NONE  # latched at CMD entry
        self._flags_int = 0
        self._fields = 0  # the latched flags this strategy uses
        self.counters = CommandCounters()
        self.hold_q = np.asarray(cfg.q_initial_rad, dtype=float).copy()
        self._hold_T = self._fk(self.hold_q)
        # setpoints of the strategies (valid while commanding)
        n = self.n
        self.sp_q = self.hold_q.copy()  # joint position: interpolated setpoint at the cycle start
        self.target_q = self.hold_q.copy()  # jntPos after checks
        self._last_delta = np.zeros(n)
        self._cyc_start = self.hold_q.copy()
        self._cyc_step = np.zeros(n)
        self.k_j = np.full(n, cfg.default_joint_stiffness_nm_rad)
        self.d_j = np.full(n, cfg.default_joint_damping)
        self.tau_add = np.zeros(n)
        self.T_des = self._hold_T.copy()
        self.k_c = np.array(cfg.default_cart_stiffness, dtype=float)
        self.d_c = np.full(6, cfg.default_cart_damping)
        self.ft_add = np.zeros(6)  # FRI order [Fx Fy Fz Tz Ty Tx]
        self._k_max_c = np.array(cfg.max_cart_stiffness, dtype=float)
        self._ft_max = np.array([cfg.max_add_tcp_force_n] * 3 + [cfg.max_add_tcp_torque_nm] * 3)
        self._tmp = np.zeros(n)
        self._tmp6 = np.zeros(6)
        self._tmp34 = np.zeros((3, 4))
        self._tau = np.zeros(n)
        self._zeros = np.zeros(n)
        # reported to the remote and the summary
        self.error_bits = 0
        self.warning_bits = 0
        self.limit_event: str | None = None
        self.max_velocity_ratio = 0.0
        self.min_hard_stop_margin_rad = math.inf
        self._q_min, self._q_max = q_min, q_max
        self._tmp_mon = np.zeros(self.n)
        #: [q, qd, |qd + qacc dt|] at the physics step where the compiled kernel saw a limit violation
        self.trip_buffer = np.zeros(3 * self.n)
        # the per-cycle checks work on plain floats (numpy's per-call cost dominates at n = 7)
        self._q_min_l, self._q_max_l = q_min.tolist(), q_max.tolist()
        self._trip_lo, self._trip_hi = self.q_trip_min.tolist(), self.q_trip_max.tolist()
        self._qd_stop_l = self.qd_stop.tolist()
        self._tau_max_l = tau_max.tolist()
        self._inv_qd_max_l = (1.0 / qd_max).tolist()
        self._b_q = _bounds(self.q_soft_min, self.q_soft_max, n)
        self._b_k_j = _bounds(0.0, cfg.max_joint_stiffness_nm_rad, n)
        self._b_unit_j = _bounds(0.0, 1.0, n)
        self._b_tau = _bounds(-tau_max, tau_max, n)
        self._b_k_c = _bounds(0.0, self._k_max_c, 6)
        self._b_unit_c = _bounds(0.0, 1.0, 6)
        self._b_ft = _bounds(-self._ft_max, self._ft_max, 6)

    # ---- strategy and interface transitions -----------------------------------------------------
    def select_strategy(self, strategy: ControlStrategy) -> bool:
        """Change the strategy (MON only); returns whether it changed."""
        if strategy == self.strategy:
            return False
        if self.commanding:
            self.counters.strategy_change_refused += 1
            return False
        self.strategy = strategy
        return True

    def start_blocked(self, q: np.ndarray) -> str | None:
        """Why CMD cannot be entered now, or None."""
        out = (q < self.q_trip_min) | (q > self.q_trip_max)
        if out.any():
            return f"{self.joint_names[int(np.argmax(out))]} outside its soft limits"
        return None

    def enter_cmd(self, cmd: ReceivedCommand | None) -> None:
        """MON -> CMD: latch cmdFlags, start every setpoint at the KRC's own command (bumpless)."""
        flags = cmd.flags if cmd is not None else 0
        if flags & _UNSUPPORTED:
            self.counters.unsupported_flags += 1
        self.flags = CmdFlag(flags & ~_UNSUPPORTED & 0xFFFFFFFF)
        self._flags_int = int(self.flags)
        self._fields = self._flags_int & int(STRATEGY_FIELDS[self.strategy])
        self.commanding = True
        self.error_bits = 0
        self.limit_event = None
        self.sp_q[:] = self.hold_q
        self.target_q[:] = self.hold_q
        self._cyc_start[:] = self.hold_q
        self._cyc_step[:] = 0.0
        self._last_delta[:] = 0.0
        self.k_j[:] = self.cfg.default_joint_stiffness_nm_rad
        self.d_j[:] = self.cfg.default_joint_damping
        self.tau_add[:] = 0.0
        self.T_des[:] = self._hold_T
        self.k_c[:] = self.cfg.default_cart_stiffness
        self.d_c[:] = self.cfg.default_cart_damping
        self.ft_add[:] = 0.0
        if cmd is not None:
            self.apply_command(cmd)

    def leave_cmd(self, q_msr: np.ndarray) -> None:
        """CMD -> MON: hold where the arm is (inside the soft limits), zero velocity."""
        self.commanding = False
        np.clip(q_msr, self.q_soft_min, self.q_soft_max, out=self.hold_q)
        self._hold_T = self._fk(self.hold_q)

    # ---- commands --------------------------------------------------------------------------------
    def apply_command(self, cmd: ReceivedCommand | None) -> None:
        """Take the cycle's command (None: the answer was missed) into the setpoints."""
        c = self.counters
        if cmd is None:
            if self.strategy is ControlStrategy.JOINT_POSITION and self._last_delta.any():
                c.extrapolated_cycles += 1
                self.target_q += self._last_delta
                np.clip(self.target_q, self.q_soft_min, self.q_soft_max, out=self.target_q)
            return
        c.applied += 1
        if (cmd.flags & ~_UNSUPPORTED) != self._flags_int:
            c.flags_change_refused += 1
        f = self._fields
        if f & _JNTPOS:
            prev = self._tmp
            prev[:] = self.target_q
            if _clip(cmd.jnt_pos, *self._b_q, self.target_q):
                c.jnt_pos_clamped += 1
            np.subtract(self.target_q, prev, out=self._last_delta)
        if f & _JNTSTIFF and _clip(cmd.jnt_stiffness, *self._b_k_j, self.k_j):
            c.jnt_stiffness_clamped += 1
        if f & _JNTDAMP and _clip(cmd.jnt_damping, *self._b_unit_j, self.d_j):
            c.jnt_damping_clamped += 1
        if f & _JNTTRQ and _clip(cmd.add_jnt_trq, *self._b_tau, self.tau_add):
            c.add_jnt_trq_clamped += 1
        if f & _CARTPOS:
            self._take_cart_pos(cmd.cart_pos)
        if f & _CARTSTIFF and _clip(cmd.cart_stiffness, *self._b_k_c, self.k_c):
            c.cart_stiffness_clamped += 1
        if f & _CARTDAMP and _clip(cmd.cart_damping, *self._b_unit_c, self.d_c):
            c.cart_damping_clamped += 1
        if f & _TCPFT and _clip(cmd.add_tcp_ft, *self._b_ft, self.ft_add):
            c.add_tcp_ft_clamped += 1

    def _take_cart_pos(self, frame: np.ndarray) -> None:
        R = frame[:, :3]
        if np.abs(R.T @ R - np.eye(3)).max() > ROTATION_TOLERANCE or np.linalg.det(R) <= 0.0:
            self.counters.cart_pos_invalid += 1
            return
        U, _, Vt = np.linalg.svd(R)  # nearest rotation: float32 rounding removed
        self.T_des[:3, :3] = U @ Vt
        self.T_des[:3, 3] = frame[:, 3]

    # ---- one cycle -------------------------------------------------------------------------------
    def begin_cycle(self) -> None:
        self.warning_bits = 0
        if not (self.commanding and self.strategy is ControlStrategy.JOINT_POSITION):
            return
        step = self._cyc_step
        np.subtract(self.target_q, self.sp_q, out=step)
        max_step = self.qd_cmd_max * self.cycle_s
        too_fast = np.abs(step) > max_step * (1.0 + 1e-6)
        if too_fast.any():
            self.counters.velocity_limited_cycles += 1
            self.warning_bits |= _mask(too_fast)
            if self.cfg.command_velocity_policy == "stop" and self.limit_event is None:
                j = int(np.argmax(too_fast))
                self.limit_event = f"commanded velocity of {self.joint_names[j]} above {self.qd_cmd_max[j]:.2f} rad/s"
                self.error_bits |= 1 << j
            np.clip(step, -max_step, max_step, out=step)
        self._cyc_start[:] = self.sp_q

    def servo_torque(self, s: law.ArmSnapshot, substep: int) -> np.ndarray:
        """Drive torque for one physics step (saturated; valid until the next call)."""
        tau = self._tau
        if not self.commanding:
            law.joint_position_torque(s, self.hold_q, self._zeros, self.omega, self.zeta, out=tau)
        elif self.strategy is ControlStrategy.JOINT_POSITION:
            a = (substep + 1) / self.substeps
            q_des = self._tmp
            np.multiply(self._cyc_step, a, out=q_des)
            q_des += self._cyc_start
            law.joint_position_torque(s, q_des, self._cyc_step / self.cycle_s, self.omega, self.zeta, out=tau)
        elif self.strategy is ControlStrategy.JOINT_IMPEDANCE:
            f_dyn = law.dynamics_compensation(s, self.cfg.dynamics_compensation)
            law.joint_impedance_torque(s, self.target_q, self.k_j, self.d_j, self.tau_add, f_dyn, out=tau)
        else:
            f_dyn = law.dynamics_compensation(s, self.cfg.dynamics_compensation)
            law.cartesian_impedance_torque(s, self.T_des, self.k_c, self.d_c, self.ft_add, f_dyn, self.cfg.cart_nullspace_damping_nms_rad, out=tau)
        sat = law.saturate(tau, self._tau_max_l)
        if sat:
            self.counters.saturated_steps += 1
            self.warning_bits |= sat
        return tau

    def monitor(self, q: np.ndarray, qd: np.ndarray, qacc: np.ndarray, dt_s: float) -> None:
        """Limit checks after one physics step (plain floats: it runs at the physics rate, and a
        numpy call costs more than the whole loop over 7 joints)."""
        v = qd.tolist()
        ratio = max([abs(x) * w for x, w in zip(v, self._inv_qd_max_l)])
        if ratio > self.max_velocity_ratio:
            self.max_velocity_ratio = ratio
        if not self.commanding or self.limit_event is not None:
            return
        for qj, vj, aj, stop, lo, hi in zip(q.tolist(), v, qacc.tolist(), self._qd_stop_l, self._trip_lo, self._trip_hi):
            if abs(aj * dt_s + vj) > stop or qj < lo or qj > hi:
                ahead = self._tmp_mon
                np.multiply(qacc, dt_s, out=ahead)
                ahead += qd
                np.abs(ahead, out=ahead)
                self._name_limit_event(q, qd, ahead)
                return

    @property
    def checking_limits(self) -> bool:
        """Whether the limit monitor is armed (CMD, no violation pending)."""
        return self.commanding and self.limit_event is None

    def book_kernel_cycle(self, saturated_steps: int, saturation_mask: int, velocity_ratio: float, trip_joint: int) -> None:
        """What :meth:`servo_torque` and :meth:`monitor` book, for a cycle the compiled kernel ran."""
        if saturated_steps:
            self.counters.saturated_steps += saturated_steps
            self.warning_bits |= saturation_mask
        if velocity_ratio > self.max_velocity_ratio:
            self.max_velocity_ratio = velocity_ratio
        if trip_joint >= 0:
            n, t = self.n, self.trip_buffer
            self._name_limit_event(t[:n], t[n : 2 * n], t[2 * n :])

    def _name_limit_event(self, q: np.ndarray, qd: np.ndarray, ahead: np.ndarray) -> None:
        out = (q < self.q_trip_min) | (q > self.q_trip_max)
        if out.any():
            j = int(np.argmax(out))
            self.limit_event = f"{self.joint_names[j]} position {q[j]:+.3f} rad beyond its soft limit"
        else:
            j = int(np.argmax(ahead > self.qd_stop))
            self.limit_event = f"{self.joint_names[j]} velocity {qd[j]:+.2f} rad/s reaching {self.qd_stop[j]:.2f} rad/s"
        self.error_bits |= 1 << j

    def end_of_cycle_checks(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Hard-stop statistics (sampled once per cycle); errors clear once the hold is at rest."""
        if self.error_bits and not self.commanding and max(map(abs, qd.tolist())) < _REST_RAD_S:
            self.error_bits = 0
        margin = min([min(x - lo, hi - x) for x, lo, hi in zip(q.tolist(), self._q_min_l, self._q_max_l)])
        if margin < self.min_hard_stop_margin_rad:
            self.min_hard_stop_margin_rad = margin
        if margin <= 0.0:
            self.counters.hard_stop_cycles += 1

    def end_cycle(self) -> None:
        if self.commanding and self.strategy is ControlStrategy.JOINT_POSITION:
            self.sp_q += self._cyc_step

    def take_limit_event(self) -> str | None:
        ev, self.limit_event = self.limit_event, None
        return ev

    # ---- what the measurement reports ----------------------------------------------------------------
    def fri_offset(self, out: np.ndarray) -> np.ndarray:
        """cmdJntPosFriOffset: the FRI setpoint minus the KRC's own command (0 when not commanding)."""
        if not self.commanding or self.strategy is ControlStrategy.CARTESIAN_IMPEDANCE:
            out[:] = 0.0
        elif self.strategy is ControlStrategy.JOINT_POSITION:
            np.subtract(self.sp_q, self.hold_q, out=out)
        else:
            np.subtract(self.target_q, self.hold_q, out=out)
        return out

    @property
    def hold_pose_base(self) -> np.ndarray:
        """cmdCartPos: flange pose of ``hold_q`` in the base frame."""
        return self._hold_T

    def cart_fri_offset(self, out: np.ndarray) -> np.ndarray:
        """cmdCartPosFriOffset (4x4): inv(cmdCartPos) @ commanded pose; identity when not Cartesian CMD."""
        if self.commanding and self.strategy is ControlStrategy.CARTESIAN_IMPEDANCE:
            R0, p0 = self._hold_T[:3, :3], self._hold_T[:3, 3]
            out[:3, :3] = R0.T @ self.T_des[:3, :3]
            out[:3, 3] = R0.T @ (self.T_des[:3, 3] - p0)
        else:
            out[:3, :] = _EYE34
        return out
