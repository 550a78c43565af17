"""Recordings of bus samples: append-only JSON Lines, written in flushed and fsynced chunks.

File format (one JSON object per line, UTF-8):

- a header line whenever a recorder starts appending:
  ``{"hlrobot_recording": 1, "keyexpr": ..., "started_unix_s": ..., "chunk_messages": N, "chunk_s": T}``
- one line per sample: ``{"t_ns": <host monotonic ns>, "t_unix_s": ..., "key": ..., "encoding": ...,
  "payload": <the JSON payload>}``; a payload that is not JSON is stored as ``"payload_b64"``.

:class:`RecordingWriter` keeps lines in memory and writes, flushes and fsyncs them every
``chunk_messages`` samples or ``chunk_s`` seconds, whichever comes first, so a recorder that is
killed loses at most the chunk it had not written yet. A kill during a write can leave a torn
last line; :func:`read_recording` drops an unterminated or unparsable *last* line (and says so
in :attr:`Recording.torn_tail`) but refuses corruption anywhere else, naming the line.
"""

from __future__ import annotations

import base64
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

FORMAT_VERSION = 1


class RecordingError(ValueError):
    """A recording that cannot be read; names the file and line."""


class RecordingWriter:
    def __init__(self, path: Path | str, keyexpr: str = "", chunk_messages: int = 100, chunk_s: float = 0.5, fsync: bool = True) -> None:
        if chunk_messages < 1 or not chunk_s > 0:
            raise ValueError(f"chunk_messages must be >= 1 and chunk_s > 0 (got {chunk_messages}, {chunk_s})")
        self.path = Path(path)
        self.chunk_messages, self.chunk_s, self.fsync = int(chunk_messages), float(chunk_s), fsync
        self._fh = open(self.path, "ab")  # append-only: an existing recording is never rewritten
        self._lines: list[bytes] = []
        self._last_flush = time.monotonic()
        self.messages = 0  # samples written to disk
        self.chunks = 0
        header = {"hlrobot_recording": FORMAT_VERSION, "keyexpr": keyexpr, "started_unix_s": time.time(),
                  "chunk_messages": self.chunk_messages, "chunk_s": self.chunk_s}
        self._fh.write(_line(header))
        self._fh.flush()

    def write(self, key: str, payload: bytes, encoding: str = "application/json", t_ns: int | None = None) -> None:
        rec: dict[str, Any] = {"t_ns": time.monotonic_ns() if t_ns is None else t_ns, "t_unix_s": time.time(), "key": key, "encoding": encoding}
        try:
            rec["payload"] = json.loads(payload)
        except (ValueError, UnicodeDecodeError):
            rec["payload_b64"] = base64.b64encode(payload).decode("ascii")
        self._lines.append(_line(rec))
        if len(self._lines) >= self.chunk_messages:
            self.flush()

    def flush_if_due(self) -> None:
        if self._lines and time.monotonic() - self._last_flush >= self.chunk_s:
            self.flush()

    def seconds_until_due(self) -> float:
        return max(0.0, self.chunk_s - (time.monotonic() - self._last_flush))

    def flush(self) -> None:
        """Write the buffered chunk in one write, flush and fsync it."""
        self._last_flush = time.monotonic()
        if not self._lines:
            return
        n = len(self._lines)
        self._fh.write(b"".join(self._lines))
        self._fh.flush()
        if self.fsync:
            os.fsync(self._fh.fileno())
        self._lines.clear()
        self.chunks += 1
        self.messages += n

    def close(self) -> None:
        if not self._fh.closed:
            self.flush()
            self._fh.close()

    def __enter__(self) -> "RecordingWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _line(obj: dict) -> bytes:
    return json.dumps(obj, separators=(",", ":")).encode() + b"\n"


@dataclass
class RecordedSample:
    t_ns: int
    key: str
    payload: dict | None  # the decoded JSON payload (None when it was not JSON)
    raw: bytes | None = None  # the payload when it was not JSON
    encoding: str = ""
    t_unix_s: float = 0.0


@dataclass
class Recording:
    path: Path
    samples: list[RecordedSample] = field(default_factory=list)
    headers: list[dict] = field(default_factory=list)
    torn_tail: bool = False  # the last line was incomplete and was dropped

    def __iter__(self) -> Iterator[RecordedSample]:
        return iter(self.samples)

    def __len__(self) -> int:
        return len(self.samples)

    def by_key(self, suffix: str) -> list[RecordedSample]:
        """Samples whose key is ``suffix`` or ends with ``/suffix``."""
        return [s for s in self.samples if s.key == suffix or s.key.endswith("/" + suffix)]


def read_recording(path: Path | str) -> Recording:
    """A JSONL recording, or an MCAP one (``.mcap``: :func:`hlrobot.bus.mcap_recording.read_mcap`)."""
    p = Path(path)
    if p.suffix.lower() == ".mcap":
        from hlrobot.bus.mcap_recording import read_mcap

        return read_mcap(p)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise RecordingError(f"{p}: cannot read the recording: {exc.strerror}") from None
    rec = Recording(p)
    lines = data.split(b"\n")
    last = len(lines) - 1  # after a final newline the last element is b""
    for i, raw in enumerate(lines):
        if not raw.strip():
            continue
        try:
            obj = json.loads(raw)
            if not isinstance(obj, dict):
                raise ValueError("not a JSON object")
        except ValueError as exc:
            if i == last:  # no newline after it: a write cut short
                rec.torn_tail = True
                break
            raise RecordingError(f"{p}:{i + 1}: corrupt line in the middle of the recording ({exc})") from None
        if "hlrobot_recording" in obj:
            rec.headers.append(obj)
            continue
        try:
            raw_payload = base64.b64decode(obj["payload_b64"]) if "payload_b64" in obj else None
            rec.samples.append(RecordedSample(int(obj["t_ns"]), str(obj["key"]), obj.get("payload"), raw_payload,
                                              obj.get("encoding", ""), float(obj.get("t_unix_s", 0.0))))
        except (KeyError, TypeError, ValueError) as exc:
            raise RecordingError(f"{p}:{i + 1}: a sample line needs t_ns and key ({exc})") from None
    if not rec.headers and rec.samples:
        raise RecordingError(f"{p}: no hlrobot_recording header: not a recording made by `hlrobot record`")
    return rec
