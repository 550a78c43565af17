"""``hlrobot plot FILE --out PNG``: reference vs real end-effector position and velocity (cf. the paper's Fig. 4).

FILE is a recording from ``hlrobot record`` that holds the ``ee`` and ``reference`` topics
(e.g. ``hlrobot record --out run.jsonl``). The figure has one column per axis (x, y, z), the
position on top and the velocity below, reference dashed, real solid.
The figure itself is :func:`hlrobot.app.tracking_figure.render_tracking_png` (the demo draws it
from a finished motion).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plot", help="plot reference vs real EE position and velocity of a recording to PNG (Fig. 4-like)")
    p.add_argument("file", type=Path, metavar="FILE", help="recording with the ee and reference topics")
    p.add_argument("--out", type=Path, required=True, help="PNG file to write")
    p.add_argument("--title", default="", help="figure title (default: the file name)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from hlrobot.app.tracking_figure import render_tracking_png
    from hlrobot.bus.recording import RecordingError, read_recording
    from hlrobot.bus.tracking import TrackingDataError, TrackingSeries

    try:
        rec = read_recording(args.file)
        series = TrackingSeries.from_recording(rec)
    except (RecordingError, TrackingDataError) as exc:
        print(f"hlrobot plot: {exc}", file=sys.stderr)
        return 1
    render_tracking_png(series, args.out, args.title or args.file.name)
    torn = " (a torn last line was dropped)" if rec.torn_tail else ""
    print(f"hlrobot plot: {len(series.t_s)} samples from {args.file}{torn} -> {args.out}")
    return 0
