"""One printed line per state change of the runtime, from the events it publishes.

The reliable publisher thread hands every event it sends to :class:`EventLines` (off the loop
thread), which prints the ones an operator must see, each once: a watchdog trip (with "re-arm
needed"), a re-arm or a refused one, a safety hold's onset, the robot link entering or leaving
command mode, an exception in the loop. A motion's end (an abort with its reason) is printed by
the command that ran it (run, serve, demo, experiment), not here: once. Repeats of one safety
violation (``repeats`` > 0) and routine events (plans, metrics, acks) are not printed. A line is
one write, so it does not interleave with the command's own lines.
"""

from __future__ import annotations

import sys
from typing import Any, Callable


def _write_line(line: str) -> None:
    sys.stderr.write(line + "\n")  # one call: the line and its newline together
    sys.stderr.flush()


class EventLines:
    def __init__(self, prefix: str, say: Callable[[str], None] | None = None) -> None:
        self.prefix = prefix
        self._say = say or _write_line
        self.printed: list[str] = []

    def __call__(self, key: str, kind: str, body: Any) -> None:
        line = self.line(key, kind, body)
        if line:
            line = f"{self.prefix}: {line}"
            if len(self.printed) < 1000:
                self.printed.append(line)
            self._say(line)

    @staticmethod
    def line(key: str, kind: str, body: Any) -> str:
        """The line for one event ('' for events not printed)."""
        if not isinstance(body, dict):
            return ""
        if kind == "watchdog" and isinstance(body.get("event"), dict):
            e = body["event"]
            detail = f": {e['detail']}" if e.get("detail") else ""
            if e.get("event") == "trip":
                return f"watchdog tripped ({e.get('reason')}{detail}) at robot time {e.get('t_s', 0.0):.3f} s; the arm holds, re-arm needed (`hlrobot rearm`)"
            if e.get("event") == "rearm":
                return f"watchdog re-armed at robot time {e.get('t_s', 0.0):.3f} s"
            if e.get("event") == "rearm_refused":
                return f"re-arm refused ({e.get('reason')}{detail})"
            return ""
        if kind == "safety_event":
            if body.get("action") != "hold" or body.get("repeats"):
                return ""
            what = body.get("joint") or body.get("axis") or ""
            return (f"safety hold: {body.get('check')} {what} {body.get('value')} beyond {body.get('limit')} {body.get('unit') or ''}".rstrip()
                    + f" at robot time {body.get('t_s', 0.0):.3f} s")
        if kind == "link_mode":
            return f"robot link: {body.get('mode')} mode at robot time {body.get('t_s', 0.0):.3f} s" + (f" ({body['why']})" if body.get("why") else "")
        if kind == "runtime_exception":
            return f"exception in the loop: {body.get('type')}: {body.get('message')}"
        return ""
