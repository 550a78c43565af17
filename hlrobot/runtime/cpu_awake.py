"""Keep the control loop's CPU from halting between cycles (``runtime.keep_cpu_awake``).

    with CpuAwake(cpu=1):   # a helper process spins on PAUSE at SCHED_IDLE on CPU 1
        ...

Why: a 1 kHz loop leaves its CPU idle ~80 % of each cycle. On a virtual machine an idle vCPU
halts (a hypervisor exit), and the next cycle starts with cold caches and branch predictors:
measured on the 2-vCPU development VM, the Eq. 9 update took 77 us and the safety filter 82 us
after an 800 us sleep against 21 and 20 us with the CPU kept busy, and the emulator's send
jitter p99 went from 257 to 82-116 us (README, Benchmarks). Keeping the CPU busy is what
``idle=poll`` or a held ``/dev/cpu_dma_latency`` do on a tuned real-time host; both need root.

What it costs and what it cannot do: the helper runs under SCHED_IDLE, so it runs only while no
other task wants that CPU, and any task that becomes runnable preempts it at once (the kernel
preempts an idle-class task on every wake-up of a normal one): it takes no CPU time from anyone.
The CPU shows as busy, draws power, and on a core with two hardware threads the sibling loses a
little throughput (PAUSE keeps that small). Linux only; elsewhere it reports why and does nothing.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys

_PR_SET_PDEATHSIG = 1


def _idle_child(cpu: int):
    def setup() -> None:  # pragma: no cover - runs in the child between fork and exec
        # idle class and the target CPU before the interpreter even starts: its start-up (~0.1 s of
        # CPU) must not compete with the loop it is meant to help
        try:
            os.sched_setaffinity(0, {cpu})
            os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
        except (AttributeError, OSError):
            pass
        try:
            import ctypes

            ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass

    return setup


class CpuAwake:
    """A helper process holding ``cpu`` awake; :meth:`stop` (or leaving the block) ends it."""

    def __init__(self, cpu: int) -> None:
        self.cpu = int(cpu)
        self.proc: subprocess.Popen | None = None
        self.problem: str | None = None

    def start(self) -> "CpuAwake":
        if not sys.platform.startswith("linux"):
            self.problem = "keep_cpu_awake needs Linux (SCHED_IDLE)"
            return self
        try:
            from hlrobot.runtime import _cpu_awake  # noqa: F401 - fail here, not in the child
        except ImportError as exc:
            self.problem = f"the compiled helper is not built ({exc}); reinstall (pip install -e .)"
            return self
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "hlrobot.runtime.cpu_awake", str(self.cpu)], stdin=subprocess.DEVNULL,
            preexec_fn=_idle_child(self.cpu), close_fds=True,
        )
        return self

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(5.0)
        self.proc = None

    def __enter__(self) -> "CpuAwake":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or not args[0].isdigit():
        print("usage: python -m hlrobot.runtime.cpu_awake CPU", file=sys.stderr)
        return 2
    from hlrobot.runtime._cpu_awake import hold

    try:
        hold(int(args[0]))
    except OSError as exc:
        print(f"hlrobot.runtime.cpu_awake: cannot hold CPU {args[0]}: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
