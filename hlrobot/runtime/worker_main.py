"""The worker process of :mod:`hlrobot.runtime.worker`: read a job, run it, send the outcome.

``python -m hlrobot.runtime.worker_main [--cpus 0,1]``. Jobs come on stdin, outcomes go on the
original stdout (frames: 8-byte little-endian length + pickle); anything the jobs print goes to
stderr. The process runs under ``SCHED_BATCH`` (Linux): a CPU-bound job keeps its fair share but
does not preempt the control loop when it wakes. It exits at EOF on stdin.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pickle
import sys
import traceback

from hlrobot.runtime.worker import _LEN


def _read_exact(f, n: int) -> bytes | None:
    data = f.read(n)
    return data if data is not None and len(data) == n else None


def _batch_scheduling(cpus: str | None) -> None:
    if cpus:
        try:
            os.sched_setaffinity(0, {int(c) for c in cpus.split(",")})
        except (AttributeError, OSError, ValueError) as exc:
            print(f"hlrobot worker: CPU affinity {cpus} refused: {exc}", file=sys.stderr)
    try:
        os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
    except (AttributeError, OSError):
        pass


def _resolve(target: str):
    module, _, name = target.partition(":")
    obj = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m hlrobot.runtime.worker_main")
    p.add_argument("--cpus", help="comma-separated CPU affinity")
    args = p.parse_args(argv)
    _batch_scheduling(args.cpus)
    jobs_in = sys.stdin.buffer
    out = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    sys.stdout = sys.stderr  # a job that prints must not corrupt the frames
    while True:
        head = _read_exact(jobs_in, _LEN.size)
        if head is None:
            return 0
        body = _read_exact(jobs_in, _LEN.unpack(head)[0])
        if body is None:
            return 0
        target = "?"
        try:
            target, a, kw = pickle.loads(body)
            outcome: tuple = ("ok", _resolve(target)(*a, **kw), "")
        except BaseException as exc:  # noqa: BLE001 - every failure goes back to the caller
            trace = traceback.format_exc()
            try:
                pickle.dumps(exc)
                outcome = ("error", exc, trace)
            except Exception:  # noqa: BLE001 - an exception that does not pickle
                outcome = ("error", RuntimeError(f"{type(exc).__name__}: {exc}"), trace)
        try:
            payload = pickle.dumps(outcome, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:  # noqa: BLE001 - a result that does not pickle
            payload = pickle.dumps(("error", RuntimeError(f"job {target}: its result cannot be sent back: {exc}"), ""))
        out.write(_LEN.pack(len(payload)) + payload)
        out.flush()


if __name__ == "__main__":
    sys.exit(main())
