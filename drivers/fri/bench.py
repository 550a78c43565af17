"""Codec benchmark: the per-cycle decode + encode work of the FRI driver, without sockets.

``hlrobot bench codec`` calls :func:`run_codec_benchmark`; ``tools/bench_codec.py`` prints it.
Decode = validate the measurement (one unpack of the header and scalars, the float bits), fill a
RobotState (one conversion and one gather with the axis reorderings) and update the joint
velocity estimate. Encode = write a joint-impedance Command into the command
datagram, check it is finite, fill the KRL mailbox and the header. These are the same calls the
driver makes on its hot path; socket time is not included.
"""

from __future__ import annotations

import platform
import time
from typing import Any

import numpy as np

from drivers.fri.codec import COMMAND_SIZE, MEASUREMENT_RX_CAPACITY, SC_MSR_SAMPLE_TIME, CommandView, MeasurementView, unpack_measurement
from drivers.fri.constants import MEASUREMENT_SIZE, STRATEGY_CMD_FLAGS, ControlStrategy, RejectReason
from drivers.fri.mailbox import MailboxRequest, make_mailbox
from drivers.fri.mapping import MeasurementDecoder, encode_command
from drivers.fri.velocity import JointVelocityEstimator
from hlrobot.driver.command import Command, CommandMode
from hlrobot.driver.state import RobotState


def _percentiles_us(samples_ns: np.ndarray) -> dict[str, float]:
    us = samples_ns / 1e3
    p50, p90, p99 = np.percentile(us, [50, 90, 99])
    return {"p50": float(p50), "p90": float(p90), "p99": float(p99), "max": float(us.max()), "mean": float(us.mean())}


def _measurement() -> MeasurementView:
    rng = np.random.default_rng(0)
    view = MeasurementView(bytearray(MEASUREMENT_RX_CAPACITY))
    view.set_header(0, 0)
    view.state, view.quality, view.control = 2, 3, int(ControlStrategy.JOINT_IMPEDANCE)
    view.desired_msr_sample_time = view.desired_cmd_sample_time = 0.001
    for arr in (view.msr_jnt_pos, view.cmd_jnt_pos, view.msr_jnt_trq, view.est_ext_jnt_trq, view.est_ext_tcp_ft,
                view.jacobian, view.mass_matrix, view.gravity, view.temperature):
        arr[...] = rng.uniform(-1.0, 1.0, arr.shape)
    view.msr_cart_pos[...] = np.eye(4)[:3]
    return view


def run_codec_benchmark(n_cycles: int = 20000, warmup: int = 1000) -> dict[str, Any]:
    """Time ``n_cycles`` decode + encode cycles; returns percentiles in microseconds (JSON-able)."""
    if n_cycles < 1:
        raise ValueError(f"n_cycles must be >= 1, got {n_cycles}")
    msr = _measurement()
    tx = CommandView(bytearray(COMMAND_SIZE))
    tx.cmd_flags = int(STRATEGY_CMD_FLAGS[ControlStrategy.JOINT_IMPEDANCE])
    state = RobotState()
    decoder = MeasurementDecoder()
    velocity = JointVelocityEstimator(7, 100.0, 0.1)
    cmd = Command(mode=CommandMode.JOINT_IMPEDANCE)
    cmd.q_rad[:] = 0.1
    cmd.tau_nm[:] = 1.0
    mailbox = make_mailbox("stanford")
    strategy = ControlStrategy.JOINT_IMPEDANCE
    decode_ns = np.empty(n_cycles, dtype=np.int64)
    encode_ns = np.empty(n_cycles, dtype=np.int64)
    clock = time.perf_counter_ns
    for i in range(-warmup, n_cycles):
        seq = i & 0xFFFF
        msr.set_header(seq, seq)
        t0 = clock()
        reason, scalars = unpack_measurement(msr, MEASUREMENT_SIZE)
        if reason is not RejectReason.NONE:
            raise RuntimeError("benchmark measurement is invalid")
        decoder.decode(msr, scalars, state)
        state.qd_rad_s[:] = velocity.update(state.q_rad, scalars[SC_MSR_SAMPLE_TIME])
        t1 = clock()
        encode_command(cmd, strategy, tx)
        tx.floats_finite()
        mailbox.write(tx.krl_int, MailboxRequest.START, strategy)
        tx.set_header(seq, msr.send_seq_count)
        t2 = clock()
        if i >= 0:
            decode_ns[i] = t1 - t0
            encode_ns[i] = t2 - t1
    return {
        "n_cycles": n_cycles,
        "decode_us": _percentiles_us(decode_ns),
        "encode_us": _percentiles_us(encode_ns),
        "cycle_us": _percentiles_us(decode_ns + encode_ns),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
    }
