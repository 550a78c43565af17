"""The newest valid command datagram from the remote, copied out of the receive buffer.

"Newest" is by the remote's own ``sendSeqCount`` (u16, compared modulo 2^16), so a reordered or
duplicated datagram never replaces a newer one. A datagram more than :data:`RESTART_GAP` counts
behind is taken as a restarted remote (its counter began again) and accepted; one more than
:data:`MAX_JUMP` ahead only when the datagram after it continues from it.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

from drivers.fri.codec import CMD_REALS_COUNT, CommandView

_SEQS = struct.Struct("<2H")  # head.sendSeqCount, head.reflSeqCount (offset 0)
_U16 = struct.Struct("<H")  # krl.boolData (offset 136)
_FLAGS = struct.Struct("<I")  # cmd.cmdFlags (offset 140)
#: a counter this far behind the newest means the remote restarted, not reordering
RESTART_GAP = 100
#: a counter this far ahead of the newest is suspicious (a stray or forged datagram taken as newest
#: would make every real answer look older): kept only when the next datagram continues from it
MAX_JUMP = 32


def seq_newer(a: int, b: int) -> bool:
    """True when u16 counter ``a`` is ahead of ``b`` (half-range rule)."""
    return 0 < ((a - b) & 0xFFFF) < 0x8000


#: the float fields of a command in wire order (cmd.jntPos .. cmd.cartDamping, contiguous)
REAL_FIELDS = (
    ("jnt_pos", (7,)), ("cart_pos", (3, 4)), ("add_jnt_trq", (7,)), ("add_tcp_ft", (6,)),  # addTcpFT: [Fx Fy Fz Tz Ty Tx]
    ("jnt_stiffness", (7,)), ("jnt_damping", (7,)), ("cart_stiffness", (6,)), ("cart_damping", (6,)),  # cart: [x y z A B C]
)


@dataclass(eq=False)
class ReceivedCommand:
    """A validated command in float64 (wire order and units kept).

    The float fields (``jnt_pos`` .. ``cart_damping``) are views into one float64 block laid out
    like the datagram, so :meth:`load` converts them with one copy instead of eight.
    """

    remote_seq: int = -1  # -1: nothing received yet
    refl_seq: int = 0
    flags: int = 0
    krl_bool: int = 0
    reals: np.ndarray = field(init=False, repr=False)
    jnt_pos: np.ndarray = field(init=False)
    cart_pos: np.ndarray = field(init=False)
    add_jnt_trq: np.ndarray = field(init=False)
    add_tcp_ft: np.ndarray = field(init=False)
    jnt_stiffness: np.ndarray = field(init=False)
    jnt_damping: np.ndarray = field(init=False)
    cart_stiffness: np.ndarray = field(init=False)
    cart_damping: np.ndarray = field(init=False)
    krl_int: np.ndarray = field(default_factory=lambda: np.zeros(16, dtype=np.int32))
    krl_real: np.ndarray = field(default_factory=lambda: np.zeros(16))

    def __post_init__(self) -> None:
        self.reals = np.zeros(CMD_REALS_COUNT)
        i = 0
        for name, shape in REAL_FIELDS:
            n = int(np.prod(shape))
            setattr(self, name, self.reals[i : i + n].reshape(shape))
            i += n

    def load(self, v: CommandView) -> None:
        self.remote_seq, self.refl_seq = _SEQS.unpack_from(v.buffer, 0)
        self.flags = _FLAGS.unpack_from(v.buffer, 140)[0]
        self.reals[:] = v.cmd_reals
        self.krl_int[:] = v.krl_int
        self.krl_real[:] = v.krl_real
        self.krl_bool = _U16.unpack_from(v.buffer, 136)[0]


class CommandInbox:
    """Keeps the newest command; ``fresh`` says whether one arrived since the last :meth:`take`."""

    def __init__(self) -> None:
        self.newest = ReceivedCommand()
        self.fresh = False
        self.duplicates = 0
        self.stale = 0  # older than the newest (reordered)
        self.restarts = 0
        self.jumps_refused = 0  # far ahead, not (yet) confirmed by a successor
        self._suspect = -1

    def offer(self, v: CommandView) -> bool:
        """Keep ``v`` if it is newer than what we have; returns whether it was kept."""
        seq = _U16.unpack_from(v.buffer, 0)[0]
        if self.newest.remote_seq >= 0:
            if seq == self.newest.remote_seq:
                self.duplicates += 1
                return False
            ahead = (seq - self.newest.remote_seq) & 0xFFFF
            if not 0 < ahead < 0x8000:
                if ((self.newest.remote_seq - seq) & 0xFFFF) <= RESTART_GAP:
                    self.stale += 1
                    return False
                self.restarts += 1
            elif ahead > MAX_JUMP:
                prev, self._suspect = self._suspect, seq
                if prev < 0 or not 0 < ((seq - prev) & 0xFFFF) <= 3:
                    self.jumps_refused += 1
                    return False
                self.restarts += 1
        self._suspect = -1
        self.newest.load(v)
        self.fresh = True
        return True

    def take(self) -> ReceivedCommand | None:
        """The newest command if it is fresh (marks it used), else None."""
        if not self.fresh:
            return None
        self.fresh = False
        return self.newest

    def reset(self) -> None:
        self.newest.remote_seq = -1
        self._suspect = -1
        self.fresh = False
