"""The strict request decoders (hlrobot.bus.requests) against hostile payloads: every input is
either a checked request or a RequestError that names the field; nothing else escapes."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hlrobot.bus.requests import MAX_REQUEST_BYTES, REQUEST_KINDS, RequestError, decode_request

JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=20),
    lambda children: st.lists(children, max_size=8) | st.dictionaries(st.text(max_size=10), children, max_size=8),
    max_leaves=30,
)
KEYS = st.sampled_from(["v", "kind", "source", "id", "t_ns", "reason", "mode", "task", "obstacles", "start", "goal", "duration_s", "x"])


def _decodes_or_refuses(kind: str, payload: bytes) -> dict | None:
    try:
        return decode_request(kind, payload)
    except RequestError as exc:
        assert str(exc)  # a message a user can read
        return None


@settings(max_examples=300, deadline=None)
@given(kind=st.sampled_from(REQUEST_KINDS), payload=st.binary(max_size=600))
def test_arbitrary_bytes_are_refused_or_decoded_never_raise(kind, payload):
    _decodes_or_refuses(kind, payload)


@settings(max_examples=400, deadline=None)
@given(kind=st.sampled_from(REQUEST_KINDS), body=st.dictionaries(KEYS, JSON, max_size=6))
def test_arbitrary_json_objects_are_refused_or_decoded_to_checked_fields(kind, body):
    out = _decodes_or_refuses(kind, json.dumps(body, allow_nan=True).encode())
    if out is None:
        return
    assert set(out) <= set(body)
    for key in ("start", "goal"):
        if key in out:
            assert len(out[key]) == 7 and all(isinstance(x, float) for x in out[key])
    if "duration_s" in out:
        assert 0.2 <= out["duration_s"] <= 30.0


@pytest.mark.parametrize(
    "kind, payload, words",
    [
        ("goal", {"task": "T1", "duration_s": None}, "duration_s"),
        ("goal", {"start": [0.0] * 7, "goal": [0.1] * 7, "duration_s": None}, "duration_s"),
        ("goal", {"start": [0.0] * 7, "goal": [0.1] * 7, "duration_s": [1]}, "duration_s"),
        ("goal", {"start": [0.0] * 7, "goal": [0.1] * 7, "duration_s": True}, "duration_s"),
        ("goal", {"start": [0.0] * 6, "goal": [0.1] * 7}, "7 finite"),
        ("goal", {"start": [float("nan")] * 7, "goal": [0.1] * 7}, "7 finite"),
        ("goal", {"start": [[0.0]] * 7, "goal": [0.1] * 7}, "7 finite"),
        ("goal", {"task": "T1", "start": [0.0] * 7, "goal": [0.1] * 7}, "not both"),
        ("goal", {"task": "T1", "speed": 3}, "unknown field \"speed\""),
        ("goal", {}, "either"),
        ("goal", {"task": "T1", "v": 2}, "schema version"),
        ("goal", {"task": "T1", "kind": "estop"}, "'kind'"),
        ("mode", {}, "needs"),
        ("mode", {"mode": 3}, "'mode'"),
        ("estop", {"source": "x" * 1000}, "'source'"),
        ("rearm", {"t_ns": 1.5}, "'t_ns'"),
    ],
)
def test_malformed_fields_are_refused_by_name(kind, payload, words):
    with pytest.raises(RequestError, match=None) as exc:
        decode_request(kind, json.dumps(payload).encode())
    assert words in str(exc.value)


@pytest.mark.parametrize("depth", [100, 1000, 100_000])
def test_deep_nesting_is_refused_without_a_recursion_error(depth):
    payload = ('{"id":' + "[" * depth + "]" * depth + "}").encode()
    with pytest.raises(RequestError):
        decode_request("estop", payload)


def test_oversized_payloads_are_refused_before_parsing():
    huge = json.dumps({"task": "T1", "reason": "x" * (400 * 1024)}).encode()
    with pytest.raises(RequestError, match=f"at most {MAX_REQUEST_BYTES}"):
        decode_request("goal", huge)


def test_huge_numbers_are_refused():
    with pytest.raises(RequestError):
        decode_request("rearm", b'{"t_ns": ' + b"9" * 5000 + b"}")
    with pytest.raises(RequestError, match="duration_s"):
        decode_request("goal", b'{"start": [0,0,0,0,0,0,0], "goal": [0,0,0,0,0,0,0], "duration_s": 1e999}')


def test_the_requests_hlrobot_tools_send_are_accepted():
    assert decode_request("estop", b'{"v":1,"kind":"estop","source":"cli","reason":"test","t_ns":5,"id":"a"}')["source"] == "cli"
    assert decode_request("goal", b'{"v":1,"task":"T2","obstacles":"paper"}') == {"v": 1, "task": "T2", "obstacles": "paper"}
    g = decode_request("goal", b'{"start":[0,0,0,0,0,0,0],"goal":[0.1,0,0,0,0,0,0],"duration_s":2}')
    assert g["duration_s"] == 2.0 and g["goal"][0] == 0.1
    assert decode_request("mode", b'{"mode":"hold"}') == {"mode": "hold"}
    assert decode_request("rearm", b"") == {}
