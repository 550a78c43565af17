"""State changes of the runtime become one printed line each."""

from __future__ import annotations

from hlrobot.bus.event_lines import EventLines


def test_the_operator_sees_trips_rearms_holds_and_link_changes_once():
    got = []
    lines = EventLines("hlrobot run", got.append)
    trip = {"event": {"event": "trip", "reason": "estop", "detail": "hand in the workspace", "t_s": 1.25}, "armed": False}
    lines("hlrobot/lwr/watchdog", "watchdog", trip)
    lines("hlrobot/lwr/watchdog", "watchdog", {"armed": False, "reason": "estop"})  # periodic status: no event, no line
    lines("hlrobot/lwr/safety/event", "safety_event", {"check": "joint_velocity", "action": "hold", "joint": "A4", "value": 2.1, "limit": 1.9, "unit": "rad/s", "t_s": 2.0, "repeats": 0})
    lines("hlrobot/lwr/safety/event", "safety_event", {"check": "joint_velocity", "action": "hold", "joint": "A4", "value": 2.1, "limit": 1.9, "unit": "rad/s", "t_s": 2.5, "repeats": 3})
    lines("hlrobot/lwr/safety/event", "safety_event", {"check": "joint_torque", "action": "clamp", "joint": "A2", "t_s": 2.6, "repeats": 0})
    lines("hlrobot/lwr/link/mode", "link_mode", {"mode": "monitor", "previous": "command", "t_s": 3.0, "why": "the robot left command mode"})
    lines("hlrobot/lwr/motion", "motion", {"name": "T1", "status": "aborted", "reason": "watchdog: estop"})  # the command prints it
    lines("hlrobot/lwr/watchdog", "watchdog", {"event": {"event": "rearm", "reason": "none", "t_s": 4.0}})
    lines("hlrobot/lwr/plan", "plan", {"name": "T1"})
    assert got == [
        "hlrobot run: watchdog tripped (estop: hand in the workspace) at robot time 1.250 s; the arm holds, re-arm needed (`hlrobot rearm`)",
        "hlrobot run: safety hold: joint_velocity A4 2.1 beyond 1.9 rad/s at robot time 2.000 s",
        "hlrobot run: robot link: monitor mode at robot time 3.000 s (the robot left command mode)",
        "hlrobot run: watchdog re-armed at robot time 4.000 s",
    ]


def test_malformed_bodies_print_nothing_and_never_raise():
    got = []
    lines = EventLines("x", got.append)
    for body in (None, [], "text", {"event": "trip"}, {"event": {}}):
        lines("k", "watchdog", body)
        lines("k", "safety_event", body)
    assert got == []
