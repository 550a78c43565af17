"""``runtime`` section: the control loop and its watchdog."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from hlrobot.schema.fields import param


@dataclass(frozen=True, kw_only=True)
class WatchdogConfig:
    """When the watchdog trips to a safe hold (each trip names its reason; re-arming is explicit).

    All checks apply while the runtime is commanding. Missed cycles are counted from read
    timeouts and from gaps in the robot's sequence counter (lost datagrams); late cycles from
    the host's receive times of consecutive measurements.
    """

    host_clock_checks: bool = param(
        True, doc="check late periods, stale state by age and compute overruns on the host clock; false when the robot's clock is "
        "simulated and waits for the runtime (emulator in lockstep, mock driver without realtime): those checks then say nothing about the link",
    )
    max_consecutive_missed: int = param(5, lo=1, hi=1000, doc="measurements lost in a row (sequence gap or read timeouts) before a trip")
    late_factor: float = param(1.5, lo=1.0, lo_open=True, hi=100.0, doc="a measurement period longer than this x the robot's cycle is late")
    max_consecutive_late: int = param(
        25, lo=1, hi=10000,
        doc="late periods in a row before a trip (>= 37 ms of a link slower than late_factor x its cycle). Not 5: streaks of 5-8 late "
        "periods come from ordinary scheduling hiccups of a 2-CPU host while every measurement still arrived and was answered "
        "(bench loop, dev VM: in 1 of 5 idle runs and in every run beside one CPU-bound process, answer rate >= 0.996); lost "
        "measurements trip max_consecutive_missed, silence trips stale_state_s, and the robot rates its link itself (min_quality)",
    )
    stale_state_s: float = param(0.02, lo=0.001, hi=1.0, unit="s", doc="the newest valid measurement is older than this (host clock): stale")
    max_frozen_timestamps: int = param(3, lo=1, hi=10000, doc="measurements in a row whose robot timestamp did not advance: stale")
    min_quality: Literal["unacceptable", "bad", "ok", "perfect"] = param(
        "bad", doc="lowest FRI link quality to keep commanding. bad (the default) is what the KRC itself allows in command mode "
        "(UNACCEPTABLE forces MON; single lost answers are bridged by extrapolation; outages trip max_consecutive_missed first). "
        "ok trips on a burst of > 5 misses in 100 cycles, which even a bare Python 1 kHz exchange shows on an idle machine "
        "(dev VM: 1 of 3 runs of 60 s had 8 in one window)",
    )
    compute_budget_s: float = param(0.0008, lo=1e-5, hi=0.1, unit="s", doc="controller+safety compute time before an overrun is counted")
    max_consecutive_overruns: int = param(10, lo=1, hi=10000, doc="compute overruns in a row before a trip")
    max_events: int = param(256, lo=8, hi=100000, doc="watchdog events kept until the bus drains them (oldest dropped)")


@dataclass(frozen=True, kw_only=True)
class RuntimeConfig:
    cpu_affinity: Literal["auto", "none"] | tuple[int, ...] = param(
        "auto", lo=0, hi=4095,
        doc="CPUs of the control loop: auto = when the runtime starts the emulator itself, both share the last CPU allowed "
        "(they work in turn; a wake-up on one CPU is a context switch, across CPUs an interrupt that costs a hypervisor exit on a VM) "
        "and heavy work (IK, planning) runs on the others (see worker_placement); with a real robot no pinning. none = the OS decides. A list: these CPUs",
    )
    keep_cpu_awake: Literal["auto", "on", "off"] = param(
        "auto", doc="keep the loop's CPU from halting between cycles (a helper spinning on PAUSE at SCHED_IDLE: it takes time from no task, "
        "but the CPU shows busy and draws power; see hlrobot/runtime/cpu_awake.py): auto = when the runtime runs its own emulator in "
        "realtime on one CPU with it; on = whenever the loop is pinned (cpu_affinity); off",
    )
    scheduler_slice_us: float | None = param(
        500.0, lo=100.0, hi=100000.0, unit="us",
        doc="Linux >= 6.12: ask the scheduler for this slice for the loop thread (no privileges needed): shorter than the default "
        "(1.4 ms on 2 CPUs), so its wake-ups preempt CPU-bound neighbours at once, longer than one cycle's work, so it is not "
        "preempted in the middle of it (dev VM, a CPU-bound process on the same CPU, 365 us of work per cycle: 100 us slices "
        "stretched 0.1 % of the cycles to 4.4 ms, 500 us kept p99.9 at 0.6-0.8 ms); refused elsewhere (reported); null: the default",
    )
    worker_placement: Literal["auto", "others", "loop"] = param(
        "auto", doc="where the worker runs heavy jobs (IK, planning) when the loop has a CPU of its own: others = the other CPUs; "
        "loop = beside the loop (SCHED_BATCH, the loop preempts it); auto = per job, beside the loop when someone else keeps "
        "the other CPUs more than a quarter busy (a CPU-bound neighbour would otherwise be moved onto the loop's CPU by the kernel; "
        "see hlrobot/runtime/worker_placement.py)",
    )
    job_timeout_s: float = param(
        120.0, lo=1.0, hi=86400.0, unit="s",
        doc="longest a worker job (IK, planning, building a reference) may take; then the worker is killed and the command ends with that reason",
    )
    max_silence_s: float = param(
        2.0, lo=0.05, hi=600.0, unit="s",
        doc="the runtime gives up (one line: lost the robot) after this long without a valid measurement (in lockstep counted in read "
        "timeouts: one 20.1 s lockstep read is already longer)",
    )
    timing_ring_size: int = param(65536, lo=16, hi=10_000_000, doc="cycles of timing kept for benchmarks and telemetry")
    max_tracking_error_m: float = param(0.05, lo=0.001, hi=1.0, unit="m", doc="a motion whose EE is farther than this from its reference ...")
    tracking_error_cycles: int = param(100, lo=1, hi=100000, doc="... for this many cycles in a row is aborted (the robot holds): it cannot follow")
    watchdog: WatchdogConfig = param(WatchdogConfig())
