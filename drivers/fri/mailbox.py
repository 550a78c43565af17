"""KRL mailbox conventions: how the remote asks the robot's KRL program to start or stop command mode.

FRI 1 has no protocol message for "start command mode": the KRL program on the KRC calls
``friStart``/``friStop`` and selects ``$stiffness.strategy`` itself, and every stack ships its own
KRL program that watches the mailbox the remote fills (``$FRI_FRM_INT``) and reports back through
``$FRI_TO_INT``. A :class:`MailboxConvention` encodes one such agreement; pick it with the
``driver.fri.mailbox`` config key. KRL indices below are 1-based as in KRL; ``krl_int[i - 1]``
is ``$FRI_..._INT[i]``.

The driver decides *what* it wants (:class:`MailboxRequest`) and *which* strategy; the convention
only writes the mailbox entries it owns and interprets what the KRL program reports. The FRI
interface state (``intf.state``) and ``robot.control`` in the measurement stay authoritative: a
convention's report is used for diagnostics and for the KRL's "quit" signal only.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from enum import IntEnum
from typing import ClassVar

import numpy as np

from drivers.fri.constants import KRL_STRATEGY_CODE, ControlStrategy


class MailboxRequest(IntEnum):
    """What the remote currently asks of the KRL program."""

    IDLE = 0  # keep the link in MON; no start requested (yet)
    START = 1  # enter command mode (friStart) in the requested strategy
    STOP = 2  # return to monitor mode (friStop)
    CLOSE = 3  # end the KRL program's FRI session (friClose), where the convention has a close request


class MailboxConvention(ABC):
    """One KRL program's mailbox agreement. Stateless: it maps a request onto mailbox entries."""

    #: Registry name, the value of ``driver.fri.mailbox``.
    name: ClassVar[str]
    #: Whether the remote can choose the control strategy through the mailbox (otherwise the KRL
    #: program fixes it and the driver can only check that it matches).
    selects_strategy: ClassVar[bool]

    #: Whether the KRL program has a close request (MailboxRequest.CLOSE); others treat it as STOP.
    can_close: ClassVar[bool] = False

    @abstractmethod
    def write(self, frm_int: np.ndarray, request: MailboxRequest, strategy: ControlStrategy, to_int: np.ndarray | None = None) -> None:
        """Fill the entries this convention owns in the outgoing ``$FRI_FRM_INT`` (int32[16]);
        ``to_int`` is the newest ``$FRI_TO_INT`` (a close request may need what it reports)."""

    def stop_before_start(self, to_int: np.ndarray) -> bool:
        """True when the KRL program still counts itself started (after a fallback) and must
        see a stop before it acts on a start again."""
        return False

    def closed(self, to_int: np.ndarray) -> bool:
        """True once the KRL program reports that it closed FRI."""
        return False

    def krl_strategy(self, to_int: np.ndarray) -> ControlStrategy | None:
        """The strategy the KRL program reports in ``$FRI_TO_INT``; None if the convention has none."""
        return None

    def krl_quit(self, to_int: np.ndarray) -> bool:
        """True when the KRL program tells the remote to give up (closing, aborted)."""
        return False

    def describe(self, to_int: np.ndarray, frm_int: np.ndarray) -> dict[str, int]:
        """The mailbox entries this convention uses, for diagnostics (``"FRI_TO_INT[16]": 20``)."""
        return {}


class FriFirstApp(MailboxConvention):
    """KUKA's friFirstApp: ``$FRI_FRM_INT[1]`` = 1 (alive) each cycle, 10 to request friStart.

    ``$FRI_TO_INT[1]`` = -1 tells the remote to quit. The KRL program fixes the strategy.
    Stopping is not part of KUKA's sample; this driver writes 1 again to ask for friStop, and a KRL
    program (or the emulator) that supports stopping must call friStop when it reads a value other
    than 10 while in CMD.
    """

    name = "fri_first_app"
    selects_strategy = False
    ALIVE = 1
    START = 10
    QUIT = -1

    def write(self, frm_int: np.ndarray, request: MailboxRequest, strategy: ControlStrategy, to_int: np.ndarray | None = None) -> None:
        frm_int[0] = self.START if request is MailboxRequest.START else self.ALIVE

    def krl_quit(self, to_int: np.ndarray) -> bool:
        return int(to_int[0]) == self.QUIT

    def describe(self, to_int: np.ndarray, frm_int: np.ndarray) -> dict[str, int]:
        return {"FRI_FRM_INT[1]": int(frm_int[0]), "FRI_TO_INT[1]": int(to_int[0])}


class Stanford(MailboxConvention):
    """Stanford FRI Library (``FRIControl.src``; spec: fri1-protocol.md).

    Remote -> KRL: ``$FRI_FRM_INT[15]`` = strategy (10 joint position, 20 Cartesian impedance,
    30 joint impedance), read at friStart; ``$FRI_FRM_INT[16]`` = 10 start, 20 stop, 0 idle, or
    the close code. KRL -> remote: ``$FRI_TO_INT[16]`` = the program's state, 10 open (after
    friOpen/friStop), 20 started, 30 closed; ``$FRI_TO_INT[15]`` = the close code (30, or 40
    when a stale 30 was in the mailbox at program start). The program keeps reporting 20 after
    the KRC fell back to MON by itself: a stop must come before a new start. Closing writes the
    close code back (as the library does), which ends the program's FRI session (friClose).
    A reported "closed" is the KRL's quit signal.
    """

    name = "stanford"
    selects_strategy = True
    can_close = True
    STRATEGY_INDEX = 14  # $FRI_FRM_INT[15]; $FRI_TO_INT[15] is the close code
    COMMAND_INDEX = 15  # $FRI_FRM_INT[16] / $FRI_TO_INT[16]
    REQUEST_CODE = {MailboxRequest.IDLE: 0, MailboxRequest.START: 10, MailboxRequest.STOP: 20}
    KRL_OPEN, KRL_STARTED, KRL_CLOSED = 10, 20, 30
    CLOSE_CODES = (30, 40)

    def write(self, frm_int: np.ndarray, request: MailboxRequest, strategy: ControlStrategy, to_int: np.ndarray | None = None) -> None:
        frm_int[self.STRATEGY_INDEX] = KRL_STRATEGY_CODE.get(strategy, 0)
        if request is MailboxRequest.CLOSE:
            code = int(to_int[self.STRATEGY_INDEX]) if to_int is not None else 0
            frm_int[self.COMMAND_INDEX] = code if code in self.CLOSE_CODES else self.REQUEST_CODE[MailboxRequest.STOP]
        else:
            frm_int[self.COMMAND_INDEX] = self.REQUEST_CODE[request]

    def stop_before_start(self, to_int: np.ndarray) -> bool:
        return int(to_int[self.COMMAND_INDEX]) == self.KRL_STARTED

    def closed(self, to_int: np.ndarray) -> bool:
        return int(to_int[self.COMMAND_INDEX]) == self.KRL_CLOSED

    def krl_quit(self, to_int: np.ndarray) -> bool:
        return int(to_int[self.COMMAND_INDEX]) == self.KRL_CLOSED

    def describe(self, to_int: np.ndarray, frm_int: np.ndarray) -> dict[str, int]:
        return {
            "FRI_FRM_INT[15]": int(frm_int[self.STRATEGY_INDEX]),
            "FRI_FRM_INT[16]": int(frm_int[self.COMMAND_INDEX]),
            "FRI_TO_INT[15]": int(to_int[self.STRATEGY_INDEX]),
            "FRI_TO_INT[16]": int(to_int[self.COMMAND_INDEX]),
        }


class RosKukaLwr(MailboxConvention):
    """ROS ``kuka-lwr`` stack: ``$FRI_FRM_INT[1]`` = strategy (10/20/30), ``$FRI_FRM_INT[2]`` = 1 start / 0 stop.

    The KRL acknowledges in ``$FRI_TO_INT[2]``; it reports no strategy and no quit signal.
    """

    name = "ros_kuka_lwr"
    selects_strategy = True

    def write(self, frm_int: np.ndarray, request: MailboxRequest, strategy: ControlStrategy, to_int: np.ndarray | None = None) -> None:
        frm_int[0] = KRL_STRATEGY_CODE.get(strategy, 0)
        frm_int[1] = 1 if request is MailboxRequest.START else 0

    def describe(self, to_int: np.ndarray, frm_int: np.ndarray) -> dict[str, int]:
        return {"FRI_FRM_INT[1]": int(frm_int[0]), "FRI_FRM_INT[2]": int(frm_int[1]), "FRI_TO_INT[2]": int(to_int[1])}


#: Registry: config name -> convention class. ``driver.fri.mailbox`` lists the same names.
MAILBOX_CONVENTIONS: dict[str, type[MailboxConvention]] = {c.name: c for c in (FriFirstApp, Stanford, RosKukaLwr)}


def make_mailbox(name: str) -> MailboxConvention:
    """The convention registered as ``name``; the error lists the valid names."""
    try:
        return MAILBOX_CONVENTIONS[name]()
    except KeyError:
        valid = ", ".join(sorted(MAILBOX_CONVENTIONS))
        raise ValueError(f"unknown KRL mailbox convention {name!r}; valid conventions: {valid}") from None
