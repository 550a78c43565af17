"""MCAP recordings (a channel per key with its JSON Schema) and the payload schemas, checked
against what a running runtime publishes."""

from __future__ import annotations

import json
import time
from types import SimpleNamespace

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader

from bus_helpers import ROBOT, Collector, LoopThread, bus_config, free_port, mock_runtime, tool_session
from hlrobot.app.plan_topic import publish_plan
from hlrobot.bus.codec import encode
from hlrobot.bus.mcap_recording import McapRecordingWriter, read_mcap
from hlrobot.bus.recording import RecordingError, read_recording
from hlrobot.bus.schemas import SCHEMAS, schema_for
from hlrobot.cli.main import main
from hlrobot.config.tasks import ObstacleConfig

pytestmark = pytest.mark.bus
ROOT = f"hlrobot/{ROBOT}"


@pytest.fixture(scope="module")
def published():
    """Every sample a runtime publishes while it runs, is e-stopped, re-armed and sent a goal."""
    port = free_port()
    cfg = bus_config(port)
    loop, bus, _ = mock_runtime(cfg)
    tool = tool_session(cfg)
    col = Collector(tool, f"{ROOT}/**")
    try:
        with LoopThread(loop):
            col.wait_for(lambda k, p: k.endswith("/state"), 20.0)
            time.sleep(0.7)  # the periodic watchdog, link and heartbeat samples
            for kind, body in (("estop", {"source": "t", "id": "e"}), ("rearm", {"source": "t", "id": "r"}), ("goal", {"task": "T1", "id": "g"})):
                tool.put(f"{ROOT}/cmd/{kind}", encode(kind, body))
                time.sleep(0.3)
            from hlrobot.safety.events import SafetyAction, SafetyCheck, SafetyEvent

            ev = SafetyEvent(SafetyCheck.JOINT_VELOCITY, SafetyAction.HOLD, 3, 2.1, 1.9, 7, 0.5, "rad/s")
            bus.telemetry.events.submit(bus.keys.safety_event, "safety_event", ev.to_dict())  # as on_cycle drains them
            bus.telemetry.on_event("motion", {"name": "m", "status": "aborted", "reason": "test"})
            bus.telemetry.on_event("link/mode", {"mode": "monitor", "previous": "command", "t_s": 1.0, "cycle": 3, "why": "test"})
            bus.telemetry.on_event("runtime/exception", {"type": "E", "message": "m", "cycle": 3})
            traj = SimpleNamespace(t_s=np.linspace(0.0, 1.0, 1001), p_ee_m=np.zeros((1001, 3)), p_elbow_m=np.ones((1001, 3)))
            obstacles = [ObstacleConfig(kind="box", center_m=(0.5, 0.0, 0.2), size_m=(0.1, 0.2, 0.3)), ObstacleConfig(kind="sphere", center_m=(0.0, 0.4, 0.1), radius_m=0.1)]
            publish_plan(bus.telemetry, "T1", {"status": "ok"}, traj, obstacles)  # as Session.execute sends it
            bus.telemetry.publish_metrics("T1", {"ee_position_error_mean_m": 0.001})
            col.wait_for(lambda k, p: k.endswith("/metrics"), 10.0)
    finally:
        tool.close()
        bus.close()
    return col.samples


def test_every_published_payload_matches_its_documented_schema(published):
    seen = set()
    for key, body, _enc in published:
        rel = key[len(ROOT) + 1:]
        if rel.startswith("cmd/"):
            continue  # requests, decoded strictly by hlrobot.bus.requests
        schema = schema_for(rel)
        assert schema is not None, f"{key}: published but not documented in hlrobot/bus/schemas.py"
        jsonschema.validate(body, schema)
        seen.add(rel)
    assert set(SCHEMAS) - seen <= {"goal/result"}  # every documented topic was seen but serve's own
    for schema in SCHEMAS.values():
        jsonschema.Draft202012Validator.check_schema(schema)


def test_units_are_documented_for_the_full_rate_topics():
    for topic in ("state", "ee", "command", "reference"):
        text = json.dumps(SCHEMAS[topic])
        assert "[rad]" in text or "[m]" in text
        assert SCHEMAS[topic]["additionalProperties"] is False


def test_an_mcap_recording_has_a_channel_and_schema_per_key_and_reads_back(tmp_path, published):
    out = tmp_path / "run.mcap"
    with McapRecordingWriter(out, f"{ROOT}/**", chunk_messages=50, chunk_s=10.0, root=ROOT) as w:
        for i, (key, body, _enc) in enumerate(published):
            w.write(key, json.dumps(body).encode(), t_ns=1000 + i)
    with open(out, "rb") as fh:  # the mcap library's own seeking reader (the summary is there)
        reader = make_reader(fh)
        summary = reader.get_summary()
        topics = {c.topic: c for c in summary.channels.values()}
        assert f"{ROOT}/state" in topics and topics[f"{ROOT}/state"].message_encoding == "json"
        schema = summary.schemas[topics[f"{ROOT}/state"].schema_id]
        assert schema.encoding == "jsonschema" and json.loads(schema.data) == SCHEMAS["state"]
        assert summary.statistics.message_count == len(published)
    rec = read_recording(out)  # dispatches on .mcap
    assert [s.key for s in rec] == [k for k, _, _ in published] and not rec.torn_tail
    assert [s.t_ns for s in rec][:3] == [1000, 1001, 1002]
    assert rec.headers[0]["format"] == "mcap" and rec.headers[0]["keyexpr"] == f"{ROOT}/**"


def test_a_killed_mcap_recorder_loses_at_most_its_chunk_in_progress(tmp_path):
    out = tmp_path / "killed.mcap"
    w = McapRecordingWriter(out, "x/**", chunk_messages=10, chunk_s=60.0, root=ROOT)
    for i in range(25):
        w.write(f"{ROOT}/state", encode("state", {"i": i}))
    # killed here: no close(), no summary; 2 chunks (20 samples) are on disk
    w._fh.flush()
    rec = read_mcap(out)
    assert [s.payload["i"] for s in rec] == list(range(20)) and rec.torn_tail


def test_an_existing_mcap_file_is_not_overwritten(tmp_path):
    out = tmp_path / "old.mcap"
    out.write_bytes(b"precious")
    with pytest.raises(RecordingError, match="exists"):
        McapRecordingWriter(out)
    assert out.read_bytes() == b"precious"
    assert main(["record", "--out", str(out), "--duration", "0.1", "--connect", f"tcp/127.0.0.1:{free_port()}"]) == 2


def test_plot_reads_an_mcap_recording(tmp_path, published, capsys):
    out = tmp_path / "run.mcap"
    with McapRecordingWriter(out, f"{ROOT}/**", root=ROOT) as w:
        for key, body, _enc in published:
            w.write(key, json.dumps(body).encode())
    # the mock runtime's reference has no Cartesian part: plot says so by name, from the MCAP file
    assert main(["plot", str(out), "--out", str(tmp_path / "p.png")]) == 1
    assert "no cycle has both an 'ee' sample and a Cartesian 'reference' sample" in capsys.readouterr().err
