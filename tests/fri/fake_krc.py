"""A scripted fake KRC for tests: a real UDP peer on 127.0.0.1 with its own ephemeral port.

Two ways to drive it:
- step by step from the test thread (``send`` / ``recv_answer``), for exact scripts
  (reordering, duplicates, loss, foreign senders, sequence wrap);
- ``KrlThread``: a lockstep KRC + KRL program in a background thread that follows one mailbox
  convention, so ``FriDriver.activate`` / ``deactivate`` can run their handshakes against it.
"""

from __future__ import annotations

import socket
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from drivers.fri.codec import CommandView, MeasurementView, check_command
from drivers.fri.constants import (
    KRL_STRATEGY_CODE,
    STRATEGY_CMD_FLAGS,
    STRATEGY_FROM_KRL_CODE,
    ControlStrategy,
    FriQuality,
    FriState,
    RejectReason,
)

Q_KRC_CMD = np.array([0.1, 0.5, -0.2, -1.2, 0.05, 0.6, 0.3])  # the KRC's own commanded position [rad]


@dataclass
class Answer:
    """One command datagram the fake KRC received (copied out of the socket buffer)."""

    send_seq: int
    refl_seq: int
    flags: int
    jnt_pos: np.ndarray
    add_jnt_trq: np.ndarray
    jnt_stiffness: np.ndarray
    jnt_damping: np.ndarray
    cart_pos: np.ndarray
    add_tcp_ft: np.ndarray
    cart_stiffness: np.ndarray
    krl_int: np.ndarray
    krc_state: FriState = FriState.MON  # the KRC's state when this answer arrived


@dataclass
class FakeKrc:
    remote_port: int
    host: str = "127.0.0.1"
    cycle_s: float = 0.001
    t0_s: float = 0.0  # KRC clock at sequence number 0 [s] (sent as float32, like the real one)
    state: FriState = FriState.MON
    quality: FriQuality = FriQuality.OK
    control: ControlStrategy = ControlStrategy.JOINT_IMPEDANCE
    q_msr: np.ndarray = field(default_factory=lambda: Q_KRC_CMD + 0.001)
    q_cmd: np.ndarray = field(default_factory=lambda: Q_KRC_CMD.copy())
    q_offset: np.ndarray = field(default_factory=lambda: np.zeros(7))
    seq: int = 0  # next sendSeqCount
    refl: int = 0

    def __post_init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((self.host, 0))
        self.msr = MeasurementView()
        self.rx = CommandView()
        self.krl_to_int = np.zeros(16, dtype=np.int32)  # $FRI_TO_INT as the KRL program sets it
        rng = np.random.default_rng(3)
        self.jacobian = rng.uniform(-1, 1, (6, 7)).astype(np.float32)
        self.ft = np.array([1.0, 2.0, 3.0, 0.3, 0.2, 0.1], dtype=np.float32)  # wire order Fx Fy Fz Tz Ty Tx
        self.frame = np.array([[0, -1, 0, 0.1], [1, 0, 0, 0.2], [0, 0, 1, 0.9]], dtype=np.float32)

    @property
    def address(self) -> tuple[str, int]:
        return self.sock.getsockname()

    def close(self) -> None:
        self.sock.close()

    # ---- measurement -------------------------------------------------------------------------
    def build(self, seq: int | None = None) -> bytes:
        """The next measurement (``seq`` overrides the counter without advancing it)."""
        m = self.msr
        s = self.seq if seq is None else seq
        m.set_header(s, self.refl)
        m.krl_int[:] = self.krl_to_int
        m.timestamp = self.t0_s + s * self.cycle_s
        m.state, m.quality, m.control = int(self.state), int(self.quality), int(self.control)
        m.desired_msr_sample_time = self.cycle_s
        m.desired_cmd_sample_time = self.cycle_s
        m.answer_rate, m.latency, m.jitter, m.miss_rate, m.miss_counter = 0.99, 0.0004, 0.0001, 0.01, 7
        m.power = 0x7F
        m.msr_jnt_pos[:] = self.q_msr
        m.cmd_jnt_pos[:] = self.q_cmd
        m.cmd_jnt_pos_fri_offset[:] = self.q_offset
        m.msr_cart_pos[:] = self.frame
        m.cmd_cart_pos[:] = self.frame
        m.msr_jnt_trq[:] = np.arange(7)
        m.est_ext_jnt_trq[:] = -np.arange(7)
        m.est_ext_tcp_ft[:] = self.ft
        m.jacobian[:] = self.jacobian
        m.mass_matrix[:] = np.eye(7)
        m.gravity[:] = np.linspace(0.0, 6.0, 7)
        if seq is None:
            self.seq = (self.seq + 1) & 0xFFFF
        return m.tobytes()

    def send(self, seq: int | None = None, data: bytes | None = None, to: tuple[str, int] | None = None) -> int:
        """Send a measurement (or raw ``data``); returns the sequence number used."""
        s = self.seq if seq is None else seq
        payload = self.build(seq) if data is None else data
        self.sock.sendto(payload, to or (self.host, self.remote_port))
        return s

    def skip(self) -> int:
        """A lost measurement: the counter advances, nothing is sent."""
        s = self.seq
        self.seq = (self.seq + 1) & 0xFFFF
        return s

    # ---- answers -----------------------------------------------------------------------------
    def recv_answer(self, timeout_s: float = 1.0) -> Answer | None:
        self.sock.settimeout(timeout_s)
        try:
            n, _ = self.sock.recvfrom_into(self.rx.buffer)
        except (TimeoutError, socket.timeout):
            return None
        assert check_command(self.rx, n) is RejectReason.NONE, check_command(self.rx, n)
        r = self.rx
        self.refl = r.send_seq_count
        return Answer(
            send_seq=r.send_seq_count, refl_seq=r.refl_seq_count, flags=r.cmd_flags,
            jnt_pos=r.jnt_pos.copy(), add_jnt_trq=r.add_jnt_trq.copy(), jnt_stiffness=r.jnt_stiffness.copy(),
            jnt_damping=r.jnt_damping.copy(), cart_pos=r.cart_pos.copy(), add_tcp_ft=r.add_tcp_ft.copy(),
            cart_stiffness=r.cart_stiffness.copy(), krl_int=r.krl_int.copy(), krc_state=self.state,
        )

    def no_answer_pending(self, wait_s: float = 0.05) -> bool:
        """True when no further answer arrives within ``wait_s`` (checks "no double answer")."""
        return self.recv_answer(wait_s) is None


class KrlThread:
    """Lockstep KRC + KRL program following ``convention`` ('stanford', 'fri_first_app', 'ros_kuka_lwr').

    Each cycle: send a measurement, wait for the answer, apply the KRL program's reaction.
    ``start_after`` answered cycles in MON must pass before friStart is honoured (the real KRC
    wants good quality for a while). ``grant_start=False`` models a KRL program that never starts.
    """

    def __init__(self, krc: FakeKrc, convention: str, *, start_after: int = 20, grant_start: bool = True, level_triggered: bool = False) -> None:
        self.krc = krc
        self.level_triggered = level_triggered  # a KRL program that starts whenever it reads the start code (no edge)
        self.convention = convention
        self.start_after = start_after
        self.grant_start = grant_start
        self.answers: list[Answer] = []
        self.flag_errors = 0  # CMD answers whose cmdFlags did not fit the strategy
        # friStart is edge-armed like a real KRL loop: after fallback() a start request counts
        # only after the remote wrote something else for a cycle.
        self.armed = True
        self.ignored_starts = 0
        self._fallback_pending = False
        self._good = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> "KrlThread":
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)

    def _run(self) -> None:
        krc = self.krc
        next_t = time.monotonic()
        while not self._stop.is_set():
            # Paced at the KRC cycle like the real controller (and to spare the test machine's CPU).
            next_t += krc.cycle_s
            delay = next_t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_t = time.monotonic()
            if self._fallback_pending:
                self._fallback_pending = False
                krc.state = FriState.MON
                self.armed = self.level_triggered
            krc.send()
            ans = krc.recv_answer(0.05)
            if ans is None:
                self._good = 0
                continue
            self.answers.append(ans)
            self._good += 1
            self._krl(ans)
            self._physics(ans)

    def _krl(self, ans: Answer) -> None:
        krc, frm, to = self.krc, ans.krl_int, self.krc.krl_to_int
        mon = krc.state is FriState.MON
        ready = self.grant_start and self._good >= self.start_after
        if self.convention == "stanford":
            if mon and int(frm[14]) in STRATEGY_FROM_KRL_CODE:
                krc.control = STRATEGY_FROM_KRL_CODE[int(frm[14])]
            to[14] = KRL_STRATEGY_CODE.get(krc.control, 0)
            if mon and self._start_requested(int(frm[15]), 10) and ready:
                self._fri_start()
            elif not mon and int(frm[15]) == 20:
                self._fri_stop()
            to[15] = 20 if krc.state is FriState.CMD else 10
        elif self.convention == "fri_first_app":
            if mon and self._start_requested(int(frm[0]), 10) and ready:
                self._fri_start()
            elif not mon and int(frm[0]) != 10:
                self._fri_stop()
        elif self.convention == "ros_kuka_lwr":
            if mon and int(frm[0]) in STRATEGY_FROM_KRL_CODE:
                krc.control = STRATEGY_FROM_KRL_CODE[int(frm[0])]
            if mon and self._start_requested(int(frm[1]), 1) and ready:
                self._fri_start()
            elif not mon and int(frm[1]) == 0:
                self._fri_stop()
            to[1] = 1 if krc.state is FriState.CMD else 0
        if ans.krc_state is FriState.CMD and krc.state is FriState.CMD and ans.flags != STRATEGY_CMD_FLAGS.get(krc.control):
            self.flag_errors += 1
            self._fri_stop()

    def fallback(self) -> None:
        """The KRC leaves CMD on its own (quality, limits) at the next cycle's start, as the real one
        does between two measurements: a new handshake is needed."""
        self._fallback_pending = True

    def _start_requested(self, value: int, start: int) -> bool:
        if value != start:
            self.armed = True
            return False
        if not self.armed:
            self.ignored_starts += 1
            return False
        return True

    def _fri_start(self) -> None:
        self.krc.state = FriState.CMD

    def _fri_stop(self) -> None:
        self.krc.state = FriState.MON

    def _physics(self, ans: Answer) -> None:
        krc = self.krc
        if krc.state is FriState.CMD and krc.control is not ControlStrategy.CARTESIAN_IMPEDANCE:
            krc.q_offset[:] = ans.jnt_pos.astype(np.float64) - krc.q_cmd
            krc.q_msr += 0.5 * (ans.jnt_pos - krc.q_msr)


__all__ = ["Answer", "FakeKrc", "KrlThread", "Q_KRC_CMD"]
