"""A running ``hlrobot serve`` (emulator in lockstep) while hypothesis throws arbitrary bytes and
JSON at every cmd/** key: nothing raises out of the inbox, every request is answered, and the loop
answers every measurement throughout (in lockstep a loop that stalled or died would leave the
emulator's measurements unanswered)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "app"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bus"))

from bus_helpers import Collector  # noqa: E402
from serve_helpers import running_serve  # noqa: E402

pytestmark = [pytest.mark.sim, pytest.mark.bus]

KEYS = ["cmd/estop", "cmd/rearm", "cmd/goal", "cmd/mode", "cmd/unknown", "cmd/goal/extra"]
JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=30),
    lambda c: st.lists(c, max_size=10) | st.dictionaries(st.sampled_from(["v", "task", "start", "goal", "duration_s", "mode", "id", "x"]) | st.text(max_size=8), c, max_size=6),
    max_leaves=40,
)
PAYLOADS = st.binary(max_size=2000) | JSON.map(lambda j: json.dumps(j).encode()) | st.sampled_from([
    b'{"task": "T1", "duration_s": null}', b'{"start": [0,0,0,0,0,0,0], "goal": [1,1,1,1,1,1,1], "duration_s": [1]}',
    b'{"id":' + b"[" * 1000 + b"]" * 1000 + b"}", b'{"task": "' + b"x" * 400_000 + b'"}', b'{"mode": "hold", "extra": 1}',
])


def test_a_running_serve_survives_arbitrary_payloads_on_every_cmd_key_and_answers_every_cycle():
    with running_serve() as run:
        tool, errors = run.tool, run.errors
        Collector(tool, "hlrobot/lwr/heartbeat").wait_for(lambda k, b: True, timeout_s=90.0)
        acks = Collector(tool, "hlrobot/lwr/ack")
        before = Collector(tool, "hlrobot/lwr/link").wait_for(lambda k, b: "stats" in b, timeout_s=10.0)[1]["stats"]
        sent = {"n": 0}

        @settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
        @given(key=st.sampled_from(KEYS), payload=PAYLOADS)
        def storm(key, payload):
            tool.put(f"hlrobot/lwr/{key}", payload)
            sent["n"] += 1
            sent["subscribed"] = sent.get("subscribed", 0) + (key.count("/") == 1 and key != "cmd/unknown")
            assert not errors

        storm()
        tool.put("hlrobot/lwr/cmd/goal", b'{"task": "T1", "id": "last"}')
        acks.wait_for(lambda k, b: b.get("id") == "last", timeout_s=30.0)
        acks.collect(1.0)  # answers the loop gave later in the same poll (mode after goal) arrive after it
        beats = Collector(tool, "hlrobot/lwr/heartbeat")
        beats.wait_for(lambda k, b: True, timeout_s=10.0)  # still alive after all of it
        after = Collector(tool, "hlrobot/lwr/link").wait_for(lambda k, b: "stats" in b, timeout_s=10.0)[1]["stats"]
        requests = [b for _, b, _ in acks.samples]
        assert all("ok" in b and "detail" in b for b in requests)
        assert any(not b["ok"] and b["detail"] for b in requests)
        answered = sum(b.get("refused", 1) for b in requests)
        assert answered == sent["subscribed"] + 1  # every request on a subscribed key got its answer (+ the last goal)
    assert not errors, errors
    assert not run.thread.is_alive()
    missed = after["krc"]["miss_counter"] - before["krc"]["miss_counter"]
    print(f"\n{sent['n']} hostile payloads: {len(requests)} acks; during them the KRC counted {missed} missed answers, "
          f"{after['accepted'] - before['accepted']} measurements accepted, {after['unanswered'] - before['unanswered']} unanswered")
    assert missed == 0 and after["unanswered"] == before["unanswered"]  # lockstep: every measurement was answered
    assert after["accepted"] > before["accepted"]
