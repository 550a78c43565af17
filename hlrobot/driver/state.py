"""RobotState: what a driver reports each cycle, in preallocated arrays written in place."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np


class InterfaceMode(IntEnum):
    """The robot controller's interface state (FRI: OFF / MON / CMD)."""

    OFF = 0
    MONITOR = 1  # robot streams state, commands are not applied
    COMMAND = 2  # the remote's commands drive the robot


class LinkQuality(IntEnum):
    """Link quality as the robot controller rates it (FRI's four levels)."""

    UNACCEPTABLE = 0
    BAD = 1
    OK = 2
    PERFECT = 3


def _z(*shape: int) -> np.ndarray:
    return np.zeros(shape)


#: the array fields of a RobotState in the order of its backing block; shapes in terms of nq
STATE_ARRAYS: tuple[tuple[str, str], ...] = (
    ("q_rad", "n"), ("q_cmd_rad", "n"), ("tau_msr_nm", "n"), ("tau_ext_nm", "n"), ("ft_ext_base", "6"),
    ("T_base_flange", "4x4"), ("jacobian_base", "6xn"), ("mass_matrix", "nxn"), ("gravity_nm", "n"), ("qd_rad_s", "n"),
)


def _shape(spec: str, n: int) -> tuple[int, ...]:
    return tuple(n if d == "n" else int(d) for d in spec.split("x"))


def state_block_layout(nq: int) -> dict[str, tuple[int, tuple[int, ...]]]:
    """``{field: (offset, shape)}`` of the arrays in :attr:`RobotState.block` (float64, C order)."""
    out, i = {}, 0
    for name, spec in STATE_ARRAYS:
        shape = _shape(spec, nq)
        out[name] = (i, shape)
        i += int(np.prod(shape))
    return out


@dataclass(eq=False)
class RobotState:
    """One measurement. Arrays are allocated once; drivers overwrite them in place.

    Every array field is a view into one contiguous float64 :attr:`block`, in the order of
    :data:`STATE_ARRAYS` (:func:`state_block_layout` gives the offsets), so a driver can fill all
    of them with one gather from its wire format and a copy is one block copy. The measured fields
    come first and ``qd_rad_s`` (estimated by the driver) last.

    Frames: ``T_base_flange`` and ``jacobian_base`` are in the robot base frame as the robot
    controller reports them; ``jacobian_base`` rows are [vx vy vz wx wy wz] (drivers reorder
    the wire format). Controllers that work in the world frame use hlrobot's own model.
    """

    nq: int = 7
    t_s: float = 0.0  # robot controller time [s], float64 (drivers remove wire rounding, e.g. FRI's float32)
    t_recv_ns: int = 0  # host monotonic receive time [ns] (time.monotonic_ns)
    seq: int = 0  # robot's send sequence counter
    mode: InterfaceMode = InterfaceMode.OFF
    quality: LinkQuality = LinkQuality.UNACCEPTABLE
    strategy: int = 0  # active control strategy (CommandMode value, 0 = other)
    cycle_s: float = 0.001  # robot's measurement period [s]
    power_on: bool = False
    error_bits: int = 0
    warning_bits: int = 0
    q_rad: np.ndarray = field(init=False)  # [rad]
    qd_rad_s: np.ndarray = field(init=False)  # [rad/s], estimated by the driver
    q_cmd_rad: np.ndarray = field(init=False)  # [rad], robot's own commanded position
    tau_msr_nm: np.ndarray = field(init=False)  # [Nm]
    tau_ext_nm: np.ndarray = field(init=False)  # [Nm]
    ft_ext_base: np.ndarray = field(init=False)  # [Fx Fy Fz Tx Ty Tz] at the TCP, base frame [N, Nm]
    T_base_flange: np.ndarray = field(init=False)
    jacobian_base: np.ndarray = field(init=False)
    mass_matrix: np.ndarray = field(init=False)  # [kg m^2]
    gravity_nm: np.ndarray = field(init=False)  # [Nm]
    block: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        layout = state_block_layout(self.nq)
        size = sum(int(np.prod(shape)) for _, shape in layout.values())
        self.block = np.zeros(size)
        for name, (offset, shape) in layout.items():
            setattr(self, name, self.block[offset : offset + int(np.prod(shape))].reshape(shape))
        self.T_base_flange[:] = np.eye(4)

    def copy_from(self, other: "RobotState") -> None:
        """Overwrite this state with ``other`` without allocating."""
        for k in ("t_s", "t_recv_ns", "seq", "mode", "quality", "strategy", "cycle_s", "power_on", "error_bits", "warning_bits"):
            setattr(self, k, getattr(other, k))
        self.block[:] = other.block

    def is_finite(self) -> bool:
        """True when the fields a controller uses are all finite."""
        return bool(
            np.isfinite(self.q_rad).all() and np.isfinite(self.qd_rad_s).all() and np.isfinite(self.tau_msr_nm).all()
            and np.isfinite(self.q_cmd_rad).all()
        )
