"""Recordings in MCAP (``hlrobot record --out run.mcap``), for Foxglove Studio and the ``mcap`` CLI.

One channel per bus key (topic = the key, message encoding ``json``); each channel carries the
JSON Schema of its topic (:mod:`hlrobot.bus.schemas`, schema encoding ``jsonschema``) when the
key is one of the robot's, so Foxglove shows typed fields with their units. Message log time is
the host's wall clock [ns] (what Foxglove plots against), publish time the host's monotonic
clock [ns] (what the JSONL recordings keep as ``t_ns``). The header's metadata record
``hlrobot_recording`` holds the key expression and chunking.

Crash safety is the JSONL recorder's: :class:`McapRecordingWriter` finishes an MCAP chunk
every ``chunk_messages`` samples or ``chunk_s`` seconds, flushes and fsyncs it, so a recorder
that is killed loses at most the chunk in progress; the file then has no summary, and
:func:`read_mcap` (or ``mcap recover``) reads the complete chunks and says ``torn_tail``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from hlrobot.bus.recording import FORMAT_VERSION, RecordedSample, Recording, RecordingError
from hlrobot.bus.schemas import schema_for

PROFILE = ""  # no ROS profile: plain JSON messages


class McapRecordingWriter:
    """Same interface as :class:`~hlrobot.bus.recording.RecordingWriter`; ``root`` is the
    robot's key root (``hlrobot/lwr``) used to find each key's schema."""

    def __init__(self, path: Path | str, keyexpr: str = "", chunk_messages: int = 100, chunk_s: float = 0.5,
                 fsync: bool = True, root: str = "") -> None:
        from mcap.writer import CompressionType, Writer

        if chunk_messages < 1 or not chunk_s > 0:
            raise ValueError(f"chunk_messages must be >= 1 and chunk_s > 0 (got {chunk_messages}, {chunk_s})")
        self.path = Path(path)
        if self.path.exists() and self.path.stat().st_size > 0:
            raise RecordingError(f"{self.path}: exists; an MCAP recording is not appended to: choose a new file (JSONL recordings append)")
        self.chunk_messages, self.chunk_s, self.fsync, self.root = int(chunk_messages), float(chunk_s), fsync, root.rstrip("/")
        self._fh = open(self.path, "wb")
        # chunk size: far above a chunk's content, the chunks are ended by flush()
        self._w = Writer(self._fh, chunk_size=64 << 20, compression=CompressionType.ZSTD)
        self._w.start(profile=PROFILE, library=f"hlrobot (mcap recording {FORMAT_VERSION})")
        self._w.add_metadata("hlrobot_recording", {"keyexpr": keyexpr, "chunk_messages": str(self.chunk_messages),
                                                    "chunk_s": str(self.chunk_s), "started_unix_s": repr(time.time())})
        self._channels: dict[str, int] = {}
        self._seq: dict[int, int] = {}
        self._pending = 0
        self._last_flush = time.monotonic()
        self.messages = 0
        self.chunks = 0
        self._sync()

    def _channel(self, key: str) -> int:
        cid = self._channels.get(key)
        if cid is None:
            rel = key[len(self.root) + 1:] if self.root and key.startswith(self.root + "/") else None
            schema = schema_for(rel) if rel is not None else None
            sid = 0
            if schema is not None:
                sid = self._w.register_schema(name=schema.get("title", rel) or rel, encoding="jsonschema", data=json.dumps(schema).encode())
            cid = self._channels[key] = self._w.register_channel(topic=key, message_encoding="json", schema_id=sid)
            self._seq[cid] = 0
        return cid

    def write(self, key: str, payload: bytes, encoding: str = "application/json", t_ns: int | None = None) -> None:
        cid = self._channel(key)
        mono = time.monotonic_ns() if t_ns is None else int(t_ns)
        seq = self._seq[cid] = (self._seq[cid] + 1) & 0xFFFFFFFF
        self._w.add_message(channel_id=cid, log_time=time.time_ns(), publish_time=mono, data=bytes(payload), sequence=seq)
        self._pending += 1
        if self._pending >= self.chunk_messages:
            self.flush()

    def flush_if_due(self) -> None:
        if self._pending and time.monotonic() - self._last_flush >= self.chunk_s:
            self.flush()

    def seconds_until_due(self) -> float:
        return max(0.0, self.chunk_s - (time.monotonic() - self._last_flush))

    def flush(self) -> None:
        """End the MCAP chunk in progress, write, flush and fsync it."""
        self._last_flush = time.monotonic()
        if not self._pending:
            return
        self._w.flush()
        self._sync()
        self.messages += self._pending
        self._pending = 0
        self.chunks += 1

    def _sync(self) -> None:
        self._fh.flush()
        if self.fsync:
            os.fsync(self._fh.fileno())

    def close(self) -> None:
        if not self._fh.closed:
            self.flush()
            self._w.finish()  # the summary: indexes and statistics for seeking readers
            self._sync()
            self._fh.close()

    def __enter__(self) -> "McapRecordingWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_mcap(path: Path | str) -> Recording:
    """The samples of an MCAP recording, as :func:`~hlrobot.bus.recording.read_recording` gives
    them for JSONL (``t_ns`` = publish time, the host's monotonic clock)."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader

    p = Path(path)
    rec = Recording(p)
    try:
        fh = open(p, "rb")
    except OSError as exc:
        raise RecordingError(f"{p}: cannot read the recording: {exc.strerror}") from None
    with fh:
        reader = NonSeekingReader(fh, validate_crcs=True)
        try:
            for _schema, channel, message in reader.iter_messages(log_time_order=False):
                raw = bytes(message.data)
                try:
                    payload = json.loads(raw)
                    payload = payload if isinstance(payload, dict) else None
                except ValueError:
                    payload = None
                rec.samples.append(RecordedSample(int(message.publish_time), channel.topic, payload, None if payload is not None else raw,
                                                  "application/json" if channel.message_encoding == "json" else channel.message_encoding,
                                                  message.log_time / 1e9))
        except (McapError, EOFError, ValueError) as exc:  # a recorder killed mid-chunk: the complete chunks are kept
            if not rec.samples and not _has_magic(p):
                raise RecordingError(f"{p}: not an MCAP recording ({exc})") from None
            rec.torn_tail = True
        meta: dict = {}
        try:  # the metadata record comes before the first chunk: read the file again from its start
            fh.seek(0)
            for m in NonSeekingReader(fh).iter_metadata():
                if m.name == "hlrobot_recording":
                    meta = dict(m.metadata)
                    break
        except (McapError, EOFError, ValueError):
            pass
        rec.headers.append({"hlrobot_recording": FORMAT_VERSION, "format": "mcap", **meta})
    return rec


def _has_magic(p: Path) -> bool:
    try:
        with open(p, "rb") as fh:
            return fh.read(8) == b"\x89MCAP0\r\n"
    except OSError:
        return False
