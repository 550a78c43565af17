"""KUKA FRI 1.x protocol constants: sizes, datagram ids, states, quality, command flags, strategies.

Values are from /work/shared/specs/fri1-protocol.md (KUKA ``friComm.h`` rev. 1.17). This module
is shared by the remote side (``drivers.fri``) and the KRC emulator (``sim_server``); its names
are a stable API.
"""

from __future__ import annotations

from enum import IntEnum, IntFlag

# ---- dimensions -----------------------------------------------------------------------------
NUM_JOINTS = 7  # LBR_MNJ
USER_SIZE = 16  # FRI_USER_SIZE: KRL mailbox entries per type (real, int)
CART_FRAME_DIM = 12  # FRI_CART_FRM_DIM: 3x4 row-major homogeneous frame without the last row
CART_VEC_DIM = 6  # FRI_CART_VEC

# ---- datagrams ------------------------------------------------------------------------------
MEASUREMENT_DATAGRAM_ID = 0x2006  # KRC -> remote
COMMAND_DATAGRAM_ID = 0x1005  # remote -> KRC
MEASUREMENT_SIZE = 916  # bytes
COMMAND_SIZE = 376  # bytes
HEADER_SIZE = 8  # four u16
KRL_MAILBOX_OFFSET = 8  # same in both datagrams
KRL_MAILBOX_SIZE = 132  # 16 f32 + 16 i32 + u16 bools + u16 fill

SEQ_MODULO = 1 << 16  # u16 sequence counters wrap 65535 -> 0

# ---- addressing -----------------------------------------------------------------------------
DEFAULT_REMOTE_PORT = 49938  # the port the remote binds and the KRC sends to

# ---- cycle limits of friOpen(ms) --------------------------------------------------------------
MIN_CYCLE_S = 0.001
MAX_CYCLE_S = 0.1


class FriState(IntEnum):
    """``intf.state``: the KRC's FRI interface state."""

    OFF = 0  # no active interface
    MON = 1  # monitor: the KRC streams, the remote answers, commands are not applied
    CMD = 2  # command: the remote's commands drive the robot


class FriQuality(IntEnum):
    """``intf.quality``: link quality as the KRC rates it. Commanding needs >= BAD."""

    UNACCEPTABLE = 0
    BAD = 1
    OK = 2
    PERFECT = 3


class CmdFlag(IntFlag):
    """``cmd.cmdFlags``: which command fields the KRC applies."""

    NONE = 0
    JNTPOS = 0x0001
    JNTVEL = 0x0002  # not supported by the KRC
    JNTTRQ = 0x0004  # addJntTrq
    JNTSTIFF = 0x0010
    JNTDAMP = 0x0020
    CARTPOS = 0x0100
    CARTVEL = 0x0200  # not supported by the KRC
    TCPFT = 0x0400  # addTcpFT
    CARTSTIFF = 0x1000
    CARTDAMP = 0x2000


class ControlStrategy(IntEnum):
    """``robot.control``: the KRC's active control strategy (values equal ``CommandMode``)."""

    OTHER = 0
    JOINT_POSITION = 1
    CARTESIAN_IMPEDANCE = 2
    JOINT_IMPEDANCE = 3


#: KRL ``$stiffness.strategy`` value of each strategy (used by the KRL mailbox conventions).
KRL_STRATEGY_CODE: dict[ControlStrategy, int] = {
    ControlStrategy.JOINT_POSITION: 10,
    ControlStrategy.CARTESIAN_IMPEDANCE: 20,
    ControlStrategy.JOINT_IMPEDANCE: 30,
}
#: Inverse of :data:`KRL_STRATEGY_CODE`.
STRATEGY_FROM_KRL_CODE: dict[int, ControlStrategy] = {v: k for k, v in KRL_STRATEGY_CODE.items()}

#: The cmdFlags a remote sets for each strategy (they may only change while the KRC is in MON).
STRATEGY_CMD_FLAGS: dict[ControlStrategy, CmdFlag] = {
    ControlStrategy.JOINT_POSITION: CmdFlag.JNTPOS,
    ControlStrategy.JOINT_IMPEDANCE: CmdFlag.JNTPOS | CmdFlag.JNTTRQ | CmdFlag.JNTSTIFF | CmdFlag.JNTDAMP,
    ControlStrategy.CARTESIAN_IMPEDANCE: CmdFlag.CARTPOS | CmdFlag.TCPFT | CmdFlag.CARTSTIFF | CmdFlag.CARTDAMP,
}


class RejectReason(IntEnum):
    """Why a received datagram was not used. ``NONE`` means it is valid.

    The codec reports TRUNCATED .. NOT_FINITE; the driver adds FOREIGN_SOURCE, SOCKET_ERROR, SEQ_JUMP and
    IMPLAUSIBLE_JUMP.
    """

    NONE = 0
    TRUNCATED = 1  # fewer bytes than the datagram size
    OVERSIZED = 2  # more bytes than the datagram size
    WRONG_DATAGRAM_ID = 3  # head.datagramId is not the expected id
    WRONG_PACKET_SIZE = 4  # head.packetSize disagrees with the datagram size
    BAD_ENUM = 5  # intf.state, intf.quality or robot.control out of range
    NOT_FINITE = 6  # a float field is NaN or infinite
    FOREIGN_SOURCE = 7  # sent from an address other than the configured KRC
    SOCKET_ERROR = 8  # the receive call failed (e.g. an ICMP error reported by the OS)
    SEQ_JUMP = 9  # sequence counter far ahead of the stream, not (yet) confirmed by its successor
    IMPLAUSIBLE_JUMP = 10  # measured joint position moved faster than the robot can over the elapsed cycles
