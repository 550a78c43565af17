"""JSON Schemas of every topic the runtime publishes: the one place payloads and their units are
documented (tests/bus/test_schemas.py validates what a running runtime publishes against them;
MCAP recordings carry them, so Foxglove Studio shows typed fields).

Every payload is a JSON object ``{"v": 1, "kind": ..., ...}`` (``hlrobot.bus.codec``); numbers
that are not finite are ``null``. Units are in each field's ``description``. The full-rate
topics (state, ee, command, reference) are closed (no other fields); event topics name the
fields a consumer may rely on and allow more (diagnostics grow).

Keys are relative to the robot's root ``<prefix>/<robot>/`` (:func:`schema_for`).
"""

from __future__ import annotations

from typing import Any

JOINTS = 7


def _num(desc: str) -> dict:
    return {"type": ["number", "null"], "description": desc}


def _vec(n: int, desc: str) -> dict:
    return {"type": "array", "items": {"type": ["number", "null"]}, "minItems": n, "maxItems": n, "description": desc}


def _mat3(desc: str) -> dict:
    return {"type": "array", "items": _vec(3, "row"), "minItems": 3, "maxItems": 3, "description": desc}


def _str(desc: str, enum: list[str] | None = None) -> dict:
    out: dict[str, Any] = {"type": "string", "description": desc}
    if enum:
        out["enum"] = enum
    return out


def _obj(kind: str, title: str, props: dict, required: list[str], closed: bool) -> dict:
    props = {"v": {"const": 1, "description": "payload schema version"}, "kind": {"const": kind, "description": "payload kind"}, **props}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema", "title": title, "type": "object",
        "properties": props, "required": ["v", "kind", *required], "additionalProperties": not closed,
    }


_CYCLE = {"type": "integer", "minimum": 0, "description": "answered cycle of the runtime's loop"}
_T_S = _num("robot time of the measurement [s] (FRI timestamp)")
_MODE = _str("FRI interface mode", ["off", "monitor", "command"])
_POSE = {"type": "object", "properties": {"p": _vec(3, "position [m], world frame"), "R": _mat3("rotation matrix (world from frame), row-major")},
         "required": ["p", "R"], "additionalProperties": False}
_TWIST = {"type": "object", "properties": {"v": _vec(3, "linear velocity [m/s], world frame"), "w": _vec(3, "angular velocity [rad/s], world frame")},
          "required": ["v", "w"], "additionalProperties": False}

SCHEMAS: dict[str, dict] = {
    "state": _obj("state", "measured robot state", {
        "cycle": _CYCLE, "t_s": _T_S, "seq": {"type": "integer", "description": "FRI sequence counter of the measurement"},
        "mode": _MODE, "quality": _str("FRI link quality", ["unacceptable", "bad", "ok", "perfect"]),
        "q": _vec(JOINTS, "measured joint positions [rad], A1..A6 with E1"), "qd": _vec(JOINTS, "joint velocities [rad/s] (estimated)"),
        "tau_msr": _vec(JOINTS, "measured joint torques [Nm]"), "tau_ext": _vec(JOINTS, "estimated external joint torques [Nm]"),
    }, ["cycle", "t_s", "seq", "mode", "quality", "q", "qd", "tau_msr", "tau_ext"], closed=True),
    "ee": _obj("ee", "end-effector pose and twist", {
        "cycle": _CYCLE, "t_s": _T_S, "frame": _str("the model frame (robot.ee_frame)"), "pose": _POSE, "twist": _TWIST,
    }, ["cycle", "t_s", "frame", "pose", "twist"], closed=True),
    "command": _obj("command", "what was sent to the robot", {
        "cycle": _CYCLE, "t_s": _T_S, "mode": _str("command mode", ["joint_position", "cartesian_impedance", "joint_impedance"]),
        "q": _vec(JOINTS, "commanded joint positions [rad]"), "tau": _vec(JOINTS, "added joint torques [Nm]"),
        "stiffness": _vec(JOINTS, "joint stiffness [Nm/rad]"), "damping": _vec(JOINTS, "normalized joint damping [-]"),
    }, ["cycle", "t_s", "mode", "q", "tau", "stiffness", "damping"], closed=True),
    "reference": _obj("reference", "the controller's reference this cycle", {
        "cycle": _CYCLE, "t_s": _T_S, "t_ref_s": _num("time along the reference [s]"), "done": {"type": "boolean", "description": "the reference reached its end"},
        "cartesian": {"type": "boolean", "description": "pose and twist present"}, "elbow": {"type": "boolean", "description": "p_elbow present"},
        "joint": {"type": "boolean", "description": "q and qd present"}, "pose": _POSE, "twist": _TWIST,
        "p_elbow": _vec(3, "elbow reference [m], world frame"), "q": _vec(JOINTS, "joint reference [rad]"), "qd": _vec(JOINTS, "joint velocity reference [rad/s]"),
    }, ["cycle", "t_s", "t_ref_s", "done", "cartesian", "elbow", "joint"], closed=True),
    "heartbeat": _obj("heartbeat", "published by the loop itself (stops when the loop stalls)", {
        "t_ns": {"type": "integer", "description": "host monotonic clock [ns]"}, "cycle": _CYCLE, "t_s": _T_S,
        "seq": {"type": "integer"}, "mode": _MODE, "armed": {"type": "boolean", "description": "the watchdog is armed (not tripped)"},
    }, ["t_ns", "cycle", "t_s", "mode", "armed"], closed=False),
    "watchdog": _obj("watchdog", "watchdog status (periodic and on every change); 'event' on trips and re-arms", {
        "armed": {"type": "boolean"}, "reason": _str("trip reason ('none' while armed)"), "detail": _str("what tripped it, with numbers"),
        "trips": {"type": "integer", "minimum": 0}, "quality": {"type": ["string", "null"]},
        "last_period_s": _num("last measurement period [s] (host clock)"), "last_compute_s": _num("last cycle's compute time [s]"),
        "state_age_s": _num("age of the newest valid measurement [s] (host clock)"),
        "event": {"type": "object", "description": "the trip or re-arm this sample reports",
                  "properties": {"event": _str("what happened", ["trip", "rearm", "rearm_refused"]), "reason": _str("trip reason"),
                                 "detail": _str("details"), "value": _num("measured value (unit of the check)"), "limit": _num("limit (same unit)"),
                                 "t_ns": {"type": "integer", "description": "host monotonic clock [ns]"}, "t_s": _T_S},
                  "required": ["event", "reason", "detail", "t_s"]},
    }, ["armed", "reason", "detail", "trips"], closed=False),
    "safety/event": _obj("safety_event", "a safety check's onset (then every safety.event_repeat_s while it persists)", {
        "check": _str("the check, e.g. joint_velocity, workspace"), "action": _str("what the filter did", ["pass", "clamped", "hold"]),
        "joint": {"type": ["integer", "null"], "minimum": 0, "description": "joint index (0 = A1), for joint checks"},
        "axis": {"type": ["string", "null"], "description": "x, y or z, for the workspace check"},
        "value": _num("measured value, in 'unit'"), "limit": _num("the limit, in 'unit'"), "unit": {"type": ["string", "null"], "description": "unit of value and limit"},
        "cycle": _CYCLE, "t_s": _T_S, "repeats": {"type": "integer", "minimum": 0, "description": "0 at the onset, then the repeats"},
    }, ["check", "action", "value", "limit", "cycle", "t_s", "repeats"], closed=False),
    "link": _obj("link", "the driver's link statistics (every bus.status_period_s)", {
        "stats": {"type": "object", "description": "driver-specific counters (FRI: answer rate, sequence gaps, rejects by reason, KRC report)"},
    }, ["stats"], closed=False),
    "link/mode": _obj("link_mode", "the robot link entered or left command mode", {
        "mode": _MODE, "previous": _MODE, "t_s": _T_S, "cycle": _CYCLE, "why": _str("why, when known"),
    }, ["mode", "previous", "t_s", "cycle"], closed=False),
    "motion": _obj("motion", "a motion ended", {
        "name": _str("motion name"), "status": _str("how it ended", ["running", "completed", "aborted"]), "reason": _str("why it was aborted ('' when completed)"),
    }, ["name", "status", "reason"], closed=False),
    "plan": _obj("plan", "a new plan", {
        "name": _str("task or goal name"), "summary": {"type": "object", "description": "planner report (status, fPCs, clearance [m], solve time [s])"},
        "samples": {"type": "object", "description": "the references, ~50 samples/s: t_s [s], p_ee_m [m] and p_elbow_m [m] (null without an elbow task), world frame",
                    "properties": {"t_s": {"type": "array", "items": {"type": ["number", "null"]}},
                                   "p_ee_m": {"type": "array", "items": _vec(3, "EE position [m]")},
                                   "p_elbow_m": {"type": ["array", "null"], "items": _vec(3, "elbow position [m]")}}},
        "obstacles": {"type": "array", "description": "the obstacles around the motion, world frame (the tasks file's obstacle fields)", "items": {
            "type": "object", "required": ["kind", "center_m"], "properties": {
                "kind": _str("shape", ["sphere", "cylinder", "capsule", "box"]), "name": {"type": "string"},
                "center_m": _vec(3, "center [m]"), "rpy_rad": _vec(3, "orientation, roll pitch yaw [rad]"),
                "radius_m": _num("sphere, cylinder, capsule: radius [m]"), "length_m": _num("cylinder, capsule: length along local z [m]"),
                "size_m": _vec(3, "box: full edge lengths along local x y z [m]")}}},
    }, ["name", "summary", "samples", "obstacles"], closed=False),
    "metrics": _obj("metrics", "metrics of one finished motion (errors [m]/[rad], jerk, peaks, compute [us])", {
        "name": _str("motion name"), "metrics": {"type": "object"},
    }, ["name", "metrics"], closed=False),
    "ack": _obj("ack", "the runtime's answer to a cmd/* request", {
        "request": _str("request kind", ["estop", "rearm", "goal", "mode"]), "ok": {"type": "boolean"}, "detail": _str("what was done or why not"),
        "cycle": _CYCLE, "t_recv_ns": {"type": "integer", "description": "host monotonic clock when it arrived [ns]"},
        "source": {"type": ["string", "null"]}, "id": {"type": ["string", "null"], "description": "the request's id, echoed"},
    }, ["request", "ok", "detail"], closed=False),
    "goal/result": {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "serve: goal results, mode changes and readiness",
                    "type": "object", "properties": {"v": {"const": 1}, "kind": {"enum": ["goal_result", "mode", "serve"]}},
                    "required": ["v", "kind"], "additionalProperties": True},
    "runtime/exception": _obj("runtime_exception", "an exception inside a cycle (the loop held the arm and stopped)", {
        "type": _str("exception type"), "message": _str("its message"), "cycle": _CYCLE,
    }, ["type", "message", "cycle"], closed=False),
}


def schema_for(relative_key: str) -> dict | None:
    """The schema of a key relative to the robot's root (``state``, ``safety/event``), or None
    (requests on ``cmd/**`` are decoded by :mod:`hlrobot.bus.requests` instead)."""
    return SCHEMAS.get(relative_key)
