"""FRI wire fields <-> hlrobot's RobotState / Command (axis orders, frames, units). No allocation.

Axis orders:

- jacobian rows on the wire: X Y Z RZ RY RX; ``RobotState.jacobian_base``: [vx vy vz wx wy wz].
- estExtTcpFT / addTcpFT on the wire: [Fx Fy Fz Tz Ty Tx]; hlrobot: [Fx Fy Fz Tx Ty Tz].
- cartStiffness / cartDamping on the wire: [x y z A B C] with A, B, C about z, y, x; hlrobot's
  ``Command.cart_stiffness`` / ``cart_damping``: [x y z rot_x rot_y rot_z] like ``ft_base``.

In every case the wire's last three entries are the reverse of hlrobot's, so one slice
(``[5:2:-1]``) converts both ways.

Frames: msrCartPos / cmdCartPos / cartPos are 3x4 row-major [R | p]; hlrobot uses 4x4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import struct

from drivers.fri.codec import (
    INTF_ROBOT_SCALARS,
    INTF_ROBOT_SCALARS_OFFSET,
    MSR_DATA_DTYPE,
    MSR_DATA_FLOATS,
    SC_CONTROL,
    SC_ERROR,
    SC_MSR_SAMPLE_TIME,
    SC_POWER,
    SC_QUALITY,
    SC_STATE,
    SC_TIMESTAMP,
    SC_WARNING,
    CommandView,
    MeasurementView,
    field_layout,
)
from drivers.fri.constants import COMMAND_SIZE, NUM_JOINTS, ControlStrategy
from hlrobot.driver.command import Command
from hlrobot.driver.state import STATE_ARRAYS, InterfaceMode, LinkQuality, RobotState, state_block_layout

_U16 = struct.Struct("<H")
_REV = slice(5, 2, -1)  # wire rotational part [z y x] <-> hlrobot [x y z]
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_MODES = tuple(InterfaceMode)  # index = intf.state (bounded by check_measurement)
_QUALITIES = tuple(LinkQuality)  # index = intf.quality
_CMD_FIELDS_START = 144  # cmd.jntPos, right after cmd.cmdFlags
_ZERO_CMD_FIELDS = bytes(COMMAND_SIZE - _CMD_FIELDS_START)


@dataclass(frozen=True)
class HoldGains:
    """Impedance of a safe hold; ``cart_stiffness``/``cart_damping`` in hlrobot order [x y z rx ry rz]."""

    joint_stiffness_nm_rad: float
    joint_damping: float
    cart_stiffness: tuple[float, float, float, float, float, float]  # [N/m x3, Nm/rad x3]
    cart_damping: float


def unpack_intf_robot(view: MeasurementView) -> tuple:
    """``(timestamp, state, quality, msrT, cmdT, safetyLimits, answerRate, latency, jitter,
    missRate, missCounter, power, control, error, warning)`` in one struct call."""
    return INTF_ROBOT_SCALARS.unpack_from(view.buffer, INTF_ROBOT_SCALARS_OFFSET)


def _wire_index() -> tuple[np.ndarray, slice, slice]:
    """Where each entry of the measured part of RobotState.block comes from in the wire's data
    section (float32[175], then the constants 0 and 1): axis reorderings, and the last row of
    T_base_flange, are in the index. Also the slices of q_cmd_rad (in the block) and of
    cmdJntPosFriOffset (in the wire), which are added after the gather."""
    wire = {name.split(".")[-1]: off // 4 for name, (off, _) in field_layout(MSR_DATA_DTYPE).items()}
    zero, one = MSR_DATA_FLOATS, MSR_DATA_FLOATS + 1
    n = NUM_JOINTS
    rows = [0, 1, 2, 5, 4, 3]  # hlrobot [v; wx wy wz] <- wire X Y Z RZ RY RX (the same list maps FT)
    src = {
        "q_rad": [wire["msrJntPos"] + i for i in range(n)],
        "q_cmd_rad": [wire["cmdJntPos"] + i for i in range(n)],
        "tau_msr_nm": [wire["msrJntTrq"] + i for i in range(n)],
        "tau_ext_nm": [wire["estExtJntTrq"] + i for i in range(n)],
        "ft_ext_base": [wire["estExtTcpFT"] + r for r in rows],
        "T_base_flange": [wire["msrCartPos"] + i for i in range(12)] + [zero, zero, zero, one],
        "jacobian_base": [wire["jacobian"] + r * n + j for r in rows for j in range(n)],
        "mass_matrix": [wire["massMatrix"] + i for i in range(n * n)],
        "gravity_nm": [wire["gravity"] + i for i in range(n)],
    }
    layout = state_block_layout(n)
    index: list[int] = []
    for name, _ in STATE_ARRAYS:
        if name in src:
            off, shape = layout[name]
            assert off == len(index) and len(src[name]) == int(np.prod(shape)), name
            index += src[name]
    q_cmd_off = layout["q_cmd_rad"][0]
    return np.array(index, dtype=np.intp), slice(q_cmd_off, q_cmd_off + n), slice(wire["cmdJntPosFriOffset"], wire["cmdJntPosFriOffset"] + n)


_WIRE_INDEX, _Q_CMD_IN_BLOCK, _Q_OFFSET_IN_WIRE = _wire_index()
#: the measured part of RobotState.block (everything before qd_rad_s)
MEASURED_FLOATS = len(_WIRE_INDEX)


class MeasurementDecoder:
    """Fills a RobotState from a validated measurement: one float32 -> float64 conversion of the
    data section, one gather (with the axis reorderings) into ``state.block``, one add for
    ``q_cmd_rad = cmdJntPos + cmdJntPosFriOffset`` (summed in float64)."""

    def __init__(self) -> None:
        self._src = np.zeros(MSR_DATA_FLOATS + 2)
        self._src[MSR_DATA_FLOATS + 1] = 1.0
        self._wire64 = self._src[:MSR_DATA_FLOATS]
        self._offset64 = self._src[_Q_OFFSET_IN_WIRE]

    def decode(self, view: MeasurementView, scalars: tuple, state: RobotState) -> None:
        """Fill ``state`` (not ``qd_rad_s`` and ``t_recv_ns``: the driver's)."""
        state.seq = _U16.unpack_from(view.buffer, 0)[0]
        state.t_s = scalars[SC_TIMESTAMP]
        state.mode = _MODES[scalars[SC_STATE]]
        state.quality = _QUALITIES[scalars[SC_QUALITY]]
        state.cycle_s = scalars[SC_MSR_SAMPLE_TIME]
        state.power_on = scalars[SC_POWER] != 0
        state.strategy = scalars[SC_CONTROL]
        state.error_bits = scalars[SC_ERROR]
        state.warning_bits = scalars[SC_WARNING]
        np.copyto(self._wire64, view.data_floats)
        measured = state.block[:MEASURED_FLOATS]
        self._src.take(_WIRE_INDEX, out=measured, mode="clip")
        q_cmd = measured[_Q_CMD_IN_BLOCK]
        np.add(q_cmd, self._offset64, out=q_cmd)


_DECODER = MeasurementDecoder()


def measurement_to_state(view: MeasurementView, scalars: tuple, state: RobotState) -> None:
    """Fill ``state`` from a validated measurement (not ``qd_rad_s`` and ``t_recv_ns``: the
    driver's). One shared :class:`MeasurementDecoder`: a driver keeps its own."""
    _DECODER.decode(view, scalars, state)


def clear_command(out: CommandView) -> None:
    """Zero every field after cmdFlags (done when the strategy changes, so no stale field lingers)."""
    memoryview(out.buffer)[_CMD_FIELDS_START:COMMAND_SIZE] = _ZERO_CMD_FIELDS


def encode_command(cmd: Command, strategy: ControlStrategy, out: CommandView) -> None:
    """Write the fields of ``strategy`` from ``cmd`` (the caller checked ``cmd.mode == strategy``)."""
    if strategy is ControlStrategy.JOINT_IMPEDANCE:
        out.jnt_pos[:] = cmd.q_rad
        out.add_jnt_trq[:] = cmd.tau_nm
        out.jnt_stiffness[:] = cmd.joint_stiffness
        out.jnt_damping[:] = cmd.joint_damping
    elif strategy is ControlStrategy.JOINT_POSITION:
        out.jnt_pos[:] = cmd.q_rad
    elif strategy is ControlStrategy.CARTESIAN_IMPEDANCE:
        out.cart_pos[:] = cmd.T_base_ee[:3]
        _to_wire6(cmd.ft_base, out.add_tcp_ft)
        _to_wire6(cmd.cart_stiffness, out.cart_stiffness)
        _to_wire6(cmd.cart_damping, out.cart_damping)


def encode_mirror(view: MeasurementView, strategy: ControlStrategy, hold: HoldGains, out: CommandView) -> None:
    """The bumpless answer in MON: the KRC's own command (``cmdJntPos + cmdJntPosFriOffset``).

    Stiffness/damping are the hold gains and added torques/forces zero, so whatever the KRC
    latches at the switch to CMD is a safe hold at its own commanded pose.
    """
    np.add(view.cmd_jnt_pos, view.cmd_jnt_pos_fri_offset, out=out.jnt_pos)
    _mirror_cart_pos(view, out.cart_pos)
    _hold_gains(strategy, hold, out)


def encode_hold(view: MeasurementView, strategy: ControlStrategy, hold: HoldGains, out: CommandView) -> None:
    """A safe hold at the measured pose in ``strategy`` (answer to a bad or mismatched command)."""
    out.jnt_pos[:] = view.msr_jnt_pos
    out.cart_pos[:] = view.msr_cart_pos
    _hold_gains(strategy, hold, out)


def hold_into_command(state: RobotState, strategy: ControlStrategy, hold: HoldGains, cmd: Command) -> None:
    """:meth:`encode_hold` expressed as an hlrobot :class:`Command` (for the runtime's safety layer)."""
    if strategy is not ControlStrategy.OTHER:
        cmd.mode = strategy  # CommandMode and ControlStrategy share values
    cmd.q_rad[:] = state.q_rad
    cmd.tau_nm[:] = 0.0
    cmd.ft_base[:] = 0.0
    cmd.T_base_ee[:] = state.T_base_flange
    cmd.joint_stiffness[:] = hold.joint_stiffness_nm_rad
    cmd.joint_damping[:] = hold.joint_damping
    cmd.cart_stiffness[:] = hold.cart_stiffness
    cmd.cart_damping[:] = hold.cart_damping


def _hold_gains(strategy: ControlStrategy, hold: HoldGains, out: CommandView) -> None:
    out.add_jnt_trq[:] = 0.0
    out.add_tcp_ft[:] = 0.0
    if strategy is ControlStrategy.JOINT_IMPEDANCE:
        out.jnt_stiffness[:] = hold.joint_stiffness_nm_rad
        out.jnt_damping[:] = hold.joint_damping
    elif strategy is ControlStrategy.CARTESIAN_IMPEDANCE:
        out.cart_stiffness[:3] = hold.cart_stiffness[:3]
        out.cart_stiffness[3:] = hold.cart_stiffness[_REV]
        out.cart_damping[:] = hold.cart_damping


def _to_wire6(src: np.ndarray, dst: np.ndarray) -> None:
    dst[:3] = src[:3]
    dst[3:] = src[_REV]


def _mirror_cart_pos(view: MeasurementView, out: np.ndarray) -> None:
    """cmdCartPos combined with cmdCartPosFriOffset.

    The spec defines the bumpless mirror for joints only. An all-zero offset is taken as "no
    offset"; otherwise the offset is read as a homogeneous frame applied after the KRC's own
    command (T_cmd @ T_offset), which is also right for an identity offset.
    """
    off = view.cmd_cart_pos_fri_offset
    if not off[:, :3].any():
        out[:] = view.cmd_cart_pos
        return
    cmd = view.cmd_cart_pos
    # [R1 p1] @ [R2 p2] = [R1 R2 | R1 p2 + p1]; small 3x3 products, only in MON.
    out[:, :3] = cmd[:, :3] @ off[:, :3]
    out[:, 3] = cmd[:, :3] @ off[:, 3] + cmd[:, 3]
