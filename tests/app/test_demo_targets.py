"""The demo's targets: missing data fails where a target applies; obstacle targets are n/a without obstacles."""

from __future__ import annotations

from hlrobot.app.demo import _target_rows, format_targets


def _result(n_obstacles: int, hand=0.04, robot=0.05, contacts=0) -> dict:
    return {
        "metrics": {"ee_position_error_mean_m": 0.001, "ee_orientation_error_mean_rad": 0.001, "ee_speed_peaks": 1, "ee_reference_speed_peaks": 1},
        "plan": {"status": "ok", "min_clearance_m": hand, "clearance_margin_m": 0.03},
        "simulator": {"contacts": {"cycles_in_contact": contacts}},
        "motion_status": "completed", "robot_clearance_m": robot, "watchdog_trips": 0, "n_obstacles": n_obstacles,
    }


def _row(rows, name):
    return next(r for r in rows if r["target"].startswith(name))


def test_every_target_met_with_data():
    rows = _target_rows(_result(2))
    assert all(r["met"] and r["applies"] for r in rows)


def test_missing_clearance_or_contact_data_fails_where_obstacles_are():
    rows = _target_rows(_result(2, hand=None, robot=None, contacts=None))
    for name in ("planned hand clearance", "robot clearance", "robot contacts"):
        r = _row(rows, name)
        assert r["applies"] and not r["met"] and r["missing"], r
    text = format_targets({"targets": rows})
    assert text.count("MISS") == 3 and "no data" in text


def test_obstacle_targets_do_not_apply_without_obstacles():
    rows = _target_rows(_result(0, hand=None, robot=None, contacts=None))
    for name in ("planned hand clearance", "robot clearance", "robot contacts"):
        r = _row(rows, name)
        assert not r["applies"] and r["met"] and r["required"] == "n/a: no obstacles"
    assert "n/a" in format_targets({"targets": rows})
