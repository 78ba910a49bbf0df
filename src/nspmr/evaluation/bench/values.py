"""Every value read back from a bench database, checked.

A database is input like any file: it may have been written by another program,
edited by hand, or damaged.  Readers (``report``, ``--csv``, ``--paired``,
``--html``, ``show``) take their rows through :func:`select`, which checks each
value against what nspmr writes in its column (its type, its range, JSON where
JSON is stored, a known status) and refuses anything else with one
:class:`DatabaseError` line naming the run, the column and the value.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Callable
from typing import Any

from nspmr.core.errors import DatabaseError

from . import schema


def _statuses() -> frozenset[str]:
    from nspmr.core.status import Status

    return frozenset(s.value for s in Status)


#: the statuses nspmr stores (the simulator's; the bench's ``timeout`` and ``error`` too)
STATUSES = _statuses()
#: at most this many points in one stored trajectory (the simulator's step cap, plus one)
MAX_POINTS = 5_000_001


def _echo(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


class Bad(ValueError):
    """A stored value that is not one nspmr writes (the message says why)."""


def text(v, none: bool = False) -> str | None:
    if v is None and none:
        return None
    if not isinstance(v, str):
        raise Bad("expected text")
    return v


def integer(v, none: bool = False, low: int | None = None, high: int | None = None):
    if v is None and none:
        return None
    if type(v) is not int:
        raise Bad("expected a whole number")
    if (low is not None and v < low) or (high is not None and v > high):
        raise Bad(f"out of range [{low}, {high}]")
    return v


def real(v, none: bool = True, low: float | None = None, positive: bool = False):
    if v is None and none:
        return None
    if type(v) not in (int, float) or not math.isfinite(v):
        raise Bad("expected a finite number")
    if (low is not None and v < low) or (positive and v <= 0):
        raise Bad("out of range")
    return float(v)


def clearance(v):
    """A clearance (m): a number >= 0, +inf without any obstacle, or NULL."""
    if v is None:
        return None
    if type(v) not in (int, float) or math.isnan(v) or v < 0:
        raise Bad("expected a number >= 0")
    return float(v)


def json_object(v, none: bool = False) -> str | None:
    """JSON text of an object (returned as the text, once it parses)."""
    if v is None and none:
        return None
    if not isinstance(v, str):
        raise Bad("expected JSON text")
    try:
        got = json.loads(v)
    except ValueError:
        raise Bad("not valid JSON") from None
    if not isinstance(got, dict):
        raise Bad("expected a JSON object")
    return v


def status(v) -> str:
    if v not in STATUSES:
        raise Bad("not a status nspmr writes")
    return v


#: the check of each column, by its name in a SELECT (the part after the table's alias)
CHECKS: dict[str, Callable[[Any], Any]] = {
    "id": lambda v: integer(v, low=1),
    "experiment_id": lambda v: integer(v, low=1),
    "name": text,
    "command": text,
    "created_at": text,
    "host": text,
    "nspmr_version": lambda v: text(v, none=True),
    "planner": text,
    "options": json_object,
    "sensor_range": lambda v: real(v, positive=True),
    "srange": lambda v: real(v, positive=True),
    "map": text,
    "row": lambda v: integer(v, low=0),
    "seed": integer,
    "status": status,
    "path_length": lambda v: real(v, low=0.0),
    "optimal_length": lambda v: real(v, low=0.0),
    "octile_length": lambda v: real(v, low=0.0),
    "travel_time_s": lambda v: real(v, low=0.0),
    "clearance_min_m": clearance,
    "clearance_mean_m": clearance,
    "heading_change_per_m": lambda v: real(v, low=0.0),
    "sharp_turns": lambda v: integer(v, none=True, low=0),
    "optimum_note": lambda v: text(v, none=True),
    "steps": lambda v: integer(v, none=True, low=0, high=MAX_POINTS),
    "planning_time_s": lambda v: real(v, low=0.0),
    "noise": json_object,
    "reachable": lambda v: integer(v, none=True, low=0, high=1),
    "radius": lambda v: real(v, low=0.0),
    "sensor_rays": lambda v: integer(v, none=True, low=0),
    "message": lambda v: text(v, none=True),
    "points": lambda v: integer(v, none=True, low=0, high=MAX_POINTS),
    "encoding": lambda v: text(v, none=True),
    "xy": lambda v: v if v is None or isinstance(v, bytes) else _raise("expected a blob"),
    "times": lambda v: v if v is None or isinstance(v, bytes) else _raise("expected a blob"),
    "meta": lambda v: json_object(v, none=True),
    "events": lambda v: text(v, none=True),
}


def _raise(problem: str):
    raise Bad(problem)


def _column(expr: str) -> str:
    name = expr.split(" AS ")[-1].strip()
    return name.split(".")[-1]


def check_row(db: str, names: list[str], row: tuple, rid=None) -> tuple:
    """``row`` with each value checked by its column's rule (see :data:`CHECKS`)."""
    out = []
    for name, v in zip(names, row):
        try:
            out.append(CHECKS[name](v) if name in CHECKS else v)
        except Bad as e:
            who = f"run {rid}" if rid is not None else "a row"
            raise DatabaseError(db, None, f"{who}: column {name} holds {_echo(v)}: {e}; "
                                "not a value nspmr writes (a damaged or foreign "
                                "database)") from None
    return tuple(out)


def select(conn: sqlite3.Connection, db: str, exprs: list[str], rest: str,
           args: tuple = ()) -> list[tuple]:
    """``SELECT exprs rest`` with every value checked; the run's id is named in a refusal
    when ``r.id`` is among ``exprs``."""
    names = [_column(e) for e in exprs]
    try:
        rows = conn.execute(f"SELECT {', '.join(exprs)} {rest}", args).fetchall()
    except sqlite3.Error as e:
        raise schema.failure(db, e, None, "reading its runs") from None
    at = names.index("id") if "id" in names else None
    return [check_row(db, names, r, r[at] if at is not None else None) for r in rows]
