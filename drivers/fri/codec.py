"""Zero-copy codec of the two FRI 1 datagrams (numpy structured dtypes over a byte buffer).

Layouts follow /work/shared/specs/fri1-protocol.md byte for byte: little-endian, natural
alignment, float32 reals. Both directions are supported so the remote (``drivers.fri``) and the
KRC emulator (``sim_server``) share one codec:

====================  =====================================  ======================================
side                  receives                               sends
====================  =====================================  ======================================
remote (drivers.fri)  :class:`MeasurementView` +             :class:`CommandView` + ``set_header``
                      :func:`check_measurement`
KRC (sim_server)      :class:`CommandView` +                 :class:`MeasurementView` + ``set_header``
                      :func:`check_command`
====================  =====================================  ======================================

Usage (no allocation per cycle)::

    msr = MeasurementView(bytearray(MEASUREMENT_RX_CAPACITY))   # once
    n, addr = sock.recvfrom_into(msr.buffer)                    # each cycle
    if check_measurement(msr, n) is RejectReason.NONE:
        q = msr.msr_jnt_pos                                     # float32[7] view into the buffer

A view's array attributes (``msr_jnt_pos``, ``jacobian``, ...) are numpy views into the buffer:
reading them reads the datagram, writing them writes it. Scalar attributes (``state``,
``send_seq_count``, ...) are read and written through :mod:`struct` at their offset. Names are the
spec's field names in snake_case; the nested dtypes keep the spec's own names (``head``, ``krl``,
``intf``, ``robot``, ``data``, ``cmd``) for :func:`field_layout`.

Validation (:func:`check_measurement`, :func:`check_command`) never raises on bad input; it
returns a :class:`~drivers.fri.constants.RejectReason`.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np

from drivers.fri.constants import (
    COMMAND_DATAGRAM_ID,
    COMMAND_SIZE,
    MEASUREMENT_DATAGRAM_ID,
    MEASUREMENT_SIZE,
    NUM_JOINTS,
    USER_SIZE,
    ControlStrategy,
    FriQuality,
    FriState,
    RejectReason,
)

_F4 = "<f4"
_U2 = "<u2"
_U4 = "<u4"
_I4 = "<i4"
_J = NUM_JOINTS


def _struct_dtype(fields: list[tuple[str, Any, int]], itemsize: int) -> np.dtype:
    """A structured dtype with explicit byte offsets (no implicit padding can creep in)."""
    return np.dtype(
        {
            "names": [f[0] for f in fields],
            "formats": [f[1] for f in fields],
            "offsets": [f[2] for f in fields],
            "itemsize": itemsize,
        }
    )


HEAD_DTYPE = _struct_dtype(
    [("sendSeqCount", _U2, 0), ("reflSeqCount", _U2, 2), ("packetSize", _U2, 4), ("datagramId", _U2, 6)], 8
)
KRL_DTYPE = _struct_dtype(
    [("realData", (_F4, USER_SIZE), 0), ("intData", (_I4, USER_SIZE), 64), ("boolData", _U2, 128), ("fill", _U2, 130)],
    132,
)
STAT_DTYPE = _struct_dtype(
    [("answerRate", _F4, 0), ("latency", _F4, 4), ("jitter", _F4, 8), ("missRate", _F4, 12), ("missCounter", _U4, 16)],
    20,
)
INTF_DTYPE = _struct_dtype(
    [
        ("timestamp", _F4, 0),
        ("state", _U2, 4),
        ("quality", _U2, 6),
        ("desiredMsrSampleTime", _F4, 8),
        ("desiredCmdSampleTime", _F4, 12),
        ("safetyLimits", _F4, 16),
        ("stat", STAT_DTYPE, 20),
    ],
    40,
)
ROBOT_DTYPE = _struct_dtype(
    [("power", _U2, 0), ("control", _U2, 2), ("error", _U2, 4), ("warning", _U2, 6), ("temperature", (_F4, _J), 8)], 36
)
MSR_DATA_DTYPE = _struct_dtype(
    [
        ("msrJntPos", (_F4, _J), 0),
        ("msrCartPos", (_F4, (3, 4)), 28),
        ("cmdJntPos", (_F4, _J), 76),
        ("cmdJntPosFriOffset", (_F4, _J), 104),
        ("cmdCartPos", (_F4, (3, 4)), 132),
        ("cmdCartPosFriOffset", (_F4, (3, 4)), 180),
        ("msrJntTrq", (_F4, _J), 228),
        ("estExtJntTrq", (_F4, _J), 256),
        ("estExtTcpFT", (_F4, 6), 284),
        ("jacobian", (_F4, (6, _J)), 308),
        ("massMatrix", (_F4, (_J, _J)), 476),
        ("gravity", (_F4, _J), 672),
    ],
    700,
)
#: The measurement datagram (KRC -> remote), 916 bytes.
MSR_DTYPE = _struct_dtype(
    [("head", HEAD_DTYPE, 0), ("krl", KRL_DTYPE, 8), ("intf", INTF_DTYPE, 140), ("robot", ROBOT_DTYPE, 180), ("data", MSR_DATA_DTYPE, 216)],
    MEASUREMENT_SIZE,
)
CMD_DATA_DTYPE = _struct_dtype(
    [
        ("cmdFlags", _U4, 0),
        ("jntPos", (_F4, _J), 4),
        ("cartPos", (_F4, (3, 4)), 32),
        ("addJntTrq", (_F4, _J), 80),
        ("addTcpFT", (_F4, 6), 108),
        ("jntStiffness", (_F4, _J), 132),
        ("jntDamping", (_F4, _J), 160),
        ("cartStiffness", (_F4, 6), 188),
        ("cartDamping", (_F4, 6), 212),
    ],
    236,
)
#: The command datagram (remote -> KRC), 376 bytes.
CMD_DTYPE = _struct_dtype([("head", HEAD_DTYPE, 0), ("krl", KRL_DTYPE, 8), ("cmd", CMD_DATA_DTYPE, 140)], COMMAND_SIZE)

#: the measurement's data section (msrJntPos .. gravity): 175 float32 without a gap
MSR_DATA_OFFSET = 216
MSR_DATA_FLOATS = 700 // 4
#: cmd.jntPos .. cmd.cartDamping: 58 float32 without a gap (offset of jntPos, count)
CMD_REALS_OFFSET = 140 + 4
CMD_REALS_COUNT = (236 - 4) // 4

#: Receive buffers one byte larger than the datagram: a longer datagram then shows up as
#: ``nbytes > MEASUREMENT_SIZE`` (the OS truncates to the buffer) and is rejected as OVERSIZED.
MEASUREMENT_RX_CAPACITY = MEASUREMENT_SIZE + 1
COMMAND_RX_CAPACITY = COMMAND_SIZE + 1

_HEADER = struct.Struct("<4H")
_U16_PAIR = struct.Struct("<2H")
_U16 = struct.Struct("<H")
#: intf.timestamp .. robot.warning in one call (offset 140): the scalars a decoder needs.
INTF_ROBOT_SCALARS = struct.Struct("<f2H3f4fI4H")
INTF_ROBOT_SCALARS_OFFSET = 140
#: the fields' positions in that tuple, by name (the spec's krl.intf / robot status fields)
(SC_TIMESTAMP, SC_STATE, SC_QUALITY, SC_MSR_SAMPLE_TIME, SC_CMD_SAMPLE_TIME, SC_SAFETY_LIMITS, SC_ANSWER_RATE, SC_LATENCY, SC_JITTER,
 SC_MISS_RATE, SC_MISS_COUNTER, SC_POWER, SC_CONTROL, SC_ERROR, SC_WARNING) = range(15)

_MAX_STATE = max(FriState)
_MAX_QUALITY = max(FriQuality)
_MAX_CONTROL = max(ControlStrategy)


def field_layout(dtype: np.dtype, prefix: str = "", base: int = 0) -> dict[str, tuple[int, int]]:
    """Flatten a (nested) structured dtype to ``{"intf.stat.latency": (offset, nbytes), ...}``."""
    out: dict[str, tuple[int, int]] = {}
    assert dtype.fields is not None
    for name, (sub, offset) in dtype.fields.items():
        path = f"{prefix}{name}"
        if sub.fields is not None:
            out.update(field_layout(sub, path + ".", base + offset))
        else:
            out[path] = (base + offset, sub.itemsize)
    return out


class _Scalar:
    """A scalar field read/written with :mod:`struct` at a fixed byte offset of ``obj.buffer``."""


    def __init__(self, fmt: str, offset: int, doc: str = "") -> None:
        self._codec = struct.Struct("<" + fmt)
        self._offset = offset
        self.__doc__ = doc

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        return self._codec.unpack_from(obj.buffer, self._offset)[0]

    def __set__(self, obj: Any, value: Any) -> None:
        self._codec.pack_into(obj.buffer, self._offset, value)


def _as_buffer(buffer: Any, size: int, capacity: int) -> Any:
    if buffer is None:
        return bytearray(capacity)
    if len(memoryview(buffer).cast("B")) < size:
        raise ValueError(f"an FRI datagram buffer needs at least {size} bytes, got {len(buffer)}")
    return buffer


class _DatagramView:
    """Header and KRL mailbox, shared by both datagrams."""

    SIZE: int
    DATAGRAM_ID: int

    send_seq_count = _Scalar("H", 0, "head.sendSeqCount: the sender's own counter (u16, wraps)")
    refl_seq_count = _Scalar("H", 2, "head.reflSeqCount: sendSeqCount of the last datagram received from the peer")
    packet_size = _Scalar("H", 4, "head.packetSize [bytes]")
    datagram_id = _Scalar("H", 6, "head.datagramId")
    krl_bool = _Scalar("H", 136, "krl.boolData: bit i is KRL $FRI_..._BOOL[i+1]")

    buffer: Any
    krl_real: np.ndarray  # float32[16], KRL $FRI_..._REA[1..16]
    krl_int: np.ndarray  # int32[16], KRL $FRI_..._INT[1..16] (0-based here: krl_int[0] is [1])

    def set_header(self, send_seq: int, refl_seq: int) -> None:
        """Write the whole header: both counters (taken modulo 2^16), packetSize and datagramId."""
        _HEADER.pack_into(self.buffer, 0, send_seq & 0xFFFF, refl_seq & 0xFFFF, self.SIZE, self.DATAGRAM_ID)

    def header(self) -> tuple[int, int, int, int]:
        """``(sendSeqCount, reflSeqCount, packetSize, datagramId)``."""
        return _HEADER.unpack_from(self.buffer, 0)  # type: ignore[return-value]

    def tobytes(self) -> bytes:
        """The datagram as bytes (allocates; for tests and tools, not the hot path)."""
        return bytes(memoryview(self.buffer)[: self.SIZE])


class MeasurementView(_DatagramView):
    """Zero-copy views on a measurement datagram (KRC -> remote) held in ``buffer``.

    ``buffer`` must be a writable buffer of at least 916 bytes (``bytearray``); ``None`` allocates
    one of :data:`MEASUREMENT_RX_CAPACITY` bytes. Units: rad, m, Nm, N, s.
    """

    SIZE = MEASUREMENT_SIZE
    DATAGRAM_ID = MEASUREMENT_DATAGRAM_ID

    timestamp = _Scalar("f", 140, "intf.timestamp: KRC time [s]")
    state = _Scalar("H", 144, "intf.state: FriState")
    quality = _Scalar("H", 146, "intf.quality: FriQuality")
    desired_msr_sample_time = _Scalar("f", 148, "intf.desiredMsrSampleTime [s]")
    desired_cmd_sample_time = _Scalar("f", 152, "intf.desiredCmdSampleTime [s]")
    safety_limits = _Scalar("f", 156, "intf.safetyLimits")
    answer_rate = _Scalar("f", 160, "intf.stat.answerRate (0..1)")
    latency = _Scalar("f", 164, "intf.stat.latency [s]")
    jitter = _Scalar("f", 168, "intf.stat.jitter [s]")
    miss_rate = _Scalar("f", 172, "intf.stat.missRate (0..1)")
    miss_counter = _Scalar("I", 176, "intf.stat.missCounter")
    power = _Scalar("H", 180, "robot.power: bit per drive, on if != 0")
    control = _Scalar("H", 182, "robot.control: ControlStrategy")
    error = _Scalar("H", 184, "robot.error: bit per drive")
    warning = _Scalar("H", 186, "robot.warning: bit per drive")

    def __init__(self, buffer: Any = None) -> None:
        self.buffer = _as_buffer(buffer, MEASUREMENT_SIZE, MEASUREMENT_RX_CAPACITY)
        rec = np.frombuffer(self.buffer, dtype=MSR_DTYPE, count=1)
        #: The whole datagram as a structured record array of shape (1,).
        self.record = rec
        krl, robot, data = rec["krl"], rec["robot"], rec["data"]
        self.krl_real = krl["realData"][0]
        self.krl_int = krl["intData"][0]
        self.temperature: np.ndarray = robot["temperature"][0]  # [7]
        self.msr_jnt_pos: np.ndarray = data["msrJntPos"][0]  # [7] rad
        self.msr_cart_pos: np.ndarray = data["msrCartPos"][0]  # [3, 4] frame, m
        self.cmd_jnt_pos: np.ndarray = data["cmdJntPos"][0]  # [7] rad, the KRC's own command before FRI
        self.cmd_jnt_pos_fri_offset: np.ndarray = data["cmdJntPosFriOffset"][0]  # [7] rad
        self.cmd_cart_pos: np.ndarray = data["cmdCartPos"][0]  # [3, 4]
        self.cmd_cart_pos_fri_offset: np.ndarray = data["cmdCartPosFriOffset"][0]  # [3, 4]
        self.msr_jnt_trq: np.ndarray = data["msrJntTrq"][0]  # [7] Nm
        self.est_ext_jnt_trq: np.ndarray = data["estExtJntTrq"][0]  # [7] Nm
        self.est_ext_tcp_ft: np.ndarray = data["estExtTcpFT"][0]  # [6] [Fx Fy Fz Tz Ty Tx]
        self.jacobian: np.ndarray = data["jacobian"][0]  # [6, 7], rows X Y Z RZ RY RX
        self.mass_matrix: np.ndarray = data["massMatrix"][0]  # [7, 7]
        self.gravity: np.ndarray = data["gravity"][0]  # [7] Nm
        #: msrJntPos .. gravity as one float32[175] view (contiguous): one conversion reads them all
        self.data_floats: np.ndarray = np.frombuffer(self.buffer, dtype=_F4, count=MSR_DATA_FLOATS, offset=MSR_DATA_OFFSET)
        self._words = np.frombuffer(self.buffer, dtype=_U4, count=MEASUREMENT_SIZE // 4)
        self._scratch = np.empty(MEASUREMENT_SIZE // 4, dtype=np.uint32)

    def floats_finite(self) -> bool:
        """True when every float field of the datagram is finite."""
        return _all_finite(self._words, _MSR_EXPONENT_MASK, self._scratch)


class CommandView(_DatagramView):
    """Zero-copy views on a command datagram (remote -> KRC) held in ``buffer``.

    ``buffer`` must be a writable buffer of at least 376 bytes; ``None`` allocates one of
    :data:`COMMAND_RX_CAPACITY` bytes.
    """

    SIZE = COMMAND_SIZE
    DATAGRAM_ID = COMMAND_DATAGRAM_ID

    cmd_flags = _Scalar("I", 140, "cmd.cmdFlags: CmdFlag")

    def __init__(self, buffer: Any = None) -> None:
        self.buffer = _as_buffer(buffer, COMMAND_SIZE, COMMAND_RX_CAPACITY)
        rec = np.frombuffer(self.buffer, dtype=CMD_DTYPE, count=1)
        #: The whole datagram as a structured record array of shape (1,).
        self.record = rec
        krl, cmd = rec["krl"], rec["cmd"]
        self.krl_real = krl["realData"][0]
        self.krl_int = krl["intData"][0]
        self.jnt_pos: np.ndarray = cmd["jntPos"][0]  # [7] rad
        self.cart_pos: np.ndarray = cmd["cartPos"][0]  # [3, 4] frame, m
        self.add_jnt_trq: np.ndarray = cmd["addJntTrq"][0]  # [7] Nm
        self.add_tcp_ft: np.ndarray = cmd["addTcpFT"][0]  # [6] [Fx Fy Fz Tz Ty Tx]
        self.jnt_stiffness: np.ndarray = cmd["jntStiffness"][0]  # [7] Nm/rad
        self.jnt_damping: np.ndarray = cmd["jntDamping"][0]  # [7] normalized
        self.cart_stiffness: np.ndarray = cmd["cartStiffness"][0]  # [6] [x y z A B C], N/m and Nm/rad
        self.cart_damping: np.ndarray = cmd["cartDamping"][0]  # [6] normalized
        #: jntPos .. cartDamping as one float32[58] view (they are contiguous): one copy reads them all
        self.cmd_reals: np.ndarray = np.frombuffer(self.buffer, dtype=_F4, count=CMD_REALS_COUNT, offset=CMD_REALS_OFFSET)
        self._words = np.frombuffer(self.buffer, dtype=_U4, count=COMMAND_SIZE // 4)
        self._scratch = np.empty(COMMAND_SIZE // 4, dtype=np.uint32)

    def floats_finite(self) -> bool:
        """True when every float field of the datagram is finite (checks what will be sent)."""
        return _all_finite(self._words, _CMD_EXPONENT_MASK, self._scratch)


_EXPONENT = 0x7F800000  # float32 exponent bits: all ones <=> NaN or infinity


def _exponent_mask(dtype: np.dtype) -> np.ndarray:
    """Per 32-bit word of a datagram: the exponent bits if the word is a float field, else 0."""
    mask = np.zeros(dtype.itemsize // 4, dtype=np.uint32)
    for name, (offset, nbytes) in field_layout(dtype).items():
        leaf = _leaf_dtype(dtype, name)
        if leaf.kind == "f":
            mask[offset // 4 : (offset + nbytes) // 4] = _EXPONENT
    mask.setflags(write=False)
    return mask


def _leaf_dtype(dtype: np.dtype, dotted: str) -> np.dtype:
    for part in dotted.split("."):
        dtype = dtype.fields[part][0]  # type: ignore[index]
    return dtype.base


def _all_finite(words: np.ndarray, mask: np.ndarray, scratch: np.ndarray) -> bool:
    # Integer bit test instead of np.isfinite: no boolean temporary, and no floating-point
    # warnings (NaN arithmetic would warn, and raise under -W error).
    np.bitwise_and(words, mask, out=scratch)
    return int(np.maximum.reduce(scratch)) != _EXPONENT


_MSR_EXPONENT_MASK = _exponent_mask(MSR_DTYPE)
_CMD_EXPONENT_MASK = _exponent_mask(CMD_DTYPE)


def check_measurement(view: MeasurementView, nbytes: int) -> RejectReason:
    """Validate the measurement datagram of ``nbytes`` bytes in ``view.buffer``; never raises."""
    return unpack_measurement(view, nbytes)[0]


#: head (4 x u16) and intf/robot scalars (see INTF_ROBOT_SCALARS) in one call
_HEAD_AND_SCALARS = struct.Struct("<4H" + f"{INTF_ROBOT_SCALARS_OFFSET - 8}x" + INTF_ROBOT_SCALARS.format.lstrip("<"))


def unpack_measurement(view: MeasurementView, nbytes: int) -> tuple[RejectReason, tuple | None]:
    """:func:`check_measurement`, also returning the intf/robot scalars of a valid datagram (the
    tuple of :data:`INTF_ROBOT_SCALARS`: timestamp, state, quality, ... warning), from the same
    single unpack the checks read; ``(reason, None)`` for an invalid one. Never raises."""
    if nbytes != MEASUREMENT_SIZE:
        return (RejectReason.TRUNCATED if nbytes < MEASUREMENT_SIZE else RejectReason.OVERSIZED), None
    f = _HEAD_AND_SCALARS.unpack_from(view.buffer, 0)
    if f[3] != MEASUREMENT_DATAGRAM_ID:
        return RejectReason.WRONG_DATAGRAM_ID, None
    if f[2] != MEASUREMENT_SIZE:
        return RejectReason.WRONG_PACKET_SIZE, None
    scalars = f[4:]
    if scalars[SC_STATE] > _MAX_STATE or scalars[SC_QUALITY] > _MAX_QUALITY or scalars[SC_CONTROL] > _MAX_CONTROL:
        return RejectReason.BAD_ENUM, None
    if not view.floats_finite():
        return RejectReason.NOT_FINITE, None
    return RejectReason.NONE, scalars


def check_command(view: CommandView, nbytes: int) -> RejectReason:
    """Validate the command datagram of ``nbytes`` bytes in ``view.buffer`` (KRC side); never raises."""
    if nbytes != COMMAND_SIZE:
        return RejectReason.TRUNCATED if nbytes < COMMAND_SIZE else RejectReason.OVERSIZED
    _, _, packet_size, datagram_id = _HEADER.unpack_from(view.buffer, 0)
    if datagram_id != COMMAND_DATAGRAM_ID:
        return RejectReason.WRONG_DATAGRAM_ID
    if packet_size != COMMAND_SIZE:
        return RejectReason.WRONG_PACKET_SIZE
    if not view.floats_finite():
        return RejectReason.NOT_FINITE
    return RejectReason.NONE


def decode_measurement_bytes(data: bytes) -> tuple[RejectReason, MeasurementView | None]:
    """Copy ``data`` into a fresh view and validate it (allocates; for tests and tools)."""
    view = MeasurementView()
    n = min(len(data), MEASUREMENT_RX_CAPACITY)
    view.buffer[:n] = data[:n]
    reason = check_measurement(view, len(data))
    return reason, (view if reason is RejectReason.NONE else None)


def decode_command_bytes(data: bytes) -> tuple[RejectReason, CommandView | None]:
    """Copy ``data`` into a fresh view and validate it (allocates; for tests and tools)."""
    view = CommandView()
    n = min(len(data), COMMAND_RX_CAPACITY)
    view.buffer[:n] = data[:n]
    reason = check_command(view, len(data))
    return reason, (view if reason is RejectReason.NONE else None)
