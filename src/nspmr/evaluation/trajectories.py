"""Stored trajectories: each bench run's path, clock and events, kept compactly in SQLite.

A run's record lives in the ``trajectories`` table, keyed by the run's id:

* ``xy``: the trajectory as float64, every x then every y, and ``times``:
  the simulated clock at each point.  Both are stored exactly (no rounding, so a
  stored run draws the very vertices its run produced) and compactly: the
  eight bytes of every number are regrouped by significance (byte shuffle,
  as Blosc and HDF5 do) before zlib, so that the high bytes, which barely
  change from one lattice step to the next, compress into almost nothing.
* ``events``: JSON of the hit, leave and collision points (and the rest).
* ``meta``: JSON of what ``nspmr show`` needs to rebuild the world and label
  the run: the world's kind, source, .scen file, row and seed, the planner's
  display name, the step, speed, sensor and robot radius.

:func:`nspmr.evaluation.bench.load_run` returns a :class:`~nspmr.sim.result.Result` and the
:class:`~nspmr.scenarios.spec.Scenario`, so that the plot and animation code
draw a stored run exactly as they draw a fresh one.
"""

from __future__ import annotations

import json
import math
import sqlite3
import zlib

import numpy as np

from nspmr.core.actions import Event
from nspmr.core.errors import ScenarioError
from nspmr.core.observation import SensorConfig
from nspmr.core.status import Status

ENCODING = "f8-shuffle-zlib"
#: at most this many points in one stored trajectory (the simulator's step cap, plus one)
MAX_POINTS = 5_000_001

SCHEMA = """
CREATE TABLE IF NOT EXISTS trajectories (
    run_id INTEGER PRIMARY KEY REFERENCES runs(id),
    encoding TEXT NOT NULL,         -- "f8-shuffle-zlib": float64, bytes regrouped, zlib
    points INTEGER NOT NULL,        -- number of (x, y) points
    xy BLOB NOT NULL,               -- every x, then every y: float64
    times BLOB NOT NULL,            -- (points,) float64 simulated seconds
    events TEXT NOT NULL,           -- JSON list of {kind, position, step, note}
    meta TEXT NOT NULL              -- JSON: world (kind, source, scen, row, seed), planner, ...
);
"""


def pack(values: np.ndarray) -> bytes:
    """float64 values, byte-shuffled and zlib-compressed (exact round trip)."""
    a = np.ascontiguousarray(values, dtype="<f8").ravel()
    shuffled = a.view(np.uint8).reshape(-1, 8).T.copy()
    return zlib.compress(shuffled.tobytes(), 9)


def _inflate(blob: bytes, size: int) -> bytes | None:
    """The zlib ``blob`` inflated, if it holds exactly ``size`` bytes; None otherwise.

    At most ``size + 1`` bytes are ever produced, so that a small blob that would inflate
    to gigabytes (a decompression bomb) is refused after ``size + 1`` of them.
    """
    if not isinstance(blob, (bytes, bytearray, memoryview)):
        return None
    d = zlib.decompressobj()
    try:
        out = d.decompress(bytes(blob), size + 1)
    except zlib.error:
        return None
    if len(out) != size or d.unconsumed_tail or not d.eof:
        return None
    return out


def fits(blob: bytes, count: int) -> bool:
    """Whether ``blob`` is a :func:`pack` of ``count`` values (checked within bounded memory)."""
    return type(count) is int and 0 <= count <= 2 * MAX_POINTS and \
        _inflate(blob, 8 * count) is not None


def unpack(blob: bytes, count: int) -> np.ndarray:
    """The inverse of :func:`pack`: ``count`` float64 values.

    Raises
    ------
    ValueError
        The blob is not ``count`` packed values (its size is checked while it inflates,
        never after).
    """
    if type(count) is not int or not 0 <= count <= 2 * MAX_POINTS:
        raise ValueError(f"a stored array of {count!r} values is not one nspmr writes")
    raw = _inflate(blob, 8 * count)
    if raw is None:
        raise ValueError(f"the stored array is not {count} packed values (damaged, or "
                         "larger than its row says)")
    a = np.frombuffer(raw, dtype=np.uint8)
    return a.reshape(8, count).T.copy().view("<f8").ravel()


def point(v) -> list[float] | None:
    """A stored [x, y] as two finite floats, or None."""
    if isinstance(v, (list, tuple)) and len(v) == 2 and all(
            type(c) in (int, float) and math.isfinite(c) for c in v):
        return [float(v[0]), float(v[1])]
    return None


def record(result, world: dict) -> dict:
    """The columns of one run's ``trajectories`` row (without ``run_id``)."""
    xy = np.asarray(result.trajectory, dtype=float).reshape(-1, 2)
    times = np.asarray(result.times if result.times is not None else np.arange(len(xy)),
                       dtype=float)
    meta = {"world": world, "planner": result.planner, "scenario": result.scenario,
            "step": result.step, "speed": result.speed, "sensor": result.sensor.to_dict(),
            "max_steps": result.max_steps, "start": list(result.start),
            "goal": list(result.goal)}
    return {"encoding": ENCODING, "points": len(xy), "xy": pack(xy.T), "times": pack(times),
            "events": json.dumps([e.to_dict() for e in result.events]),
            "meta": json.dumps(meta, sort_keys=True)}


def write(conn: sqlite3.Connection, run_id: int, rec: dict) -> None:
    cols = ["run_id", *rec]
    conn.execute(f"INSERT OR REPLACE INTO trajectories ({', '.join(cols)}) VALUES "
                 f"({', '.join('?' * len(cols))})", [run_id, *rec.values()])


def has_table(conn: sqlite3.Connection, name: str) -> bool:
    return conn.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?",
                        (name,)).fetchone() is not None


def stored_ids(conn: sqlite3.Connection) -> set[int]:
    if not has_table(conn, "trajectories"):
        return set()
    return {i for (i,) in conn.execute("SELECT run_id FROM trajectories")}


#: the largest run id SQLite can hold (an INTEGER PRIMARY KEY is a signed 64-bit integer)
MAX_RUN_ID = 2**63 - 1


def read(conn: sqlite3.Connection, run_id: int, db: str = "") -> dict:
    """One run: its ``runs`` columns, the planner, and the decoded trajectory.

    Raises
    ------
    ScenarioError
        No such run (``run_id`` outside SQLite's ids included), no stored trajectory, or a
        stored one that is not what nspmr writes (its size is checked before it inflates).
    """
    if type(run_id) is not int or not 1 <= run_id <= MAX_RUN_ID:
        raise ScenarioError(db, "RUN_ID", f"no run {run_id} (run ids are whole numbers "
                            f"from 1 to {MAX_RUN_ID})")
    conn.row_factory = sqlite3.Row
    try:
        row = conn.execute("SELECT r.*, c.planner AS planner_name, c.options AS options "
                           "FROM runs r JOIN planner_configs c ON c.id = r.config_id "
                           "WHERE r.id = ?", (run_id,)).fetchone()
        if row is None:
            (n,) = conn.execute("SELECT count(*) FROM runs").fetchone()
            raise ScenarioError(db, "RUN_ID", f"no run {run_id} (the database holds {n} runs"
                                + (", ids from 1" if n else "") + ")")
        tr = conn.execute("SELECT * FROM trajectories WHERE run_id = ?", (run_id,)).fetchone() \
            if has_table(conn, "trajectories") else None
    finally:
        conn.row_factory = None
    if tr is None:
        raise ScenarioError(db, "RUN_ID", f"run {run_id} has no stored trajectory (its sweep "
                            "ran with --no-trajectories, or with an nspmr that kept none)")
    if tr["encoding"] != ENCODING:
        raise ScenarioError(db, "RUN_ID", f"run {run_id}: unknown trajectory encoding "
                            f"{str(tr['encoding'])[:60]!r}")
    n = tr["points"]
    out = dict(row)
    try:
        out["xy"] = unpack(tr["xy"], 2 * n if type(n) is int else n).reshape(2, n).T
        out["times"] = unpack(tr["times"], n)
        out["events"] = json.loads(tr["events"])
        out["meta"] = json.loads(tr["meta"])
        if not isinstance(out["meta"], dict) or not isinstance(out["events"], list):
            raise ValueError("its metadata or events are not the JSON nspmr writes")
    except (ValueError, TypeError) as e:
        raise ScenarioError(db, "RUN_ID", f"run {run_id}: its stored trajectory is damaged "
                            f"({str(e)[:200]})") from None
    return out


def _number(v, name: str, none: bool = False, whole: bool = False):
    if v is None and none:
        return None
    kinds = (int,) if whole else (int, float)
    if type(v) not in kinds or not math.isfinite(v) or v < 0:
        raise ValueError(f"{name} is {str(v)[:40]!r}, not a finite "
                         f"{'whole ' if whole else ''}number >= 0")
    return v if whole else float(v)


def _event(e) -> Event:
    p = point(e.get("position")) if isinstance(e, dict) else None
    if p is None or not isinstance(e.get("kind"), str) or type(e.get("step")) is not int or \
            not isinstance(e.get("note", ""), str):
        raise ValueError("an event is not the JSON nspmr writes")
    return Event(e["kind"], (p[0], p[1]), e["step"], e.get("note", ""))


def to_result(rec: dict, db: str = ""):
    """A :class:`~nspmr.sim.result.Result` of a stored run (no believed trajectory).

    Raises
    ------
    ScenarioError
        A stored value is not one nspmr writes (each is checked).
    """
    from nspmr.sim.result import Result

    try:
        meta = rec["meta"]
        sensor = meta["sensor"]
        start, goal = point(meta.get("start")), point(meta.get("goal"))
        if start is None or goal is None or not isinstance(sensor, dict):
            raise ValueError("its start, goal or sensor is not the JSON nspmr writes")
        for key in ("scenario", "planner"):
            if not isinstance(meta.get(key), str):
                raise ValueError(f"its {key} is not text")
        xy = rec["xy"]
        if not np.isfinite(xy).all() or not np.isfinite(rec["times"]).all():
            raise ValueError("its path holds a number that is not finite")
        return Result(
            scenario=meta["scenario"], planner=meta["planner"], status=Status(rec["status"]),
            path_length=_number(rec["path_length"], "path_length"),
            travel_time_s=_number(rec["travel_time_s"], "travel_time_s", none=True),
            steps=_number(rec["steps"], "steps", whole=True),
            planning_time_s=_number(rec["planning_time_s"], "planning_time_s", none=True),
            trajectory=[(float(x), float(y)) for x, y in xy],
            sensor=SensorConfig(_number(sensor.get("rays"), "sensor rays", whole=True),
                                _number(sensor.get("range"), "sensor range")),
            start=(start[0], start[1]), goal=(goal[0], goal[1]),
            step=_number(meta.get("step"), "step"),
            speed=_number(meta.get("speed"), "speed"),
            max_steps=_number(meta.get("max_steps"), "max_steps", none=True, whole=True),
            message=rec["message"] if isinstance(rec["message"], str) else "",
            events=[_event(e) for e in rec["events"]],
            times=[float(t) for t in rec["times"]])
    except (KeyError, TypeError, ValueError) as e:
        raise ScenarioError(db, "RUN_ID", f"run {rec.get('id')}: a stored value is not one "
                            f"nspmr writes ({str(e)[:200]})") from None


__all__ = ["ENCODING", "SCHEMA", "pack", "unpack", "record", "write", "read", "to_result",
           "stored_ids", "fits", "point", "MAX_POINTS"]
