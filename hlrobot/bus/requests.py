"""Strict decoders of the operator requests on ``cmd/*``: anything a peer publishes is checked
here before the runtime acts on it.

Every request is a JSON object of at most :data:`MAX_REQUEST_BYTES` (the size is checked before
parsing); its keys must be those of its schema (unknown keys are refused, so a misspelt field
never silently falls back to a default), each of the declared type and range. Nesting deeper
than a schema allows cannot get through: no field holds more than a flat list of numbers.
:func:`decode_request` raises :class:`RequestError` naming the field, what it got and what is
allowed; it never raises anything else (a hostile payload cannot escape the inbox).

Common optional fields of every request: ``v`` (schema version, 1), ``kind`` (the request name),
``source`` and ``id`` (strings, echoed in the ack), ``t_ns`` (sender clock [ns], echoed),
``reason`` (free text, e-stop and re-arm).

- ``estop``, ``rearm``: the common fields only.
- ``mode``: ``mode`` (required; a name of at most 32 characters; the runtime decides which exist).
- ``goal``: either ``task`` (a task name) or ``start`` and ``goal`` (7 finite joint angles of the
  human arm [rad], each within +-2 pi) with optional ``duration_s`` (0.2 .. 30 [s]); optional
  ``obstacles`` (a scene name) either way.
"""

from __future__ import annotations

import json
import math
from typing import Any, Callable

from hlrobot.bus.codec import SCHEMA_VERSION

#: largest request payload accepted [bytes]; larger ones are refused before parsing
MAX_REQUEST_BYTES = 4096
MAX_TEXT = 256  # characters of a free-text field (reason)
MAX_NAME = 64  # characters of a name or id
REQUEST_KINDS = ("estop", "rearm", "goal", "mode")


class RequestError(ValueError):
    """A request that does not match its schema (the message names the field and what is allowed)."""


def _name(limit: int = MAX_NAME) -> Callable[[str, Any], Any]:
    def check(key: str, v: Any) -> Any:
        if not isinstance(v, str) or not v or len(v) > limit:
            raise RequestError(f"{key!r} must be a non-empty string of at most {limit} characters, got {_show(v)}")
        return v

    return check


def _text(key: str, v: Any) -> Any:
    if not isinstance(v, str) or len(v) > MAX_TEXT:
        raise RequestError(f"{key!r} must be a string of at most {MAX_TEXT} characters, got {_show(v)}")
    return v


def _int(key: str, v: Any) -> Any:
    if isinstance(v, bool) or not isinstance(v, int) or not -(2**63) <= v < 2**63:
        raise RequestError(f"{key!r} must be a 64-bit integer, got {_show(v)}")
    return v


def _version(key: str, v: Any) -> Any:
    if isinstance(v, bool) or v != SCHEMA_VERSION:
        raise RequestError(f"{key!r}: schema version {_show(v)} is not supported (this hlrobot speaks v{SCHEMA_VERSION})")
    return v


def _number(lo: float, hi: float, unit: str) -> Callable[[str, Any], Any]:
    def check(key: str, v: Any) -> Any:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
            raise RequestError(f"{key!r} must be a number in {lo:g} .. {hi:g} [{unit}], got {_show(v)}")
        return float(v)

    return check


def _angles(key: str, v: Any) -> Any:
    lim = 2.0 * math.pi
    if not isinstance(v, list) or len(v) != 7 or not all(
        not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x) and -lim <= x <= lim for x in v
    ):
        raise RequestError(f"{key!r} must be a list of 7 finite joint angles within +-2 pi [rad], got {_show(v)}")
    return [float(x) for x in v]


_COMMON: dict[str, Callable[[str, Any], Any]] = {
    "v": _version, "kind": _name(16), "source": _name(), "id": _name(), "t_ns": _int, "reason": _text,
}
SCHEMAS: dict[str, dict[str, Callable[[str, Any], Any]]] = {
    "estop": dict(_COMMON),
    "rearm": dict(_COMMON),
    "mode": {**_COMMON, "mode": _name(32)},
    "goal": {**_COMMON, "task": _name(), "obstacles": _name(), "start": _angles, "goal": _angles, "duration_s": _number(0.2, 30.0, "s")},
}


def _show(v: Any) -> str:
    s = json.dumps(v) if isinstance(v, (str, int, float, bool, type(None))) else type(v).__name__
    return s if len(s) <= 40 else s[:37] + "..."


def decode_request(kind: str, payload: bytes | bytearray | memoryview) -> dict:
    """The checked fields of a ``kind`` request; :class:`RequestError` says what is wrong."""
    schema = SCHEMAS.get(kind)
    if schema is None:
        raise RequestError(f"unknown request {kind!r}; valid: {', '.join(REQUEST_KINDS)}")
    n = len(payload)
    if n > MAX_REQUEST_BYTES:
        raise RequestError(f"{kind}: payload of {n} bytes refused; allowed: at most {MAX_REQUEST_BYTES}")
    try:
        text = bytes(payload).decode("utf-8")
        data = json.loads(text) if text.strip() else {}
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise RequestError(f"{kind}: payload is not JSON ({type(exc).__name__}: {str(exc)[:80]})") from None
    if not isinstance(data, dict):
        raise RequestError(f"{kind}: payload must be a JSON object, got {type(data).__name__}")
    unknown = sorted(k for k in data if k not in schema)
    if unknown:
        raise RequestError(f"{kind}: unknown field {_show(unknown[0])}; allowed: {', '.join(schema)}")
    out = {k: schema[k](k, v) for k, v in data.items()}
    if "kind" in out and out["kind"] != kind:
        raise RequestError(f"{kind}: 'kind' says {out['kind']!r}; a request on cmd/{kind} must say {kind!r} or leave it out")
    if kind == "mode" and "mode" not in out:
        raise RequestError('mode: needs {"mode": <name>}')
    if kind == "goal":
        by_task, by_pose = "task" in out, ("start" in out or "goal" in out)
        if by_task == by_pose:
            raise RequestError('goal: needs either {"task": <name>} or {"start": [7 angles], "goal": [7 angles]} [rad], not both')
        if by_pose and not ("start" in out and "goal" in out):
            raise RequestError('goal: "start" and "goal" go together (7 joint angles each [rad])')
        if by_task and "duration_s" in out:
            raise RequestError('goal: "duration_s" is for start/goal requests; a task has its own duration')
    return out
