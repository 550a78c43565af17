"""``hlrobot echo KEYEXPR``: print what the bus carries (like z_sub), pretty JSON with its rate.

KEYEXPR is relative to the robot's root (``state``, ``safety/**``, ``*``) unless it starts with
the key prefix. Each sample prints as ``<key>  [<rate> Hz]`` and its payload (indented JSON; the
raw text with ``--raw``). The rate is per key, over the last second.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import deque


def register(sub: argparse._SubParsersAction) -> None:
    from hlrobot.cli.arg_types import non_negative_float, non_negative_int
    from hlrobot.bus.tool_args import add_bus_arguments

    p = sub.add_parser("echo", help="print the samples of a key expression on the bus (pretty JSON, rate per key)")
    p.add_argument("keyexpr", metavar="KEYEXPR", help="e.g. state, safety/event, '**' (everything of the robot; '*' is one level only), 'hlrobot/lwr/**'")
    p.add_argument("--raw", action="store_true", help="print payloads as received, one line each")
    p.add_argument("--count", type=non_negative_int, default=0, help="stop after N samples (0: run until Ctrl-C)")
    p.add_argument("--duration", type=non_negative_float, default=0.0, help="stop after this many seconds (0: no limit)")
    add_bus_arguments(p)
    p.set_defaults(func=_run)


class RateMeter:
    """Samples per second of each key over a sliding one-second window."""

    def __init__(self, window_s: float = 1.0) -> None:
        self.window_ns = int(window_s * 1e9)
        self._times: dict[str, deque[int]] = {}

    def add(self, key: str, t_ns: int) -> float:
        q = self._times.setdefault(key, deque())
        q.append(t_ns)
        while q and t_ns - q[0] > self.window_ns:
            q.popleft()
        span = (q[-1] - q[0]) / 1e9
        return (len(q) - 1) / span if span > 0 else 0.0


def _run(args: argparse.Namespace) -> int:
    import queue

    from hlrobot.bus.tool_args import SILENCE_HINT_S, open_tool_session, silence_hint

    session, bus, keys = open_tool_session(args)
    expr = keys.resolve(args.keyexpr)
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    # a tool, not the runtime: a callback thread is fine here, and lets the main thread time out
    sub = session.declare_subscriber(expr, lambda s: inbox.put((time.monotonic_ns(), str(s.key_expr), s.payload.to_bytes(), str(s.encoding))))
    print(f"hlrobot echo: listening on {expr}", file=sys.stderr, flush=True)
    meter, n, t_end = RateMeter(), 0, time.monotonic() + args.duration if args.duration > 0 else None
    t_hint: float | None = time.monotonic() + SILENCE_HINT_S
    try:
        while not args.count or n < args.count:
            timeout = None if t_end is None else t_end - time.monotonic()
            if timeout is not None and timeout <= 0:
                break
            if t_hint is not None:
                timeout = max(0.0, min(t_hint - time.monotonic(), timeout if timeout is not None else math.inf))
            try:
                t_ns, key, payload, encoding = inbox.get(timeout=timeout)
            except queue.Empty:
                if t_hint is not None and time.monotonic() >= t_hint:
                    print(silence_hint("echo", args, bus, expr), file=sys.stderr, flush=True)
                    t_hint = None
                    continue
                break
            t_hint = None
            n += 1
            rate = meter.add(key, t_ns)
            print(f"{key}  [{rate:.1f} Hz]  ({encoding})")
            print(_pretty(payload, args.raw), flush=True)
    finally:
        sub.undeclare()
        session.close()
    return 0


def _pretty(payload: bytes, raw: bool) -> str:
    text = payload.decode("utf-8", errors="replace")
    if raw:
        return text
    try:
        return json.dumps(json.loads(text), indent=2)
    except ValueError:
        return text
