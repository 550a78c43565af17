"""argparse ``type=`` checkers for numbers with a sign constraint: a bad value is a usage error
(exit 2) that names what is allowed, never a silently accepted negative count or timeout."""

from __future__ import annotations

import argparse
import math


def _number(kind: type, text: str, ok, allowed: str):
    try:
        v = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number; allowed: {allowed}") from None
    if (kind is float and not math.isfinite(v)) or not ok(v):
        raise argparse.ArgumentTypeError(f"{text!r} not allowed; allowed: {allowed}")
    return v


def non_negative_int(text: str) -> int:
    return _number(int, text, lambda v: v >= 0, "an integer >= 0")


def positive_int(text: str) -> int:
    return _number(int, text, lambda v: v >= 1, "an integer >= 1")


def non_negative_float(text: str) -> float:
    return _number(float, text, lambda v: v >= 0.0, "a number >= 0")


def positive_float(text: str) -> float:
    return _number(float, text, lambda v: v > 0.0, "a number > 0")


def port_number(text: str) -> int:
    return _number(int, text, lambda v: 0 <= v <= 65535, "a port number 0..65535 (0: any free port)")
