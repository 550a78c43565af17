"""Progress display for long steps (demo, experiment): a one-line bar on a terminal, plain lines otherwise."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """``with Progress("executing T1", total=1.0) as p: p.update(fraction)``."""

    def __init__(self, label: str, total: float = 1.0, stream: TextIO | None = None, width: int = 30) -> None:
        self.label, self.total, self.width = label, float(total), width
        self.stream = stream or sys.stdout
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._t0 = time.monotonic()
        self._last_pct = -1

    def __enter__(self) -> "Progress":
        if not self.tty:
            print(f"{self.label} ...", file=self.stream, flush=True)
        else:
            self.update(0.0)
        return self

    def update(self, done: float) -> None:
        frac = 0.0 if self.total <= 0 else min(1.0, max(0.0, done / self.total))
        pct = int(frac * 100)
        if pct == self._last_pct:
            return
        self._last_pct = pct
        if self.tty:
            n = int(frac * self.width)
            bar = "#" * n + "-" * (self.width - n)
            print(f"\r{self.label} [{bar}] {pct:3d}%", end="", file=self.stream, flush=True)
        elif pct % 25 == 0 and pct not in (0, 100):
            print(f"  {self.label}: {pct}%", file=self.stream, flush=True)

    def done(self, note: str = "") -> None:
        dt = time.monotonic() - self._t0
        tail = f" ({note})" if note else ""
        if self.tty:
            self._last_pct = -1
            self.update(self.total)
            print(f" {dt:.1f} s{tail}", file=self.stream, flush=True)
        else:
            print(f"{self.label}: done in {dt:.1f} s{tail}", file=self.stream, flush=True)

    def __exit__(self, *exc: object) -> None:
        if exc[0] is None and self._last_pct >= 0 and self.tty and self._last_pct < 100:
            print(file=self.stream, flush=True)


def step(label: str, stream: TextIO | None = None) -> Progress:
    return Progress(label, 1.0, stream)
