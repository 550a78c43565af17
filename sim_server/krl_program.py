"""The emulated KRL program: how a remote asks the KRC to start, stop and close FRI.

Two conventions (spec: fri1-protocol.md, "KRL mailbox conventions"); indices below are the
1-based KRL ones, ``$FRI_FRM_*`` from the remote, ``$FRI_TO_*`` to the remote.

``fri_first_app`` (KUKA's friFirstApp):
    start: ``$FRI_FRM_INT[1] = 10`` (the remote writes 1 each cycle and 10 once quality >= OK);
    stop:  in CMD, any other value of ``$FRI_FRM_INT[1]``;
    ``$FRI_TO_INT[1] = -1`` while the program ends (shutdown or close): the remote should quit,
    0 otherwise. The strategy is the KRL program's own (``initial_strategy``).

``stanford`` (Stanford FRI Library, ``FRIControl.src`` as the spec describes the published
program):
    ``$FRI_FRM_INT[15]`` = strategy 10 / 20 / 30 (joint position / Cartesian / joint impedance),
    read when friStart is called; ``$FRI_FRM_INT[16]`` = 10 start (acted on only while the
    program is not started), 20 stop (only while it is started), the close code: close.
    ``$FRI_TO_INT[16]`` is the *program's* state: 10 after friOpen and friStop, 20 after
    friStart, 30 after friClose -- after a fallback the program still reports 20 (it did not
    call friStop), so a remote must write 20 (stop) before a new 10 (start): the handshake.
    ``$FRI_TO_INT[15]`` is the close code: 30 at program start, or 40 when ``$FRI_FRM_INT[16]``
    already reads 30 (a stale close request of the previous run must not end this one). The
    program polls the mailbox every ``POLL_S`` (50 ms) of robot time and shows a message for
    ``MESSAGE_S`` (0.3 s) after each call (friOpen, friStart, friStop, friClose) before it polls
    again, so a request takes tens to hundreds of milliseconds. It opens FRI with friOpen(2), a
    2 ms cycle: the emulator's cycle unless ``cycle_s`` is set (SimulatorConfig.fri_cycle_s).

friFirstApp's start requests are edge-armed: after the KRC falls back to MON by itself (missing
answers, quality, limits) a remote that keeps writing 10 is not restarted; it must first write
any other value for at least one cycle (1 or 0), then 10 again. A fresh friOpen arms the start.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from drivers.fri.constants import STRATEGY_FROM_KRL_CODE, ControlStrategy, FriState


@dataclass
class KrlRequests:
    start: bool = False
    stop: bool = False
    close: bool = False
    strategy: ControlStrategy | None = None


class KrlProgram(ABC):
    """One mailbox convention. ``read`` sees the newest fresh ``$FRI_FRM_INT`` (None when no
    command arrived this cycle) at robot time ``t_s``; ``write`` fills ``$FRI_TO_INT``; the server
    reports what the calls did (``on_open``, ``on_started``, ``on_stopped``, ``on_fallback``)."""

    START = 10

    def __init__(self) -> None:
        self.armed = True
        self.ignored_starts = 0  # start requests seen while disarmed (the remote skipped the handshake)

    def on_open(self, t_s: float = 0.0) -> None:
        self.armed = True

    def on_started(self, t_s: float = 0.0) -> None:
        """friStart entered CMD."""

    def on_stopped(self, t_s: float = 0.0) -> None:
        """friStop on the remote's request (CMD -> MON)."""

    def on_fallback(self) -> None:
        """The KRC left CMD on its own: require a new handshake."""
        self.armed = False

    def _start(self, value: int) -> bool:
        if value != self.START:
            self.armed = True
            return False
        if not self.armed:
            self.ignored_starts += 1
            return False
        return True

    @abstractmethod
    def read(self, frm_int: np.ndarray | None, state: FriState, t_s: float = 0.0) -> KrlRequests: ...

    @abstractmethod
    def write(self, to_int: np.ndarray, state: FriState, strategy: ControlStrategy, ending: bool) -> None: ...


class FriFirstAppProgram(KrlProgram):
    def read(self, frm_int: np.ndarray | None, state: FriState, t_s: float = 0.0) -> KrlRequests:
        req = KrlRequests()
        if frm_int is None:
            return req
        v = int(frm_int[0])
        if state is FriState.CMD:
            req.stop = v != self.START
            if req.stop:
                self.armed = True
        else:
            req.start = self._start(v)
        return req

    def write(self, to_int: np.ndarray, state: FriState, strategy: ControlStrategy, ending: bool) -> None:
        to_int[0] = -1 if ending else 0


class StanfordProgram(KrlProgram):
    STOP = 20
    OPENED, STARTED, CLOSED = 10, 20, 30  # $FRI_TO_INT[16]: the program's state
    POLL_S = 0.05
    MESSAGE_S = 0.3

    def __init__(self, poll_s: float = POLL_S, message_s: float = MESSAGE_S) -> None:
        super().__init__()
        self.poll_s, self.message_s = float(poll_s), float(message_s)
        self.program_state = self.OPENED
        self.close_code = 30
        self._frm15 = self._frm16 = 0  # the mailbox as last written by the remote
        self._next_poll_s = self.message_s

    def on_open(self, t_s: float = 0.0) -> None:
        # a stale close request (the previous run's code, still in the mailbox) must not end this run
        self.close_code = 40 if self._frm16 == 30 else 30
        self.program_state = self.OPENED
        self._next_poll_s = t_s + self.message_s

    def on_started(self, t_s: float = 0.0) -> None:
        self.program_state = self.STARTED
        self._next_poll_s = t_s + self.message_s

    def on_stopped(self, t_s: float = 0.0) -> None:
        if self.program_state != self.CLOSED:  # the stop that friClose makes first keeps "closed"
            self.program_state = self.OPENED
        self._next_poll_s = t_s + self.message_s

    def on_fallback(self) -> None:
        """The KRC left CMD by itself; the program did not call friStop and still reports 20."""

    def read(self, frm_int: np.ndarray | None, state: FriState, t_s: float = 0.0) -> KrlRequests:
        if frm_int is not None:
            self._frm15, self._frm16 = int(frm_int[14]), int(frm_int[15])
        if t_s < self._next_poll_s - 1e-9:
            return KrlRequests()
        self._next_poll_s = t_s + self.poll_s
        v = self._frm16
        req = KrlRequests(strategy=STRATEGY_FROM_KRL_CODE.get(self._frm15))
        if v == self.close_code:
            req.close = True
            self.program_state = self.CLOSED
            self._next_poll_s = t_s + self.message_s
        elif v == self.START:
            if self.program_state != self.STARTED:
                req.start = True  # friStart: the server reports on_started once CMD is entered
            elif state is not FriState.CMD:
                self.ignored_starts += 1  # started as far as the program knows: a stop (20) must come first
        elif v == self.STOP and self.program_state != self.OPENED:
            req.stop = True
            if state is not FriState.CMD:  # friStop after a fallback: nothing to leave, the program is open again
                self.on_stopped(t_s)
        return req

    def write(self, to_int: np.ndarray, state: FriState, strategy: ControlStrategy, ending: bool) -> None:
        to_int[15] = self.CLOSED if ending or state is FriState.OFF else self.program_state
        to_int[14] = self.close_code


def make_krl_program(convention: str, **options: float) -> KrlProgram:
    """The program of ``convention``; ``options`` (stanford: ``poll_s``, ``message_s``)."""
    programs = {"fri_first_app": FriFirstAppProgram, "stanford": StanfordProgram}
    try:
        cls = programs[convention]
    except KeyError:
        raise ValueError(f"unknown KRL mailbox convention {convention!r}; valid: {', '.join(programs)}") from None
    return cls(**options) if cls is StanfordProgram else cls()
