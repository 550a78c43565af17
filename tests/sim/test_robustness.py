"""A misbehaving remote (garbage, NaN, absurd values, torques beyond the limits) cannot crash the
emulator or drive the arm past its limits; every case is counted in the summary."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from drivers.fri.codec import CommandView
from drivers.fri.constants import COMMAND_DATAGRAM_ID, COMMAND_SIZE, CmdFlag, FriState
from hlrobot.model.lwr4 import lwr4_model
from tests.sim.support import RawSimThread

pytestmark = pytest.mark.sim
LIM = lwr4_model("anthropomorphic").limits
JI_FLAGS = int(CmdFlag.JNTPOS | CmdFlag.JNTTRQ | CmdFlag.JNTSTIFF | CmdFlag.JNTDAMP)


def _garbage(rng: np.random.Generator, refl: int) -> list[bytes]:
    out = [b"", b"\x00", rng.bytes(100), rng.bytes(COMMAND_SIZE + 1), rng.bytes(2000)]
    out.append(struct.pack("<4H", 1, refl, COMMAND_SIZE, 0x2006) + rng.bytes(COMMAND_SIZE - 8))  # a measurement id
    out.append(struct.pack("<4H", 1, refl, 999, COMMAND_DATAGRAM_ID) + rng.bytes(COMMAND_SIZE - 8))  # bad packetSize
    v = CommandView(bytearray(COMMAND_SIZE))
    v.set_header(7, refl)
    v.cmd_flags = JI_FLAGS
    v.jnt_pos[3] = np.nan  # a NaN command with a valid header
    out.append(v.tobytes())
    v.jnt_pos[3] = 0.0
    v.add_jnt_trq[1] = np.inf
    out.append(v.tobytes())
    return out


def test_garbage_and_nan_are_rejected_and_counted():
    rng = np.random.default_rng(11)
    with RawSimThread(mailbox="stanford", initial_strategy="joint_impedance") as sim:
        r = sim.remote
        zeros = np.zeros(7)
        in_cmd = 0
        for k in range(600):
            m = r.recv()
            in_cmd += m.state == FriState.CMD
            if k % 3 == 0:
                for g in _garbage(rng, m.send_seq_count):
                    r.send_raw(g)
            r.answer(JI_FLAGS, {15: 30, 16: 10}, jnt_stiffness=np.full(7, 500.0), jnt_damping=np.full(7, 0.7), add_jnt_trq=zeros)
        assert in_cmd > 200  # garbage next to valid answers does not break commanding
    rej = sim.summary["link"]["rejected"]
    assert rej["TRUNCATED"] == 3 * 200 and rej["OVERSIZED"] == 2 * 200
    assert rej["WRONG_DATAGRAM_ID"] == 200 and rej["WRONG_PACKET_SIZE"] == 200 and rej["NOT_FINITE"] == 2 * 200
    assert sim.summary["errors"] == []


def test_absurd_and_beyond_limit_commands_are_clamped_and_the_arm_stays_within_limits():
    with RawSimThread(mailbox="stanford", initial_strategy="joint_impedance") as sim:
        r = sim.remote
        zeros = np.zeros(7)
        m = r.recv()
        while m.state != FriState.CMD:  # into CMD with every flag (the KRC ignores the unsupported ones)
            r.answer(0xFFFFFFFF, {15: 30, 16: 10}, jnt_stiffness=zeros, jnt_damping=zeros)
            m = r.recv()
        huge = np.float32(3e38)
        max_tau, max_q_over, error_bits, warning_bits = 0.0, -np.inf, 0, 0
        for k in range(1500):
            sign = 1.0 if (k // 200) % 2 == 0 else -1.0
            r.answer(
                0xFFFFFFFF,
                {15: 30, 16: 10 if k % 100 else 0},  # re-arm now and then: it restarts after every stop
                jnt_pos=np.full(7, sign * huge),
                jnt_stiffness=np.full(7, huge),
                jnt_damping=np.full(7, -huge),
                add_jnt_trq=np.full(7, sign * huge),
                cart_pos=np.full((3, 4), huge),
                cart_stiffness=np.full(6, huge),
                add_tcp_ft=np.full(6, -huge),
            )
            m = r.recv()
            max_tau = max(max_tau, float(np.max(np.abs(m.msr_jnt_trq) / LIM.tau_max_nm)))
            max_q_over = max(max_q_over, float(np.max(np.maximum(m.msr_jnt_pos - LIM.q_max_rad, LIM.q_min_rad - m.msr_jnt_pos))))
            error_bits |= m.error
            warning_bits |= m.warning
    s = sim.summary
    c = s["commands"]
    assert c["jnt_pos_clamped"] > 0 and c["jnt_stiffness_clamped"] > 0 and c["jnt_damping_clamped"] > 0 and c["add_jnt_trq_clamped"] > 0
    assert c["unsupported_flags"] > 0 and c["saturated_steps"] > 0
    assert s["fallbacks"].get("limit", 0) >= 1  # the KRC stopped the arm on its limits
    assert max_tau <= 1.0 + 1e-6  # applied torques never beyond the datasheet
    assert max_q_over <= 0.0  # never past a hard stop
    assert s["limits"]["max_velocity_ratio"] <= 1.0  # never faster than the datasheet
    assert s["limits"]["min_hard_stop_margin_rad"] > 0.0
    assert error_bits and warning_bits  # the stopping drive's error bit, the saturated drives' warnings
    assert s["errors"] == []


def _forged_answer(r, seq: int, refl: int) -> bytes:
    c = CommandView(bytearray(COMMAND_SIZE))
    c.set_header(seq, refl)
    c.cmd_flags = JI_FLAGS
    c.jnt_pos[:] = r.msr.cmd_jnt_pos + r.msr.cmd_jnt_pos_fri_offset
    c.add_jnt_trq[:] = 50.0  # would push every joint
    return c.tobytes()


def test_an_answer_from_another_port_is_foreign_and_a_far_ahead_counter_does_not_shadow_the_remote():
    import socket

    intruder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    intruder.bind(("127.0.0.1", 0))
    try:
        with RawSimThread(mailbox="stanford", initial_strategy="joint_impedance") as sim:
            r = sim.remote
            zeros = np.zeros(7)
            for k in range(300):
                m = r.recv()
                if k == 100:  # from another port of the remote's host, 50 ahead of the remote
                    intruder.sendto(_forged_answer(r, r.seq + 50, m.send_seq_count), r.krc_addr)
                if k == 200:  # from the remote's own port, 50 ahead: a single stray datagram
                    r.send_raw(_forged_answer(r, r.seq + 50, m.send_seq_count))
                r.answer(JI_FLAGS, {15: 30, 16: 10}, jnt_stiffness=np.full(7, 500.0), jnt_damping=np.full(7, 0.7), add_jnt_trq=zeros)
        link = sim.summary["link"]
        assert link["rejected"]["FOREIGN_SOURCE"] == 1
        assert link["seq_jumps_refused"] == 1
        assert link["stale_answers"] == 0  # no real answer was dropped as older than a forged one
        assert sim.summary["errors"] == []
    finally:
        intruder.close()
