"""Command: what a controller asks of the robot each cycle (preallocated, filled in place)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import math

import numpy as np

_add_reduce = np.add.reduce


class CommandMode(IntEnum):
    """How the robot controller interprets a command; values equal FRI's ``robot.control``."""

    JOINT_POSITION = 1  # q_cmd = q_rad
    CARTESIAN_IMPEDANCE = 2  # tau = J^T (K_c (x_cmd - x) + ft) + D + dynamics
    JOINT_IMPEDANCE = 3  # tau = K (q_rad - q) + D + dynamics + tau_nm


#: the array fields of a Command in the order of its backing block; shapes in terms of nq
COMMAND_ARRAYS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("q_rad", ("n",)), ("tau_nm", ("n",)), ("joint_stiffness", ("n",)), ("joint_damping", ("n",)),
    ("T_base_ee", ("4", "4")), ("cart_stiffness", ("6",)), ("cart_damping", ("6",)), ("ft_base", ("6",)),
)


@dataclass(eq=False)
class Command:
    """One command. Which fields matter depends on ``mode`` (see :class:`CommandMode`).

    ``joint_damping`` and ``cart_damping`` are normalized damping ratios (0..1) as the KRC
    takes them. ``T_base_ee`` is the commanded Cartesian pose in the base frame. Every array is a
    view into one contiguous float64 :attr:`block` (order: :data:`COMMAND_ARRAYS`), so checking or
    copying a whole command is one array operation. Arrays given to the constructor are copied in.
    """

    mode: CommandMode = CommandMode.JOINT_IMPEDANCE
    nq: int = 7
    q_rad: np.ndarray = field(default=None)  # type: ignore[assignment]
    tau_nm: np.ndarray = field(default=None)  # type: ignore[assignment]
    joint_stiffness: np.ndarray = field(default=None)  # type: ignore[assignment]  # [Nm/rad]
    joint_damping: np.ndarray = field(default=None)  # type: ignore[assignment]  # normalized
    T_base_ee: np.ndarray = field(default=None)  # type: ignore[assignment]
    cart_stiffness: np.ndarray = field(default=None)  # type: ignore[assignment]  # [x y z rot_x rot_y rot_z]: N/m x3, Nm/rad x3
    cart_damping: np.ndarray = field(default=None)  # type: ignore[assignment]  # normalized, same order as cart_stiffness
    ft_base: np.ndarray = field(default=None)  # type: ignore[assignment]  # [Fx Fy Fz Tx Ty Tz] added at the TCP
    block: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = self.nq
        shapes = [(name, tuple(n if d == "n" else int(d) for d in spec)) for name, spec in COMMAND_ARRAYS]
        self.block = np.zeros(sum(int(np.prod(shape)) for _, shape in shapes))
        i = 0
        for name, shape in shapes:
            size = int(np.prod(shape))
            view = self.block[i : i + size].reshape(shape)
            given = getattr(self, name)
            if given is not None:
                view[...] = given
            elif name == "T_base_ee":
                view[...] = np.eye(4)
            setattr(self, name, view)
            i += size

    def copy_from(self, other: "Command") -> None:
        """Overwrite this command with ``other`` without allocating."""
        self.mode = other.mode
        self.block[:] = other.block

    def is_finite(self) -> bool:
        """Every field finite (a sum is NaN/inf iff an entry is, or the sum overflows past 1e308:
        rejecting that is right too)."""
        return math.isfinite(_add_reduce(self.block))
