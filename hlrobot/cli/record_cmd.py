"""``hlrobot record [KEYEXPR] --out FILE``: append the samples of a key expression to a recording.

``FILE.mcap``: MCAP (hlrobot.bus.mcap_recording), one channel per key with its topic's JSON
Schema, for Foxglove Studio and the ``mcap`` CLI; a new file each time. Any other name: JSON
Lines (hlrobot.bus.recording), appended to. Both are written in chunks of ``--chunk-messages`` samples or
``--chunk-s`` seconds, each flushed and fsynced: a recorder killed (even with SIGKILL) loses
at most its last chunk, and the file reads back with ``read_recording`` (a torn last line is
dropped). Stops on Ctrl-C/SIGTERM, ``--count`` or ``--duration``, writing what it holds.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    from hlrobot.cli.arg_types import non_negative_float, non_negative_int
    from hlrobot.bus.tool_args import add_bus_arguments

    p = sub.add_parser("record", help="append a key expression's samples to a JSON Lines recording (crash-safe chunks)")
    p.add_argument("keyexpr", metavar="KEYEXPR", nargs="?", default="**",
                   help="default '**': everything of the robot, two-level keys (goal/result, safety/event) included; "
                   "e.g. ee, 'safety/**', 'hlrobot/lwr/**' ('*' is one level only, as in Zenoh)")
    p.add_argument("--out", type=Path, required=True,
                   help="recording file: NAME.mcap for MCAP (Foxglove Studio, mcap CLI; a new file), else JSON Lines (appended to)")
    p.add_argument("--chunk-messages", type=int, default=100, help="write+fsync every N samples (default 100)")
    p.add_argument("--chunk-s", type=float, default=0.5, help="... or every T seconds (default 0.5)")
    p.add_argument("--count", type=non_negative_int, default=0, help="stop after N samples (0: no limit)")
    p.add_argument("--duration", type=non_negative_float, default=0.0, help="stop after this many seconds (0: no limit)")
    add_bus_arguments(p)
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import queue

    from hlrobot.bus.recording import RecordingError, RecordingWriter
    from hlrobot.bus.tool_args import SILENCE_HINT_S, open_tool_session, silence_hint

    if args.chunk_messages < 1 or not args.chunk_s > 0:
        print(f"hlrobot record: --chunk-messages must be >= 1 and --chunk-s > 0 (got {args.chunk_messages}, {args.chunk_s})", file=sys.stderr)
        return 2
    parent = args.out.expanduser().resolve().parent
    if not parent.is_dir():
        print(f"hlrobot record: --out {args.out}: the folder {parent} does not exist", file=sys.stderr)
        return 2
    session, bus, keys = open_tool_session(args)
    expr = keys.resolve(args.keyexpr)
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    try:
        if args.out.suffix.lower() == ".mcap":  # for Foxglove Studio and the mcap CLI, a JSON Schema per topic
            from hlrobot.bus.mcap_recording import McapRecordingWriter

            writer = McapRecordingWriter(args.out, expr, args.chunk_messages, args.chunk_s, root=keys.root)
        else:
            writer = RecordingWriter(args.out, expr, args.chunk_messages, args.chunk_s)
    except RecordingError as exc:
        session.close()
        print(f"hlrobot record: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        session.close()
        print(f"hlrobot record: --out {args.out}: cannot write there: {exc.strerror or exc}", file=sys.stderr)
        return 2
    sub = session.declare_subscriber(expr, lambda s: inbox.put((time.monotonic_ns(), str(s.key_expr), s.payload.to_bytes(), str(s.encoding))))
    print(f"hlrobot record: {expr} -> {args.out}", file=sys.stderr, flush=True)
    n, t_end = 0, time.monotonic() + args.duration if args.duration > 0 else None
    t_hint: float | None = time.monotonic() + SILENCE_HINT_S
    try:
        while not stop and (not args.count or n < args.count):
            if t_hint is not None and n == 0 and time.monotonic() >= t_hint:
                print(silence_hint("record", args, bus, expr), file=sys.stderr, flush=True)
                t_hint = None
            wait = min(writer.seconds_until_due() or args.chunk_s, 1.0 if t_hint is not None else math.inf)
            if t_end is not None:
                wait = min(wait, t_end - time.monotonic())
                if wait <= 0:
                    break
            try:
                t_ns, key, payload, encoding = inbox.get(timeout=max(wait, 0.001))
                writer.write(key, payload, encoding, t_ns)
                n += 1
            except queue.Empty:
                pass
            writer.flush_if_due()
    except KeyboardInterrupt:
        pass
    finally:
        sub.undeclare()
        writer.close()
        session.close()
    print(f"hlrobot record: {writer.messages} samples in {writer.chunks} chunks to {args.out}", file=sys.stderr)
    return 0
