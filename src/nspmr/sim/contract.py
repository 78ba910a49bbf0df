"""What a planner hands back, checked: targets, waits, events, stats, its sensor ring.

A planner is third-party code (a plugin, a notebook class), and what it
returns travels on: into the trajectory, the result's JSON, the bench
database, the plots.  The simulator reads every such value through these
functions, so that a value of the wrong kind ends the run with a status
(``invalid_action`` for an answer of ``act``, ``error`` for the rest) and a
message saying what was wrong, never with a traceback further on:

* :func:`read_target`: a target is two finite real numbers; a target whose
  ``len()`` or ``float()`` raises is no target;
* :func:`read_wait`: a wait is a finite positive time;
* :func:`read_events`: ``events`` is a list (or tuple) of at most
  :data:`MAX_EVENTS` :class:`~nspmr.core.actions.Event` objects, each with a
  text kind, a finite position, a whole step and a text note;
* :func:`read_stats`: ``stats()`` is a dict of text keys whose values are
  numbers, text, booleans or None (numpy scalars and small arrays are turned
  into them; a non-finite float becomes None, as JSON has none);
* :func:`sensor_problem`: a ring of at most :data:`~nspmr.core.limits.MAX_RAYS`.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from nspmr.core.actions import Event
from nspmr.core.checks import echo
from nspmr.core.limits import MAX_RAYS
from nspmr.core.observation import Point, SensorConfig

#: the most events one run may mark (a Bug planner marks a few per obstacle it meets)
MAX_EVENTS = 100_000
#: how deep and how long a stats value may nest (a list of lists, a dict of dicts)
_STATS_DEPTH, _STATS_ITEMS = 3, 1_000


def read_target(t: Any) -> Point | None:
    """``t`` as a point of two finite floats, or None if it is not one (whatever it raises)."""
    if type(t) is tuple and len(t) == 2 and type(t[0]) is float and type(t[1]) is float:
        return t if math.isfinite(t[0]) and math.isfinite(t[1]) else None   # the usual case
    try:
        if len(t) != 2:
            return None
        x, y = t
        if not all(isinstance(c, numbers.Real) and not isinstance(c, bool) for c in (x, y)):
            return None
        x, y = float(x), float(y)
    except Exception:  # noqa: BLE001 - a hostile __len__, __iter__ or __float__
        return None
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def read_wait(w: Any) -> float | None:
    """A wait as a float: 0.0 for none, a finite positive time, or None for a bad one."""
    if type(w) is float or type(w) is int:
        if w == 0:
            return 0.0
        return float(w) if math.isfinite(w) and w > 0 else None
    try:
        if not isinstance(w, numbers.Real) or isinstance(w, bool):
            return None
        f = float(w)
    except Exception:  # noqa: BLE001
        return None
    if f == 0:
        return 0.0
    return f if math.isfinite(f) and f > 0 else None


def read_flag(v: Any) -> bool | None:
    """An action's ``unreachable`` / ``gave_up`` as a bool, or None if it is not one."""
    if isinstance(v, bool):
        return v
    if type(v).__name__ in ("bool_",):       # numpy's
        return bool(v)
    return None


def _read_event(e: Any) -> tuple[Event | None, str | None]:
    """A planner's event as a clean Event (its position read once), or what is wrong with it."""
    if not isinstance(e, Event):
        return None, f"is a {type(e).__name__} {echo(e)}, not an nspmr Event"
    if not isinstance(e.kind, str):
        return None, f"has a kind {echo(e.kind)} that is not text"
    position = read_target(e.position)
    if position is None:
        return None, f"has a position {echo(e.position)} that is not two finite numbers"
    if not isinstance(e.step, numbers.Integral) or isinstance(e.step, bool):
        return None, f"has a step {echo(e.step)} that is not a whole number"
    if not isinstance(e.note, str):
        return None, f"has a note {echo(e.note)} that is not text"
    if type(e.position) is tuple and e.position == position:
        return e, None
    return Event(e.kind, position, int(e.step), e.note), None


def read_events(events: Any) -> tuple[list[Event], str | None]:
    """The planner's events as a clean list, and the problem that made it drop them, if any."""
    if events is None:
        return [], None
    if not isinstance(events, (list, tuple)):
        return [], f"the planner's events is a {type(events).__name__}, not a list of Events"
    if len(events) > MAX_EVENTS:
        return [], f"the planner marked {len(events):,} events, above the limit of {MAX_EVENTS:,}"
    out = []
    for i, e in enumerate(events):
        event, bad = _read_event(e)
        if event is None:
            return [], f"the planner's events[{i}] {bad}"
        out.append(event)
    return out, None


def _plain(v: Any, depth: int) -> tuple[Any, bool]:
    """``v`` as a JSON value (numpy scalars and arrays converted), and whether it could be."""
    if v is None or isinstance(v, (bool, str)):
        return v, True
    if isinstance(v, numbers.Integral):
        return int(v), True
    if isinstance(v, numbers.Real):
        f = float(v)
        return (f if math.isfinite(f) else None), True
    if hasattr(v, "dtype") and hasattr(v, "tolist") and getattr(v, "size", _STATS_ITEMS + 1) \
            <= _STATS_ITEMS:
        return _plain(v.tolist(), depth)
    if depth >= _STATS_DEPTH:
        return None, False
    if isinstance(v, (list, tuple)) and len(v) <= _STATS_ITEMS:
        out = []
        for x in v:
            p, ok = _plain(x, depth + 1)
            if not ok:
                return None, False
            out.append(p)
        return out, True
    if isinstance(v, dict) and len(v) <= _STATS_ITEMS and all(isinstance(k, str) for k in v):
        out_d = {}
        for k, x in v.items():
            p, ok = _plain(x, depth + 1)
            if not ok:
                return None, False
            out_d[k] = p
        return out_d, True
    return None, False


def read_stats(stats: Any) -> tuple[dict, str | None]:
    """``stats()``'s answer as a JSON-ready dict, and the problem if it is not one."""
    if not isinstance(stats, dict):
        return {}, f"stats() returned a {type(stats).__name__}, not a dict"
    if len(stats) > _STATS_ITEMS:
        return {}, f"stats() returned {len(stats):,} keys, above the limit of {_STATS_ITEMS:,}"
    out = {}
    for k, v in stats.items():
        if not isinstance(k, str):
            return {}, f"stats() has a key {echo(k)} that is not text"
        p, ok = _plain(v, 0)
        if not ok:
            return {}, (f"stats()[{echo(k)}] is a {type(v).__name__}, not a number, text, "
                        "a boolean or a small list or dict of them")
        out[k] = p
    return out, None


def sensor_problem(cfg: Any) -> str | None:
    """Why ``cfg`` is not a ring the simulator can cast, or None."""
    if not isinstance(cfg, SensorConfig):
        return f"sensor() returned {echo(cfg)}, not a SensorConfig"
    rays = cfg.rays
    if not isinstance(rays, int) or isinstance(rays, bool) or not 1 <= rays <= MAX_RAYS:
        return f"sensor() asks for {echo(rays)} rays; a ring has 1 to {MAX_RAYS:,}"
    rng = cfg.range
    if not isinstance(rng, numbers.Real) or isinstance(rng, bool) or not math.isfinite(rng) \
            or rng <= 0:
        return f"sensor() asks for a range of {echo(rng)}; a range is a positive finite number"
    return None
