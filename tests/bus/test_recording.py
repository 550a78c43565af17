"""Recordings: append-only chunks, a torn tail tolerated, kill -9 loses at most the last chunk;
``hlrobot echo``, ``hlrobot record`` and ``hlrobot plot`` end to end."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import zenoh

from bus_helpers import Collector, LoopThread, bus_config, free_port, mock_runtime, wait_until
from hlrobot.bus.recording import RecordingError, RecordingWriter, read_recording
from hlrobot.bus.session import open_session
from hlrobot.bus.tracking import TrackingSeries
from hlrobot.cli.main import main
from hlrobot.app.tracking_figure import render_tracking_png
from hlrobot.control.joint_impedance import JointImpedance
from hlrobot.control.minimum_jerk import minimum_jerk_task_trajectory
from hlrobot.control.reference_player import ReferencePlayer
from hlrobot.driver.mock import MockDriver
from hlrobot.model.lwr4 import lwr4_model

REPO = Path(__file__).resolve().parents[2]


def _payload(i: int) -> bytes:
    return json.dumps({"v": 1, "kind": "test", "i": i}).encode()


def test_writer_flushes_whole_chunks_and_the_reader_gets_them_back(tmp_path):
    f = tmp_path / "r.jsonl"
    w = RecordingWriter(f, "x/**", chunk_messages=10, chunk_s=60.0)
    for i in range(25):
        w.write("x/a", _payload(i))
    assert w.chunks == 2 and w.messages == 20
    assert [s.payload["i"] for s in read_recording(f)] == list(range(20))  # the 3rd chunk is still in memory
    w.write("x/b", b"\x00\x01 not json")
    w.close()
    rec = read_recording(f)
    assert len(rec) == 26 and rec.samples[-1].raw == b"\x00\x01 not json" and rec.samples[-1].payload is None
    assert rec.headers[0]["keyexpr"] == "x/**" and not rec.torn_tail
    # append-only: a second recorder adds a header and its samples after the first one's
    with RecordingWriter(f, "x/**", chunk_messages=10) as w2:
        w2.write("x/a", _payload(99))
    rec = read_recording(f)
    assert len(rec.headers) == 2 and rec.samples[-1].payload["i"] == 99


def test_a_torn_last_line_is_dropped_and_corruption_elsewhere_is_named(tmp_path):
    f = tmp_path / "r.jsonl"
    with RecordingWriter(f, chunk_messages=5) as w:
        for i in range(10):
            w.write("x/a", _payload(i))
    data = f.read_bytes()
    f.write_bytes(data[:-7])  # cut inside the last line
    rec = read_recording(f)
    assert rec.torn_tail and [s.payload["i"] for s in rec] == list(range(9))
    lines = data.split(b"\n")
    lines[3] = b'{"t_ns": 1, "key": '
    f.write_bytes(b"\n".join(lines))
    with pytest.raises(RecordingError, match=r"r\.jsonl:4: corrupt line"):
        read_recording(f)


def test_killing_the_recorder_loses_at_most_the_last_chunk(tmp_path):
    port, chunk = free_port(), 50
    pub_session = open_session(bus_config(port), "runtime")
    out = tmp_path / "killed.jsonl"
    rec = subprocess.Popen(
        [sys.executable, "-m", "hlrobot", "record", "/hlrobot/test/**", "--out", str(out), "--connect", f"tcp/127.0.0.1:{port}",
         "--chunk-messages", str(chunk), "--chunk-s", "600"],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    try:
        pub = pub_session.declare_publisher("hlrobot/test/n", congestion_control=zenoh.CongestionControl.BLOCK, reliability=zenoh.Reliability.RELIABLE)
        wait_until(lambda: pub.matching_status.matching, 20.0)
        sent = 1025
        for i in range(sent):
            pub.put(_payload(i))
            if i % 100 == 0:
                time.sleep(0.01)
        # wait until the recorder has written the 20th chunk (all it can write before the kill)
        wait_until(lambda: out.exists() and out.read_bytes().count(b"\n") >= 1 + (sent // chunk) * chunk, 20.0)
        time.sleep(0.2)
        rec.send_signal(signal.SIGKILL)
        rec.wait(10)
        assert rec.returncode == -signal.SIGKILL
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait(10)
        pub_session.close()
    got = [s.payload["i"] for s in read_recording(out)]
    assert got == list(range(len(got)))  # a prefix, in order, nothing torn inside
    assert sent - len(got) < chunk, f"lost {sent - len(got)} samples, more than a chunk"
    assert len(got) == (sent // chunk) * chunk


@pytest.fixture
def moving_runtime():
    """A runtime on the mock driver (realtime) playing a Cartesian reference, published every cycle."""
    port = free_port()
    cfg = bus_config(port, state_decimation=1)
    arm = lwr4_model("industrial")
    drv = MockDriver([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0], model=arm, realtime=True)
    loop, bus, _ = mock_runtime(cfg, controller=JointImpedance(arm, [300.0] * 7, [30.0] * 7), driver=drv)
    yield loop, bus, cfg, port
    bus.close()


def test_echo_prints_pretty_json_with_the_rate(moving_runtime, capsys):
    loop, bus, cfg, port = moving_runtime
    with LoopThread(loop):
        assert main(["echo", "state", "--connect", f"tcp/127.0.0.1:{port}", "--count", "20", "--duration", "20"]) == 0
    out = capsys.readouterr().out
    headers = [ln for ln in out.splitlines() if ln.startswith("hlrobot/lwr/state")]
    assert len(headers) == 20 and "Hz]" in headers[-1] and "(application/json)" in headers[0]
    rate = float(headers[-1].split("[")[1].split(" Hz")[0])
    assert rate > 0
    assert '\n  "kind": "state",' in out  # indented JSON


def test_record_then_plot_reference_vs_real(moving_runtime, tmp_path, capsys):
    loop, bus, cfg, port = moving_runtime
    f, png = tmp_path / "run.jsonl", tmp_path / "run.png"
    T0 = lwr4_model("industrial").fk(loop.driver.q, "flange")
    tr = minimum_jerk_task_trajectory(T0, [0.0, 0.05, 0.0], [0.0, 0.0, 0.0], 0.5)
    with LoopThread(loop):
        # the motion starts once the recorder writes samples (a loaded machine may take a while to connect it)
        def start_when_recording() -> None:
            try:
                wait_until(lambda: f.exists() and f.read_bytes().count(b"\n") >= 2, 30.0)  # header + a sample
            finally:
                loop.start_motion(ReferencePlayer(tr), settle_s=5.0)

        starter = threading.Thread(target=start_when_recording, daemon=True)
        starter.start()
        assert main(["record", "--out", str(f), "--connect", f"tcp/127.0.0.1:{port}", "--duration", "3.0", "--chunk-s", "0.2"]) == 0
        starter.join(5)
    rec = read_recording(f)
    assert rec.by_key("ee") and rec.by_key("reference") and rec.by_key("state")
    assert "hlrobot/lwr/**" in str(rec.headers[0])  # by default everything of the robot, every level
    assert main(["plot", str(f), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    series = TrackingSeries.from_recording(rec)
    assert series.p_m.shape == series.p_ref_m.shape and series.p_m.shape[1] == 3 and len(series.t_s) > 100
    assert np.ptp(series.p_ref_m[:, 1]) > 0.01  # the reference moved along y
    assert "samples from" in capsys.readouterr().out


def test_plot_explains_a_recording_without_ee_and_reference(tmp_path, capsys):
    f = tmp_path / "r.jsonl"
    with RecordingWriter(f) as w:
        w.write("hlrobot/lwr/state", _payload(1))
    assert main(["plot", str(f), "--out", str(tmp_path / "x.png")]) == 1
    assert "no cycle has both an 'ee' sample" in capsys.readouterr().err


def test_the_same_figure_from_a_finished_motion(tmp_path):
    arrays = {
        "t_s": np.linspace(0, 1, 50), "p_ee": np.random.default_rng(0).normal(size=(50, 3)) * 1e-3 + 0.5,
        "p_ee_ref": np.full((50, 3), 0.5), "v_ee_ref": np.zeros((50, 6)),
    }
    out = render_tracking_png(TrackingSeries.from_motion(arrays), tmp_path / "m.png", "motion")
    assert out.stat().st_size > 1000
