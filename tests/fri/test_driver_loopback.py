"""FriDriver against a scripted fake KRC over real loopback UDP (ephemeral ports everywhere)."""

from __future__ import annotations

import json
import socket
import threading
import time

import numpy as np
import pytest

from drivers.fri.constants import STRATEGY_CMD_FLAGS, ControlStrategy, FriQuality, FriState
from drivers.fri.driver import FriDriver
from hlrobot.driver import ActivationError, Command, CommandMode, LifecycleError, ReadStatus, RobotState, WriteStatus
from hlrobot.driver.errors import ConfigureError

from .conftest import make_driver
from .fake_krc import Q_KRC_CMD, FakeKrc, KrlThread

JI_FLAGS = int(STRATEGY_CMD_FLAGS[ControlStrategy.JOINT_IMPEDANCE])


def _cycle(driver: FriDriver, krc: FakeKrc, state: RobotState, command: Command | None = None) -> tuple[ReadStatus, WriteStatus]:
    krc.send()
    rs = driver.read(state, 1.0)
    ws = driver.write(command if command is not None else Command())
    return rs, ws


# ---- MON streaming ----------------------------------------------------------------------------
def test_mon_measurement_decodes_and_is_answered_once_with_the_mirror(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    krc.q_offset[:] = 0.01
    seq = krc.send()
    assert driver.read(state, 1.0) is ReadStatus.OK
    assert state.seq == seq and state.mode.name == "MONITOR" and state.quality is not None
    np.testing.assert_allclose(state.q_rad, krc.q_msr, atol=1e-6)
    np.testing.assert_allclose(state.q_cmd_rad, Q_KRC_CMD + 0.01, atol=1e-6)
    # Axis orders: wire rows X Y Z RZ RY RX -> vx vy vz wx wy wz; FT [.. Tz Ty Tx] -> [.. Tx Ty Tz].
    np.testing.assert_array_equal(state.jacobian_base, krc.jacobian[[0, 1, 2, 5, 4, 3]])
    np.testing.assert_array_equal(state.ft_ext_base, krc.ft[[0, 1, 2, 5, 4, 3]])
    np.testing.assert_array_equal(state.T_base_flange[:3], krc.frame)
    np.testing.assert_array_equal(state.T_base_flange[3], [0, 0, 0, 1])
    assert state.cycle_s == pytest.approx(0.001) and state.power_on and state.strategy == 3

    cmd = Command(mode=CommandMode.JOINT_IMPEDANCE)
    cmd.q_rad[:] = 9.0  # must not be sent in MON
    assert driver.write(cmd) is WriteStatus.NOT_COMMANDING
    ans = krc.recv_answer()
    assert ans is not None and ans.refl_seq == seq and ans.send_seq == 0
    np.testing.assert_array_equal(ans.jnt_pos, (Q_KRC_CMD.astype(np.float32) + np.float32(0.01)))
    assert ans.flags == JI_FLAGS  # the configured strategy's flags, set while in MON
    np.testing.assert_array_equal(ans.jnt_stiffness, 1000.0)
    np.testing.assert_array_equal(ans.add_jnt_trq, 0.0)
    # Exactly one answer per measurement.
    assert driver.write(cmd) is WriteStatus.NOT_SENT
    assert krc.no_answer_pending()
    assert driver.link_stats()["writes_without_measurement"] == 1
    # The driver's own counter advances per answer.
    assert _cycle(driver, krc, state)[1] is WriteStatus.NOT_COMMANDING
    assert krc.recv_answer().send_seq == 1


def test_write_before_any_measurement_is_not_sent(driver: FriDriver) -> None:
    assert driver.write(Command()) is WriteStatus.NOT_SENT


def test_read_and_write_need_configure() -> None:
    d = FriDriver()
    with pytest.raises(LifecycleError):
        d.read(RobotState(), 0.01)
    with pytest.raises(LifecycleError):
        d.write(Command())
    d.close()


def test_link_stats_are_json_and_carry_krc_report(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    for _ in range(5):
        _cycle(driver, krc, state)
        krc.recv_answer()
    stats = driver.link_stats()
    json.dumps(stats)
    assert stats["accepted"] == 5 and stats["answered"] == 5 and stats["period"]["samples"] == 4
    assert stats["period"]["mean_s"] > 0 and stats["period"]["std_s"] >= 0
    assert stats["krc"]["answer_rate"] == pytest.approx(0.99) and stats["krc"]["quality"] == "OK"
    assert stats["krc"]["latency_s"] == pytest.approx(0.0004) and stats["krc"]["miss_counter"] == 7
    assert stats["age_last_measurement_s"] >= 0 and stats["rejects_total"] == 0


# ---- ordering, duplicates, loss, wrap -----------------------------------------------------------
def test_reordered_and_duplicated_datagrams_newest_wins_no_double_answer(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    krc.send(seq=10)
    assert driver.read(state, 1.0) is ReadStatus.OK and state.seq == 10
    driver.write(Command())
    assert krc.recv_answer().refl_seq == 10
    # A burst arrives while the remote is busy: 12, 11 (late), 12 (dup), 13, 10 (old), 13 (dup).
    for s in (12, 11, 12, 13, 10, 13):
        krc.send(seq=s)
    assert driver.read(state, 1.0) is ReadStatus.OK and state.seq == 13
    assert driver.write(Command()) is WriteStatus.NOT_COMMANDING
    assert krc.recv_answer().refl_seq == 13
    assert driver.write(Command()) is WriteStatus.NOT_SENT
    assert krc.no_answer_pending()
    # Late copies of answered measurements are dropped: no new state, no answer.
    krc.send(seq=13)
    krc.send(seq=12)
    assert driver.read(state, 0.05) is ReadStatus.REJECTED and state.seq == 13
    assert driver.write(Command()) is WriteStatus.NOT_SENT
    assert krc.no_answer_pending()
    s = driver.link_stats()
    assert (s["duplicates"], s["out_of_order"], s["drained_stale"]) == (3, 3, 1)
    assert s["seq_gaps"] == 1  # 11 had not arrived when 12 did
    assert s["answered"] == 2 and s["accepted"] == 2


@pytest.mark.parametrize("loss", [0.01, 0.10])
def test_loss_is_counted_and_every_accepted_measurement_answered(driver: FriDriver, krc: FakeKrc, loss: float) -> None:
    rng = np.random.default_rng(42)
    state = RobotState()
    n, dropped, dropped_pending, answered = 400, 0, 0, 0
    t_cycle = krc.cycle_s
    amp, w = 0.3, 2.0 * np.pi * 0.5
    errs = []
    for k in range(n):
        # a smooth trajectory so the velocity estimate can be checked against its derivative
        krc.q_msr[:] = Q_KRC_CMD + amp * np.sin(w * krc.seq * t_cycle)
        if k > 0 and rng.random() < loss:
            krc.skip()
            dropped_pending += 1
            continue
        seq = krc.send()
        assert driver.read(state, 1.0) is ReadStatus.OK and state.seq == seq
        assert driver.write(Command()) is WriteStatus.NOT_COMMANDING
        ans = krc.recv_answer()
        assert ans is not None and ans.refl_seq == seq
        answered += 1
        dropped += dropped_pending
        dropped_pending = 0
        if k > 100:  # after the filter settled
            qd_true = amp * w * np.cos(w * seq * t_cycle)
            errs.append(np.abs(state.qd_rad_s - qd_true).max())
    s = driver.link_stats()
    assert s["seq_gaps"] == dropped and s["accepted"] == answered == s["answered"]
    assert dropped > 0
    # 100 Hz low-pass of a 0.5 Hz sine: a small lag, no spikes from lost packets.
    assert max(errs) < 0.05 * amp * w + 0.02


def test_krc_that_stops_sending_times_out(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    _cycle(driver, krc, state)
    # The call asks for 10 s, but the configured receive_timeout_s (0.05 s) bounds it.
    assert driver.read(state, 10.0) is ReadStatus.TIMEOUT
    assert driver.read(state, float("nan")) is ReadStatus.TIMEOUT
    assert driver.read(state, -1.0) is ReadStatus.TIMEOUT
    s = driver.link_stats()
    assert s["timeouts"] == 3 and s["age_last_measurement_s"] > 0


def test_foreign_port_is_rejected() -> None:
    d = make_driver(krc_port=None)
    krc = FakeKrc(remote_port=d.local_address[1])
    other = FakeKrc(remote_port=d.local_address[1])
    d.close()
    # Restrict to the fake KRC's port: the other sender (same host, other port) is foreign.
    d = make_driver(krc_port=krc.address[1])
    krc.remote_port = other.remote_port = d.local_address[1]
    try:
        state = RobotState()
        other.send()
        assert d.read(state, 0.05) is ReadStatus.REJECTED
        assert d.write(Command()) is WriteStatus.NOT_SENT
        assert other.no_answer_pending()
        krc.send()
        assert d.read(state, 1.0) is ReadStatus.OK
        assert d.link_stats()["rejects"]["foreign_source"] == 1
    finally:
        d.close()
        krc.close()
        other.close()


def test_foreign_host_is_rejected(driver: FriDriver, krc: FakeKrc) -> None:
    try:
        foreign = FakeKrc(remote_port=driver.local_address[1], host="127.0.0.2")
    except OSError:
        pytest.skip("127.0.0.2 is not available on this host")
    try:
        state = RobotState()
        foreign.send(to=("127.0.0.1", driver.local_address[1]))
        krc.send()
        assert driver.read(state, 1.0) is ReadStatus.OK
        assert driver.link_stats()["rejects"]["foreign_source"] == 1
        driver.write(Command())
        assert krc.recv_answer() is not None and foreign.no_answer_pending()
    finally:
        foreign.close()


def test_sequence_counters_wrap() -> None:
    d = make_driver(initial_send_seq=65534)
    krc = FakeKrc(remote_port=d.local_address[1], seq=65533)
    try:
        state = RobotState()
        seen, sent = [], []
        for _ in range(5):
            _cycle(d, krc, state)
            ans = krc.recv_answer()
            seen.append((state.seq, ans.refl_seq))
            sent.append(ans.send_seq)
        assert seen == [(65533, 65533), (65534, 65534), (65535, 65535), (0, 0), (1, 1)]
        assert sent == [65534, 65535, 0, 1, 2]
        s = d.link_stats()
        assert s["seq_gaps"] == 0 and s["out_of_order"] == 0 and s["duplicates"] == 0
        # A gap across the wrap is counted as such.
        krc.seq = 4
        _cycle(d, krc, state)
        assert d.link_stats()["seq_gaps"] == 2
    finally:
        d.close()
        krc.close()


def test_restarted_krc_is_resynchronized_after_a_streak_of_old_numbers() -> None:
    d = make_driver(seq_resync_count=5)
    krc = FakeKrc(remote_port=d.local_address[1], seq=30000)
    try:
        state = RobotState()
        _cycle(d, krc, state)
        krc.seq = 0  # friClose/friOpen: counting starts again
        statuses = [_cycle(d, krc, state)[0] for _ in range(6)]
        assert statuses[:4] == [ReadStatus.REJECTED] * 4 and statuses[4] is ReadStatus.OK
        assert state.seq == 5 and d.link_stats()["seq_resyncs"] == 1
    finally:
        d.close()
        krc.close()


# ---- state changes and CMD ----------------------------------------------------------------------
def test_state_change_is_reported_and_answered(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    assert _cycle(driver, krc, state)[0] is ReadStatus.OK
    krc.recv_answer()
    krc.state = FriState.CMD
    rs, ws = _cycle(driver, krc, state)
    assert rs is ReadStatus.STATE_CHANGED and ws is WriteStatus.OK
    assert krc.recv_answer() is not None
    assert _cycle(driver, krc, state)[0] is ReadStatus.OK
    krc.recv_answer()
    krc.state = FriState.MON
    assert _cycle(driver, krc, state) == (ReadStatus.STATE_CHANGED, WriteStatus.NOT_COMMANDING)


def _into_cmd(driver: FriDriver, krc: FakeKrc, state: RobotState) -> None:
    _cycle(driver, krc, state)
    krc.recv_answer()
    krc.state = FriState.CMD
    _cycle(driver, krc, state)
    krc.recv_answer()


def test_cmd_sends_the_command_in_the_active_strategy(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    _into_cmd(driver, krc, state)
    cmd = Command(mode=CommandMode.JOINT_IMPEDANCE)
    cmd.q_rad[:] = np.linspace(0.1, 0.7, 7)
    cmd.tau_nm[:] = np.arange(7) - 3.0
    cmd.joint_stiffness[:] = 0.0
    cmd.joint_damping[:] = 0.2
    rs, ws = _cycle(driver, krc, state, cmd)
    assert ws is WriteStatus.OK
    ans = krc.recv_answer()
    np.testing.assert_allclose(ans.jnt_pos, cmd.q_rad, rtol=1e-6)
    np.testing.assert_allclose(ans.add_jnt_trq, cmd.tau_nm)
    np.testing.assert_allclose(ans.jnt_stiffness, 0.0)
    np.testing.assert_allclose(ans.jnt_damping, 0.2, rtol=1e-6)
    assert ans.flags == JI_FLAGS


def test_mode_mismatch_and_non_finite_commands_send_a_hold(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    _into_cmd(driver, krc, state)
    wrong = Command(mode=CommandMode.JOINT_POSITION)
    wrong.q_rad[:] = 2.0
    assert _cycle(driver, krc, state, wrong)[1] is WriteStatus.MODE_MISMATCH
    ans = krc.recv_answer()
    np.testing.assert_allclose(ans.jnt_pos, krc.q_msr, atol=1e-6)  # hold at the measured position
    np.testing.assert_array_equal(ans.jnt_stiffness, 1000.0)
    np.testing.assert_array_equal(ans.add_jnt_trq, 0.0)
    for bad in (np.nan, np.inf, 1e39):  # 1e39 overflows float32 to inf on the wire
        cmd = Command(mode=CommandMode.JOINT_IMPEDANCE)
        cmd.tau_nm[2] = bad
        assert _cycle(driver, krc, state, cmd)[1] is WriteStatus.INVALID_COMMAND
        ans = krc.recv_answer()
        assert np.isfinite(ans.add_jnt_trq).all() and not ans.add_jnt_trq.any()
    assert ans.flags == JI_FLAGS  # flags never change in CMD


def test_hold_command_uses_the_hold_gains(driver: FriDriver, krc: FakeKrc) -> None:
    state = RobotState()
    _cycle(driver, krc, state)
    cmd = Command(mode=CommandMode.JOINT_POSITION)
    cmd.tau_nm[:] = 5.0
    driver.hold_command(state, cmd)
    assert cmd.mode == CommandMode.JOINT_IMPEDANCE
    np.testing.assert_array_equal(cmd.q_rad, state.q_rad)
    np.testing.assert_array_equal(cmd.tau_nm, 0.0)
    np.testing.assert_array_equal(cmd.joint_stiffness, 1000.0)
    np.testing.assert_array_equal(cmd.joint_damping, 0.7)


# ---- handshakes -------------------------------------------------------------------------------
@pytest.mark.parametrize("convention", ["stanford", "fri_first_app", "ros_kuka_lwr"])
def test_handshake_to_cmd_is_bumpless_and_back_to_mon(convention: str) -> None:
    d = make_driver(mailbox=convention, strategy="joint_impedance")
    krc = FakeKrc(remote_port=d.local_address[1], control=ControlStrategy.JOINT_POSITION)
    if convention == "fri_first_app":  # the KRL program fixes the strategy
        krc.control = ControlStrategy.JOINT_IMPEDANCE
    krc.q_offset[:] = 0.02  # left over from an earlier CMD session
    state = RobotState()
    try:
        with KrlThread(krc, convention) as krl:
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
            assert d.active_strategy is ControlStrategy.JOINT_IMPEDANCE
            assert krc.control is ControlStrategy.JOINT_IMPEDANCE
            mon = [a for a in krl.answers if a.krc_state is FriState.MON]
            assert len(mon) >= krl.start_after
            expected = Q_KRC_CMD.astype(np.float32) + np.full(7, 0.02, dtype=np.float32)  # added in float32, as the KRC would
            for a in mon:  # every MON answer mirrors the KRC's own command: bumpless switch
                np.testing.assert_array_equal(a.jnt_pos, expected)
                assert a.flags == JI_FLAGS
            # Commanding in CMD.
            cmd = Command(mode=CommandMode.JOINT_IMPEDANCE)
            cmd.joint_stiffness[:] = 500.0
            for _ in range(10):
                rs = d.read(state, 1.0)
                assert rs in (ReadStatus.OK, ReadStatus.STATE_CHANGED)
                cmd.q_rad[:] = state.q_rad
                assert d.write(cmd) is WriteStatus.OK
            d.deactivate(timeout_s=5.0)
            assert krc.state is FriState.MON or d.link_stats()["krc"]["state"] == "MON"
            assert krl.flag_errors == 0
        refl = [a.refl_seq for a in krl.answers]
        assert len(refl) == len(set(refl))  # never two answers to one measurement
    finally:
        d.close()
        krc.close()


def test_activation_times_out_with_diagnostics() -> None:
    d = make_driver(mailbox="stanford")
    krc = FakeKrc(remote_port=d.local_address[1])
    try:
        with KrlThread(krc, "stanford", grant_start=False):
            with pytest.raises(ActivationError) as info:
                d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=0.3)
        diag = info.value.diagnostics
        assert diag["state"] == "MON" and diag["requested"] == "JOINT_IMPEDANCE" and diag["mailbox"] == "stanford"
        assert diag["mailbox_entries"]["FRI_FRM_INT[16]"] in (10, 20)
        assert diag["accepted"] > 0
    finally:
        d.close()
        krc.close()


def test_activation_waits_for_quality_before_requesting_start() -> None:
    d = make_driver(mailbox="stanford", min_start_quality="ok")
    krc = FakeKrc(remote_port=d.local_address[1], quality=FriQuality.BAD)
    try:
        with KrlThread(krc, "stanford", start_after=1) as krl:
            with pytest.raises(ActivationError) as info:
                d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=0.3)
        assert info.value.diagnostics["quality"] == "BAD"
        assert all(int(a.krl_int[15]) == 0 for a in krl.answers if a.krc_state is FriState.MON)
    finally:
        d.close()
        krc.close()


def test_activation_without_krc_reports_no_measurement() -> None:
    d = make_driver()
    try:
        with pytest.raises(ActivationError) as info:
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=0.2)
        assert info.value.diagnostics["accepted"] == 0 and info.value.diagnostics["state"] is None
    finally:
        d.close()


def test_fri_first_app_strategy_mismatch_and_quit() -> None:
    d = make_driver(mailbox="fri_first_app")
    krc = FakeKrc(remote_port=d.local_address[1], control=ControlStrategy.JOINT_POSITION)
    try:
        with KrlThread(krc, "fri_first_app", start_after=3):
            with pytest.raises(ActivationError, match="cannot select a strategy"):
                d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
    finally:
        d.close()
        krc.close()
    d = make_driver(mailbox="fri_first_app")
    krc = FakeKrc(remote_port=d.local_address[1])
    krc.krl_to_int[0] = -1
    try:
        with KrlThread(krc, "fri_first_app", grant_start=False):
            with pytest.raises(ActivationError, match="quit"):
                d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
    finally:
        d.close()
        krc.close()


def test_activate_in_another_strategy_goes_through_mon() -> None:
    d = make_driver(mailbox="stanford")
    krc = FakeKrc(remote_port=d.local_address[1])
    try:
        with KrlThread(krc, "stanford", start_after=5) as krl:
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
            d.deactivate(timeout_s=5.0)
            d.activate(CommandMode.JOINT_POSITION, timeout_s=5.0)
            assert krc.control is ControlStrategy.JOINT_POSITION
            assert d.active_strategy is ControlStrategy.JOINT_POSITION
            d.deactivate(timeout_s=5.0)
            assert krl.flag_errors == 0
    finally:
        d.close()
        krc.close()


# ---- configure errors ---------------------------------------------------------------------------
def test_port_in_use_is_a_configure_error_naming_the_address() -> None:
    blocker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    blocker.bind(("127.0.0.1", 0))
    port = blocker.getsockname()[1]
    try:
        with pytest.raises(ConfigureError, match=f"127.0.0.1:{port}") as info:
            make_driver(local_port=port)
        assert "cause" in info.value.diagnostics
    finally:
        blocker.close()


@pytest.mark.parametrize("field,value", [("krc_host", "no-such-krc.invalid"), ("local_host", "300.1.1.1")])
def test_bad_hosts_are_configure_errors(field: str, value: str) -> None:
    with pytest.raises(ConfigureError, match=value.replace(".", r"\.")):
        make_driver(**{field: value})


def test_reactivation_after_a_krc_fallback_rearms_the_start_request() -> None:
    d = make_driver(mailbox="stanford")
    krc = FakeKrc(remote_port=d.local_address[1])
    state = RobotState()
    try:
        with KrlThread(krc, "stanford", start_after=5) as krl:
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
            krl.fallback()  # e.g. quality dropped: the KRC is back in MON and wants a new handshake
            statuses = []
            while ReadStatus.STATE_CHANGED not in statuses:
                statuses.append(d.read(state, 1.0))
                d.write(Command())
            assert state.mode.name == "MONITOR"
            d.deactivate(timeout_s=1.0)
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
            assert krc.state is FriState.CMD
            d.deactivate(timeout_s=5.0)
    finally:
        d.close()
        krc.close()


def test_after_a_krc_fallback_the_driver_stops_asking_for_command_mode_until_activate() -> None:
    # a KRL program that starts on the level of the start code (no edge): a driver that kept
    # writing "start" would be put back into CMD by it, without anyone asking
    d = make_driver(mailbox="stanford")
    krc = FakeKrc(remote_port=d.local_address[1])
    state = RobotState()
    try:
        with KrlThread(krc, "stanford", start_after=5, level_triggered=True) as krl:
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)
            krl.fallback()
            modes = []
            for _ in range(300):
                if d.read(state, 1.0) is not ReadStatus.TIMEOUT:
                    d.write(Command())
                    modes.append(state.mode.name)
            assert modes[-1] == "MONITOR" and "COMMAND" not in modes[modes.index("MONITOR"):]
            assert d.fallbacks == 1 and krc.state is FriState.MON
            d.deactivate(timeout_s=1.0)
            d.activate(CommandMode.JOINT_IMPEDANCE, timeout_s=5.0)  # the explicit request
            assert krc.state is FriState.CMD
            d.deactivate(timeout_s=5.0)
    finally:
        d.close()
        krc.close()


def test_cartesian_strategy_mirrors_the_cartesian_command_and_holds_with_cartesian_gains() -> None:
    d = make_driver(strategy="cartesian_impedance", hold_cart_stiffness_n_m=1500.0, hold_cart_stiffness_nm_rad=150.0)
    krc = FakeKrc(remote_port=d.local_address[1], control=ControlStrategy.CARTESIAN_IMPEDANCE)
    state = RobotState()
    try:
        _cycle(d, krc, state)
        ans = krc.recv_answer()
        assert ans.flags == int(STRATEGY_CMD_FLAGS[ControlStrategy.CARTESIAN_IMPEDANCE])
        np.testing.assert_array_equal(ans.cart_pos, krc.frame)  # zero offset: the KRC's own Cartesian command
        np.testing.assert_array_equal(ans.cart_stiffness, [1500.0] * 3 + [150.0] * 3)
        krc.state = FriState.CMD
        cmd = Command(mode=CommandMode.CARTESIAN_IMPEDANCE)
        cmd.T_base_ee[:3, 3] = (0.4, 0.0, 0.6)
        cmd.cart_stiffness[:] = (1000.0, 1100.0, 1200.0, 10.0, 20.0, 30.0)  # [x y z rx ry rz]
        cmd.ft_base[:] = (1.0, 2.0, 3.0, 0.1, 0.2, 0.3)  # [Fx Fy Fz Tx Ty Tz]
        assert _cycle(d, krc, state, cmd)[1] is WriteStatus.OK
        ans = krc.recv_answer()
        np.testing.assert_allclose(ans.cart_pos, cmd.T_base_ee[:3])
        np.testing.assert_allclose(ans.cart_stiffness, (1000.0, 1100.0, 1200.0, 30.0, 20.0, 10.0))  # [x y z A(z) B(y) C(x)]
        np.testing.assert_allclose(ans.add_tcp_ft, (1.0, 2.0, 3.0, 0.3, 0.2, 0.1), rtol=1e-6)  # [.. Tz Ty Tx]
        hold = Command()
        d.hold_command(state, hold)
        assert hold.mode == CommandMode.CARTESIAN_IMPEDANCE
        np.testing.assert_array_equal(hold.T_base_ee, state.T_base_flange)
        np.testing.assert_array_equal(hold.cart_stiffness, [1500.0] * 3 + [150.0] * 3)
        np.testing.assert_array_equal(hold.ft_base, 0.0)
    finally:
        d.close()
        krc.close()


def test_cartesian_mirror_composes_a_frame_offset() -> None:
    from drivers.fri.codec import CommandView, MeasurementView
    from drivers.fri.mapping import HoldGains, encode_mirror

    view = MeasurementView()
    rot_z = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    cmd_frame = np.eye(4)
    cmd_frame[:3, :3], cmd_frame[:3, 3] = rot_z, (0.1, 0.2, 0.3)
    offset = np.eye(4)
    offset[:3, 3] = (0.05, 0.0, 0.0)  # what the sim sends: inv(cmdCartPos) @ commanded pose
    view.cmd_cart_pos[:] = cmd_frame[:3]
    view.cmd_cart_pos_fri_offset[:] = offset[:3]
    out = CommandView()
    gains = HoldGains(joint_stiffness_nm_rad=1.0, joint_damping=0.5, cart_stiffness=(1.0,) * 6, cart_damping=0.5)
    encode_mirror(view, ControlStrategy.CARTESIAN_IMPEDANCE, gains, out)
    np.testing.assert_allclose(out.cart_pos, (cmd_frame @ offset)[:3], atol=1e-7)
    view.cmd_cart_pos_fri_offset[:] = np.eye(4)[:3]  # identity offset: the KRC's own command
    encode_mirror(view, ControlStrategy.CARTESIAN_IMPEDANCE, gains, out)
    np.testing.assert_allclose(out.cart_pos, cmd_frame[:3], atol=1e-7)


def test_robot_time_is_cycle_exact_despite_the_float32_timestamp(driver: FriDriver, krc: FakeKrc) -> None:
    """An hour into a session float32 timestamps step in 0.24 ms; RobotState.t_s must not."""
    krc.t0_s = 3600.0
    state = RobotState()
    times = []
    for k in range(40):
        if k == 20:
            krc.skip()  # one lost measurement: the time still advances by two cycles
        _cycle(driver, krc, state)
        times.append(state.t_s)
    steps = np.diff(times)
    np.testing.assert_allclose(np.delete(steps, 19), 0.001, atol=1e-9)
    assert steps[19] == pytest.approx(0.002, abs=1e-9)
    assert abs(times[0] - 3600.0) < 0.01  # anchored to the KRC clock


def test_sliced_waits_read_a_late_measurement_and_keep_the_timeout() -> None:
    """wait_slice_s > 0: many short select() waits, same contract as one poll()."""
    d = make_driver(wait_slice_s=0.0002)
    k = FakeKrc(remote_port=d.local_address[1])
    try:
        state = RobotState()
        timer = threading.Timer(0.01, k.send)  # arrives after ~50 slices
        timer.start()
        assert d.read(state, 1.0) is ReadStatus.OK
        timer.join()
        assert d.link_stats()["accepted"] == 1
        t0 = time.monotonic()
        assert d.read(state, 0.03) is ReadStatus.TIMEOUT
        assert time.monotonic() - t0 >= 0.03
    finally:
        k.close()
        d.close()
