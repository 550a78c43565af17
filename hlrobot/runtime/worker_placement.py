"""Where the worker process runs its next job (``runtime.worker_placement``).

The control loop (and an emulator it runs) is pinned to one CPU; heavy jobs (IK, planning) run in
the worker process. On an idle machine the worker belongs on the other CPUs: the loop keeps its
CPU to itself. When the other CPUs are busy with someone else's CPU-bound work, a worker there
makes three CPU-hungry tasks on two CPUs, and the kernel's load balancing then moves the other
process onto the loop's CPU every few tens of milliseconds (dev VM, traced at 5 ms: the loop missed
enough answers to trip the watchdog in 3 of 3 runs). Run beside the loop instead (SCHED_BATCH: the
loop's wake-ups preempt it), the job takes the loop's spare time and the other process stays
where it is (dev VM, one CPU-bound process: 2 of 3 runs completed, answer rate 0.9966-0.9985,
the start-posture job x2.3 of its standalone time; on the other CPUs: 0 of 3, 0.9922-0.9980).

``auto`` decides per job from how busy the other CPUs were since the previous decision
(``/proc/stat``): more than :data:`BUSY_FRACTION` of their time busy with others' work -> beside the loop.
"Others' work" leaves out this session's own processes (the worker, the emulator: :meth:`add_own`):
the emulator's start-up (imports, the model's compilation) ran on the other CPUs before it pinned
itself, and once counted as a neighbour's load it placed the first IK job beside the loop on an
idle machine (traced: that job's 1-2 s on the loop's CPU delayed the emulator's wake-ups by a
4 ms scheduler tick, 97 times over 1 ms in one 30 s run, and tripped late_cycles). A window
shorter than :data:`MIN_WINDOW_S` keeps the previous decision (jiffies are 10 ms).
"""

from __future__ import annotations

import os
from pathlib import Path

#: the other CPUs busier than this with someone else's work (fraction of their time since the
#: last look) -> the loop's CPU. Low: while the worker ran there too, a CPU-bound neighbour got
#: only part of the time (dev VM: 0.45-0.5 during the start-up job); idle noise is < 0.1
BUSY_FRACTION = 0.25
#: the shortest window [s of one CPU's time] a decision is made from
MIN_WINDOW_S = 0.2
_STAT = Path("/proc/stat")
_HZ = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100  # /proc/stat's jiffies per second


def cpu_times(cpus: tuple[int, ...]) -> tuple[int, int] | None:
    """(busy, total) jiffies summed over ``cpus`` since boot; None where /proc/stat is unavailable."""
    try:
        lines = _STAT.read_text().splitlines()
    except OSError:
        return None
    busy = total = 0
    want = {f"cpu{c}" for c in cpus}
    for line in lines:
        name, _, rest = line.partition(" ")
        if name in want:
            v = [int(x) for x in rest.split()]
            idle = v[3] + (v[4] if len(v) > 4 else 0)  # idle + iowait
            t = sum(v[:8])  # user nice system idle iowait irq softirq steal
            busy += t - idle
            total += t
    return (busy, total) if total else None


def process_jiffies(pid: int) -> int | None:
    """User + system CPU time of process ``pid`` (all its threads) in clock ticks, as /proc/stat counts."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return int(fields[11]) + int(fields[12])


class WorkerPlacement:
    """Chooses the worker's CPUs per job: ``others`` (the CPUs beside the loop's) or ``loop``.

    The measure is the other CPUs' busy time since the previous decision minus what the worker
    itself used there: what someone else keeps them busy with.
    """

    def __init__(self, mode: str, loop_cpus: tuple[int, ...] | None, other_cpus: tuple[int, ...] | None, worker_pid: int | None = None) -> None:
        if mode not in ("auto", "others", "loop"):
            raise ValueError(f"worker placement {mode!r} not allowed; allowed: auto, others, loop")
        self.mode = mode
        self.loop_cpus, self.other_cpus = loop_cpus, other_cpus
        self.worker_pid = worker_pid
        self.own_pids: list[int] = []  # this session's other processes (their time is not a neighbour's)
        self.current = "others"
        self.counts = {"others": 0, "loop": 0}
        self.last_busy: float | None = None
        self._last = self._sample()

    @property
    def active(self) -> bool:
        return bool(self.loop_cpus) and bool(self.other_cpus) and self.worker_pid is not None

    def add_own(self, pid: int) -> None:
        """A process of this session (the emulator): its CPU time is never counted as a neighbour's.
        Its time on the loop's CPU is subtracted too, which errs towards ``others``."""
        self.own_pids.append(pid)
        self._last = self._sample()  # a fresh window: what ran before is not comparable

    def _sample(self) -> tuple[int, int, int, int] | None:
        if not (self.other_cpus and self.worker_pid is not None):
            return None
        t, w = cpu_times(self.other_cpus), process_jiffies(self.worker_pid)
        own = sum(process_jiffies(p) or 0 for p in self.own_pids)
        return None if t is None or w is None else (t[0], t[1], w, own)

    def choose(self) -> str:
        """Where the next job runs (and pin the worker there)."""
        if not self.active:
            return self.current
        where = self.current
        if self.mode != "auto":
            where = self.mode
        else:
            now = self._sample()
            last = self._last
            if now is not None and last is not None and now[1] - last[1] >= MIN_WINDOW_S * _HZ:
                own = (now[2] - last[2] if self.current == "others" else 0) + max(0, now[3] - last[3])  # ours, not a neighbour's
                busy = max(0, now[0] - last[0] - own) / (now[1] - last[1])
                self.last_busy = busy
                where = "loop" if busy > BUSY_FRACTION else "others"
                self._last = now
            elif now is None or last is None:
                self._last = now
        self._apply(where)
        self.counts[where] += 1
        return where

    def _apply(self, where: str) -> None:
        """Pin every thread of the worker to the chosen CPUs (best effort)."""
        if where == self.current:
            return
        cpus = set(self.loop_cpus if where == "loop" else self.other_cpus)  # type: ignore[arg-type]
        try:
            tids = [int(t) for t in os.listdir(f"/proc/{self.worker_pid}/task")]
        except OSError:
            tids = [self.worker_pid]  # type: ignore[list-item]
        for tid in tids:
            try:
                os.sched_setaffinity(tid, cpus)
            except OSError:
                pass
        self.current = where
