"""Heavy work (IK, planning, trajectory building) in a process of its own, beside the loop.

    worker = Worker.start(cpus=(0,))
    job = worker.submit("hlrobot.app.jobs:prepare_motion", robot_cfg, ...)
    result = loop.run_until(job)      # the loop answers the robot until the job is done
    worker.close()

Why a process: IK and planning are Python (scipy, Pinocchio); in a thread they hold the GIL
for most of their run, so the loop waits for the GIL instead of answering the robot, and at a
low thread priority the work itself starved under load (45-200 s for a 6 s job). A process has
its own interpreter, runs at normal weight under ``SCHED_BATCH`` (it never preempts the loop on a
wake-up, and keeps a fair share of the CPU, so under load it slows by the machine's load, not
without bound), and can be kept off the loop's CPU.

The loop never blocks on the worker in realtime: :meth:`Job.done` reads what the pipe holds
without waiting (results of megabytes arrive in many small reads over several cycles) and the
result is unpickled once complete. Jobs are module-level functions named ``"module:function"``
with picklable arguments; their exception is raised again in the caller, with the worker's
traceback attached as a note.

Frames on both pipes: an 8-byte little-endian length, then a pickle.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import time
from typing import Any

_LEN = struct.Struct("<Q")
_PIPE_BYTES = 1 << 20  # ask for 1 MiB pipes (Linux; unprivileged up to /proc/sys/fs/pipe-max-size)
#: at most this much of an answer is read per poll (~30 us of copying; a 1 MB answer takes 4 cycles)
PUMP_BYTES = 1 << 18
_PR_SET_PDEATHSIG = 1


class WorkerError(RuntimeError):
    """The worker process failed (died, or sent what this side cannot read)."""


class WorkerTimeout(WorkerError):
    """A job did not finish within the time the caller allowed."""


def _die_with_parent() -> None:  # pragma: no cover - runs in the child between fork and exec
    try:
        import ctypes

        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _grow_pipe(fd: int) -> None:
    if hasattr(fcntl, "F_SETPIPE_SZ"):
        try:
            fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, _PIPE_BYTES)
        except OSError:
            pass


class Job:
    """One submitted job; poll :meth:`done` (never blocks) or wait with :meth:`result`."""

    def __init__(self, worker: "Worker", name: str) -> None:
        self.worker = worker
        self.name = name
        self.t_submit = time.monotonic()
        self.t_done: float | None = None
        self._buf = bytearray()  # the length prefix
        self._need: int | None = None
        self._frame = memoryview(b"")  # the answer, preallocated once its length is known
        self._got = 0
        self._outcome: tuple | None = None

    def done(self) -> bool:
        """Read what has arrived (non-blocking); True once the whole result is here."""
        if self._outcome is None:
            self._pump()
        return self._outcome is not None

    def _pump(self) -> None:
        """Read what has arrived, at most :data:`PUMP_BYTES` per call: the loop polls between two
        cycles, and a large answer (a trajectory, ~1 MB) read at once cost it a cycle or two."""
        raw, chunk = self.worker._raw, self.worker._chunk
        budget = PUMP_BYTES
        while self._outcome is None and budget > 0:
            if self._need is None:
                view = chunk[: _LEN.size - len(self._buf)]  # the length prefix first
            else:
                view = self._frame[self._got : min(self._need, self._got + budget)]  # straight into the frame: no appends, no copies
            try:
                n = raw.readinto(view)  # into preallocated memory (a view, nothing copied)
            except OSError as exc:
                self._fail(f"reading from the worker failed: {exc}")
                return
            if n is None:  # would block: nothing more now
                return
            if n == 0:
                self._fail("the worker process exited")
                return
            budget -= n
            if self._need is None:
                self._buf += chunk[:n]
                if len(self._buf) == _LEN.size:
                    self._need = _LEN.unpack_from(self._buf, 0)[0]
                    self._frame = memoryview(bytearray(self._need))
                    self._got = 0
            else:
                self._got += n
            if self._need is not None and self._got == self._need:
                self._take_frame()

    def _take_frame(self) -> None:
        try:
            self._outcome = pickle.loads(self._frame)
        except Exception as exc:  # noqa: BLE001 - anything the worker sent that does not load
            self._outcome = ("error", WorkerError(f"job {self.name}: cannot read the worker's answer: {exc}"), "")
        self._frame = memoryview(b"")
        self.t_done = time.monotonic()
        self.worker._job = None

    def _fail(self, why: str) -> None:
        try:  # EOF comes a moment before the exit status: wait briefly so the message can name it
            code = self.worker.proc.wait(1.0)
        except subprocess.TimeoutExpired:
            code = None
        self._outcome = ("error", WorkerError(f"job {self.name}: {why}" + (f" (exit code {code})" if code is not None else "")), "")
        self.t_done = time.monotonic()
        self.worker._job = None

    def result(self, timeout_s: float | None = None) -> Any:
        """The job's return value (waits for it); its exception is raised here."""
        give_up = None if timeout_s is None else time.monotonic() + timeout_s
        fd = self.worker.result_fd
        while not self.done():
            left = None if give_up is None else give_up - time.monotonic()
            if left is not None and left <= 0:
                raise WorkerTimeout(f"did not finish within {timeout_s:g} s")
            select.select((fd,), (), (), left)
        kind, value, trace = self._outcome  # type: ignore[misc]
        if kind == "ok":
            return value
        if trace and isinstance(value, BaseException):
            value.add_note(f"in the worker process:\n{trace}")
        raise value

    @property
    def elapsed_s(self) -> float:
        return (self.t_done or time.monotonic()) - self.t_submit


class Worker:
    """One worker process, one job at a time. :meth:`start`, :meth:`submit`, :meth:`close`."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.result_fd = proc.stdout.fileno()  # type: ignore[union-attr]
        os.set_blocking(self.result_fd, False)
        self._raw = open(self.result_fd, "rb", buffering=0, closefd=False)  # readinto returns None when empty
        self._chunk = memoryview(bytearray(1 << 16))
        self._job: Job | None = None

    @classmethod
    def start(cls, cpus: tuple[int, ...] | None = None) -> "Worker":
        """Start ``python -m hlrobot.runtime.worker_main`` (it imports the project in the
        background while the caller goes on). ``cpus``: its CPU affinity (None: any)."""
        cmd = [sys.executable, "-m", "hlrobot.runtime.worker_main"]
        if cpus:
            cmd += ["--cpus", ",".join(str(c) for c in cpus)]
        proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=None, close_fds=True,
            preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None,
            process_group=0,  # Ctrl-C reaches the parent only; same session: same autogroup (sim_server/process.py)
        )
        _grow_pipe(proc.stdin.fileno())  # type: ignore[union-attr]
        _grow_pipe(proc.stdout.fileno())  # type: ignore[union-attr]
        return cls(proc)

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def submit(self, target: str, *args: Any, **kwargs: Any) -> Job:
        """Run ``target`` ("module:function") with these arguments in the worker."""
        if self._job is not None:
            raise WorkerError(f"the worker is busy with job {self._job.name}; wait for it before submitting {target}")
        if not self.alive:
            raise WorkerError(f"the worker process exited (code {self.proc.returncode}); cannot run {target}")
        payload = pickle.dumps((target, args, kwargs), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            self.proc.stdin.write(_LEN.pack(len(payload)) + payload)  # type: ignore[union-attr]
            self.proc.stdin.flush()  # type: ignore[union-attr]
        except (BrokenPipeError, OSError) as exc:
            raise WorkerError(f"cannot send job {target} to the worker: {exc}") from exc
        self._job = Job(self, target)
        return self._job

    def call(self, target: str, *args: Any, timeout_s: float | None = None, **kwargs: Any) -> Any:
        """Submit and wait (for callers that do not run a loop meanwhile)."""
        return self.submit(target, *args, **kwargs).result(timeout_s)

    def close(self, timeout_s: float = 5.0) -> None:
        """End the worker (EOF on its job pipe; killed if it does not exit in time)."""
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()  # type: ignore[union-attr]
            except OSError:
                pass
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5.0)
        for f in (self._raw, self.proc.stdin, self.proc.stdout):
            try:
                if f is not None:
                    f.close()
            except OSError:
                pass

    def __enter__(self) -> "Worker":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
