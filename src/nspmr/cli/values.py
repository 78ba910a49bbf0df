"""The value types of the ``nspmr`` flags (argparse ``type=`` callables).

Each reads one flag's text and raises :class:`argparse.ArgumentTypeError` with
what it got (argparse turns that into the one ``error:`` line); every number
has bounds, from :mod:`nspmr.core.limits`.
"""

from __future__ import annotations

import argparse
import math

from nspmr.core import checks
from nspmr.core.errors import InputError
from nspmr.core.limits import (
    MAX_COORDINATE,
    MAX_FRAMES,
    MAX_NOISE_SEEDS,
    MAX_ROWS,
    MAX_RUN_ID,
    MAX_STEPS,
    MAX_TIMEOUT,
    MAX_WORKERS,
    MIN_LENGTH,
)


def _number(text: str) -> float:
    """``text`` as a float, or the argparse error that names what it got."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {checks.echo(text)}") from None


def _positive_float(flag: str, least: float = 0.0, most: float = math.inf, unit: str = "m"):
    def parse(text: str) -> float:
        v = _number(text)
        for bad, what in ((not math.isfinite(v) or v <= 0, "a positive finite number"),
                          (v < least, f"at least {least:g} {unit}"),
                          (v > most, f"at most {most:g} {unit}")):
            if bad:
                raise argparse.ArgumentTypeError(f"must be {what}, got {checks.echo(text)}")
        return v
    parse.__name__ = flag
    return parse


def _nonneg_float(flag: str):
    def parse(text: str) -> float:
        v = _number(text)
        if not math.isfinite(v) or v < 0 or v > MAX_COORDINATE:
            raise argparse.ArgumentTypeError(f"must be zero or a positive finite number of at "
                                             f"most {MAX_COORDINATE:g}, got {checks.echo(text)}")
        return v
    parse.__name__ = flag
    return parse


def _length(flag: str):
    """A positive length in metres of at least MIN_LENGTH (a step, a range, a resolution)."""
    return _positive_float(flag, MIN_LENGTH)


def _int_in(low: int, high: int):
    """An argparse type: a whole number in [low, high] (every integer flag has an upper
    bound, from :mod:`nspmr.core.limits`, so that no count reaches a compiled kernel or an
    allocation too large for it)."""
    def parse(text: str) -> int:
        digits = text.strip().lstrip("+-")
        if digits.isdigit() and len(digits) > 30:
            raise argparse.ArgumentTypeError(f"must lie in [{low:,}, {high:,}], got a whole "
                                             f"number of {len(digits):,} digits")
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {checks.echo(text)}") \
                from None
        if v < low or v > high:
            raise argparse.ArgumentTypeError(f"must lie in [{low:,}, {high:,}], got "
                                             f"{checks.echo(text)}")
        return v
    return parse


_steps_int = _int_in(1, MAX_STEPS)
_frames_int = _int_in(1, MAX_FRAMES)
_row_int = _int_in(0, MAX_ROWS)
_limit_int = _int_in(1, MAX_ROWS)
_seeds_int = _int_in(1, MAX_NOISE_SEEDS)
_workers_int = _int_in(1, MAX_WORKERS)
_run_id_int = _int_in(1, MAX_RUN_ID)


def _timeout(flag: str):
    """A wall-clock bound in seconds, positive and at most MAX_TIMEOUT."""
    return _positive_float(flag, most=MAX_TIMEOUT, unit="s")


def _option(text: str) -> tuple[str, str]:
    """``KEY=VALUE``; the value stays text until the planner's declared kind reads it."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value


def _point_arg(flag: str):
    def parse(text: str) -> tuple[float, float]:
        try:
            return checks.point(text, "", "", error=InputError)
        except InputError as e:
            raise argparse.ArgumentTypeError(e.problem) from None
    parse.__name__ = flag
    return parse
