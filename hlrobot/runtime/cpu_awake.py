"""Keep the control loop's CPU from halting between cycles (``runtime.keep_cpu_awake``).

    with CpuAwake(cpu=1):   # a helper spins on PAUSE at SCHED_IDLE on CPU 1 while that CPU is ours
        ...

Why: a 1 kHz loop leaves its CPU idle most of each cycle. On a virtual machine an idle vCPU
halts (a hypervisor exit), and the next cycle starts with cold caches and branch predictors:
measured on the 2-vCPU development VM, the Eq. 9 update took 77 us and the safety filter 82 us
after an 800 us sleep against 21 and 20 us with the CPU kept busy, and the runtime + emulator
pair answered 0.9994-0.9996 of the measurements in command mode against 0.995-0.998 without it
(README, Benchmarks). Keeping the CPU busy is what ``idle=poll``, the haltpoll governor's
``guest_halt_poll_ns`` or a held ``/dev/cpu_dma_latency`` do on a tuned host; all need root.

How: ``python -m hlrobot.runtime.cpu_awake CPU`` is a small monitor process that starts the
spinner (a child running ``_cpu_awake.hold``: pinned to CPU, SCHED_IDLE, PAUSE in a loop) and
watches its share of that CPU in ``/proc/<pid>/schedstat`` every 50 ms. An idle-class task runs
only while no other task wants the CPU, and any task that becomes runnable preempts it, so it
takes time from no one; but a *runnable* idle-class task next to a CPU-bound one made the
scheduler miss wake-up preemptions of the loop (measured: wake-up p99 3 ms instead of 60 us),
and a CPU whose only task is idle-class looks idle to the load balancer, which may move
CPU-bound work onto it. So when the spinner's share drops below 15 % for two checks (something
CPU-bound shares the CPU: the loop alone leaves it ~50 %), the monitor stops it (SIGSTOP: not
runnable at all) and tries again after a second.

Costs: the CPU shows busy and draws power while the spinner runs; on a core with two hardware
threads the sibling loses a little throughput (PAUSE keeps that small). Linux only.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

_PR_SET_PDEATHSIG = 1
#: the monitor's period [s], the spinner's share below which it is parked, how long parked
#: (doubling while the contention persists, up to PARK_MAX_S)
CHECK_S, MIN_SHARE, PARK_S, PARK_MAX_S = 0.05, 0.15, 1.0, 16.0


def _child_setup(cpu: int | None, idle: bool):
    def setup() -> None:  # pragma: no cover - runs in the child between fork and exec
        # CPU and class before the interpreter starts: its start-up (~0.1 s of CPU) must not
        # compete with the loop it is meant to help
        try:
            if cpu is not None:
                os.sched_setaffinity(0, {cpu})
            if idle:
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
    """The monitor (and its spinner) holding ``cpu`` awake; :meth:`stop` ends both."""

    def __init__(self, cpu: int, monitor_cpus: tuple[int, ...] | None = None) -> None:
        self.cpu = int(cpu)
        self.monitor_cpus = monitor_cpus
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
        others = sorted(set(os.sched_getaffinity(0)) - {self.cpu}) if self.monitor_cpus is None else list(self.monitor_cpus)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "hlrobot.runtime.cpu_awake", "--monitor", str(self.cpu)], stdin=subprocess.DEVNULL,
            preexec_fn=_child_setup(others[0] if others else None, idle=False), close_fds=True,
            process_group=0,  # Ctrl-C reaches the parent only; it stops this helper (same session: same autogroup)
        )
        return self

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5.0)
        self.proc = None

    def __enter__(self) -> "CpuAwake":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _schedstat(pid: int) -> tuple[int, int]:
    """(on-CPU ns, waiting-on-the-runqueue ns) of ``pid``."""
    with open(f"/proc/{pid}/schedstat") as fh:
        run, wait, _ = fh.read().split()
    return int(run), int(wait)


def monitor(cpu: int) -> int:
    """Run the spinner on ``cpu`` and park it while something CPU-bound shares that CPU."""
    spinner = subprocess.Popen([sys.executable, "-m", "hlrobot.runtime.cpu_awake", str(cpu)], stdin=subprocess.DEVNULL,
                               preexec_fn=_child_setup(cpu, idle=True), close_fds=True)
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    low, parked_until, park_s, calm_since = 0, 0.0, PARK_S, time.monotonic()
    try:
        last = _schedstat(spinner.pid)
        while not stop["now"] and spinner.poll() is None:
            time.sleep(CHECK_S)
            now = time.monotonic()
            if parked_until:
                if now < parked_until:
                    continue
                parked_until, low = 0.0, 0
                spinner.send_signal(signal.SIGCONT)
                last = _schedstat(spinner.pid)
                calm_since = now
                continue
            cur = _schedstat(spinner.pid)
            run, wait = cur[0] - last[0], cur[1] - last[1]
            last = cur
            share = run / (run + wait) if run + wait > 0 else 1.0
            low = low + 1 if share < MIN_SHARE else 0
            if low >= 2:
                spinner.send_signal(signal.SIGSTOP)
                # contention right after a park: park longer (a CPU-bound neighbour that stays)
                park_s = min(PARK_MAX_S, 2.0 * park_s) if now - calm_since < 2.0 * CHECK_S + 0.5 else PARK_S
                parked_until = now + park_s
                calm_since = parked_until + 2.0 * CHECK_S
            elif share >= MIN_SHARE and now - calm_since > 5.0:
                park_s = PARK_S  # long calm: back to short parks
    except OSError:
        pass
    finally:
        if spinner.poll() is None:
            spinner.kill()
            spinner.wait(5.0)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args and args[0] == "--monitor" and len(args) == 2 and args[1].isdigit():
        return monitor(int(args[1]))
    if len(args) != 1 or not args[0].isdigit():
        print("usage: python -m hlrobot.runtime.cpu_awake [--monitor] CPU", file=sys.stderr)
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
