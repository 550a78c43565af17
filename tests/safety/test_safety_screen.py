"""The safety filter's compiled screen (hlrobot/safety/screen.py): a filter with it gives the same
answers, commands and events as the checks alone, on commands and states at and around every
limit; and it does skip the checks on the loop's usual command (else it would be pointless)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hlrobot.config.safety import SafetyConfig
from hlrobot.driver.command import Command, CommandMode
from hlrobot.driver.state import InterfaceMode, LinkQuality, RobotState
from hlrobot.model.lwr4 import lwr4_model
from hlrobot.safety.events import SafetyAction
from hlrobot.safety.filter import SafetyFilter
from hlrobot.safety.limits import SafetyLimits
from hlrobot.safety.screen import MARGIN, TorqueScreen, screen_thresholds

Q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])
DT = 0.001
ARM = lwr4_model("industrial")
P0 = ARM.fk(Q0, "flange")[:3, 3]
# a workspace box the flange touches from inside and an EE speed limit a joint reaches alone,
# so that every check can fire within the drawn states
CFG = SafetyConfig(workspace_min_m=tuple(P0 - 0.004), workspace_max_m=tuple(P0 + 0.004), ee_speed_max_m_s=0.3)
LIM = SafetyLimits.from_config(CFG)

# near a limit: exactly at it, a rounding step either side, the screen's margin either side
NEAR = st.sampled_from([0.0, 1e-16, -1e-16, 1e-12, -1e-12, MARGIN, -MARGIN, 2 * MARGIN, -2 * MARGIN, 1e-3, -1e-3, -0.5])


def _near(limit: float, rel: float) -> float:
    return limit * (1.0 + rel) if limit != 0.0 else rel


@st.composite
def cycles(draw):
    """One cycle's (state, command): each quantity anywhere from well inside to just past a limit."""
    j = draw(st.integers(0, 6))
    q = Q0 + np.asarray(draw(st.lists(st.floats(-0.003, 0.003), min_size=7, max_size=7)))
    qd = np.asarray(draw(st.lists(st.floats(-0.02, 0.02), min_size=7, max_size=7)))
    what = draw(st.sampled_from(["braking", "velocity", "rest", "speed", "torque", "clean", "stiff", "nonfinite", "strategy"]))
    tau = np.asarray(draw(st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7)))
    stiffness = np.zeros(7)
    strategy = int(CommandMode.JOINT_IMPEDANCE)
    if what == "braking":  # the joint would stop right at its (margin-shrunk) limit
        v = float(draw(st.floats(0.05, 1.0)))
        stop = _near(float(LIM.q_hi_rad[j]), draw(NEAR))
        q[j] = stop - v * v / (2 * LIM.braking_decel_rad_s2[j])
        qd[j] = v
    elif what == "velocity":
        qd[j] = _near(float(LIM.qd_max_rad_s[j]), draw(NEAR)) * draw(st.sampled_from([1.0, -1.0]))
    elif what == "rest":  # at the rest velocity, outside the range
        q[j] = float(LIM.q_lo_rad[j]) - 0.01
        qd[j] = -_near(LIM.rest_velocity_rad_s, draw(NEAR))
    elif what == "speed":  # joint 0 alone moves the flange at about the limit
        r = float(np.hypot(*P0[:2]))
        qd[0] = _near(CFG.ee_speed_max_m_s, draw(NEAR)) / r
    elif what == "torque":
        tau[j] = _near(float(LIM.tau_max_nm[j]), draw(NEAR)) * draw(st.sampled_from([1.0, -1.0]))
    elif what == "stiff":  # a hold-like command: stiff setpoint at / past a range end
        stiffness[:] = 500.0
    elif what == "nonfinite":
        tau[j] = draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e308]))
    elif what == "strategy":
        strategy = draw(st.sampled_from([0, int(CommandMode.JOINT_POSITION), int(CommandMode.JOINT_IMPEDANCE)]))
    s = RobotState()
    s.q_rad[:], s.q_cmd_rad[:], s.qd_rad_s[:] = q, q, qd
    s.mode, s.quality, s.strategy, s.cycle_s = InterfaceMode.COMMAND, LinkQuality.PERFECT, strategy, DT
    c = Command(mode=CommandMode.JOINT_IMPEDANCE)
    c.q_rad[:] = q
    if what == "stiff":
        c.q_rad[j] = _near(float(LIM.q_hi_rad[j]), draw(NEAR))
    c.joint_stiffness[:] = stiffness
    c.tau_nm[:] = tau
    return s, c, what


@st.composite
def rate_steps(draw):
    """The change from the last torque sent, around the rate limit of one joint."""
    j = draw(st.integers(0, 6))
    rel = draw(NEAR)
    return j, _near(float(LIM.tau_rate_max_nm_s[j]), rel) * DT * draw(st.sampled_from([1.0, -1.0]))


def _same(a: SafetyFilter, b: SafetyFilter) -> None:
    assert a.counts == b.counts
    assert repr([e.to_dict() for e in a.pop_events()]) == repr([e.to_dict() for e in b.pop_events()])  # NaN values equal
    assert a.holds == b.holds and a.last_action is b.last_action
    np.testing.assert_array_equal(a._ctx.prev, b._ctx.prev)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(cycles(), st.one_of(st.none(), rate_steps())), min_size=1, max_size=6))
def test_the_screened_filter_answers_exactly_as_the_checks_alone(seq):
    fast = SafetyFilter.from_config(CFG, ARM, DT)
    slow = SafetyFilter(SafetyLimits.from_config(CFG), ARM, cycle_s=DT, max_events=CFG.max_events, screen=False)
    assert fast.screen is not None and slow.screen is None
    for (s, c, _), rate in seq:
        if rate is not None:  # the torque steps from the last command sent by about the rate limit
            j, step = rate
            c.tau_nm[:] = fast._ctx.prev_tau_nm
            c.tau_nm[j] += step
        c2 = Command(mode=c.mode)
        c2.copy_from(c)
        a, b = fast.filter(s, c), slow.filter(s, c2)
        assert a is b
        np.testing.assert_array_equal(c.block, c2.block)
        _same(fast, slow)


def _clean_cycle(f: SafetyFilter):
    s = RobotState()
    s.q_rad[:], s.q_cmd_rad[:] = Q0, Q0
    s.mode, s.quality, s.strategy, s.cycle_s = InterfaceMode.COMMAND, LinkQuality.PERFECT, int(CommandMode.JOINT_IMPEDANCE), DT
    c = Command(mode=CommandMode.JOINT_IMPEDANCE)
    c.q_rad[:] = Q0
    c.tau_nm[:] = 0.1
    return s, c


def test_the_screen_skips_the_checks_on_a_clean_torque_command_and_not_near_a_limit(monkeypatch):
    f = SafetyFilter.from_config(SafetyConfig(), ARM, DT)
    calls = []
    for check in f.checks:
        real = check.apply
        monkeypatch.setattr(check, "apply", lambda ctx, cmd, real=real, name=type(check).__name__: calls.append(name) or real(ctx, cmd))
    s, c = _clean_cycle(f)
    c.tau_nm[:] = 0.0
    assert f.filter(s, c) is SafetyAction.PASS  # the first cycle seeds the previous command: checked
    assert len(calls) == len(f.checks)
    calls.clear()
    for _ in range(3):
        assert f.filter(s, c) is SafetyAction.PASS
    assert calls == []  # screened
    # at the torque limit (not past it: PASS) but within the screen's margin; sent last too (no rate)
    c.tau_nm[5] = f._ctx.prev_tau_nm[5] = f.limits.tau_max_nm[5]
    assert f.filter(s, c) is SafetyAction.PASS
    assert len(calls) == len(f.checks)  # the checks decided
    # a joint position command is never screened
    calls.clear()
    f.filter(s, Command(mode=CommandMode.JOINT_POSITION, q_rad=Q0))
    assert calls


def test_the_screen_refuses_malformed_buffers_by_name():
    scr = TorqueScreen(LIM)
    blk, q, prev, JwT, p = Command().block, np.zeros(7), np.zeros(14), np.zeros((7, 6)), np.zeros(3)
    clean = scr._clean
    with pytest.raises(ValueError, match="thresholds"):
        clean(np.zeros(5), blk, q, q, None, None, 0, prev, DT)
    with pytest.raises(ValueError, match="block"):
        clean(scr.thresholds, np.zeros(10), q, q, None, None, 0, prev, DT)
    with pytest.raises(ValueError, match="qd"):
        clean(scr.thresholds, blk, q, np.zeros(6), None, None, 0, prev, DT)
    with pytest.raises(ValueError, match="JwT"):
        clean(scr.thresholds, blk, q, q, np.zeros((6, 6)), p, 7, prev, DT)
    with pytest.raises(ValueError, match="ncol"):
        clean(scr.thresholds, blk, q, q, JwT, p, 8, prev, DT)
    with pytest.raises(ValueError, match="both"):
        clean(scr.thresholds, blk, q, q, JwT, None, 7, prev, DT)
    with pytest.raises(ValueError, match="prev"):
        clean(scr.thresholds, blk, q, q, None, None, 0, np.zeros(7), DT)
    with pytest.raises(ValueError, match="dt"):
        clean(scr.thresholds, blk, q, q, None, None, 0, prev, 0.0)
    assert clean(scr.thresholds, blk, q, q, JwT, p, 7, prev, DT) is True


def test_thresholds_lie_inside_each_limit_and_unbounded_limits_stay_unbounded():
    th = screen_thresholds(LIM)
    n = 7
    assert np.all(th[:n] < LIM.q_hi_rad) and np.all(th[n : 2 * n] > LIM.q_lo_rad)
    assert np.all(th[4 * n : 5 * n] < LIM.tau_max_nm) and np.all(th[4 * n : 5 * n] > LIM.tau_max_nm * (1 - 1e-8))
    free = screen_thresholds(SafetyLimits.torque_only(np.full(7, 10.0)))
    assert np.all(np.isinf(free[:n])) and np.all(np.isinf(free[5 * n : 6 * n])) and not np.isnan(free).any()
