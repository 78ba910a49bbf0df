"""The runs of a bench database, read for ``nspmr report``.

:func:`load_groups` gathers the runs into groups (:class:`Group`: one planner
configuration on one map at one noise level), which the tables
(:mod:`.tables`) and the figures (:mod:`.figures`) draw from;
:func:`run_rows` gives one row per run for ``--csv``, the data frame
(:mod:`nspmr.evaluation.frames`) and the OMPL log
(:mod:`nspmr.evaluation.ompl_log`).  Every value read passes the store's
checks (:func:`nspmr.evaluation.bench.values.select`).
"""

from __future__ import annotations

import csv
import math
import sqlite3
from dataclasses import dataclass, field

import numpy as np

from nspmr.core import output
from nspmr.core.cells import csv_row
from nspmr.core.errors import DatabaseError
from nspmr.evaluation.bench.schema import open_db
from nspmr.evaluation.bench.values import select
from nspmr.planners.registry import format_label

CORRECT_UNREACHABLE = "unreachable (correct)"   # the verdict, on a world labelled unreachable
#: the path metrics of each run (nspmr.evaluation.metrics), NULL in older databases
QUALITY = ["travel_time_s", "clearance_min_m", "clearance_mean_m", "heading_change_per_m",
           "sharp_turns"]
CSV_COLUMNS = ["map", "row", "planner", "status", "path_length", "optimal_length", "steps",
               "planning_time_s", "experiment", "sensor_rays", "sensor_range", "seed", "noise",
               "radius", "run_id", "config", "reachable", *QUALITY]
# config: the configuration's label (NAME:KEY=VALUE, d=R for a swept range, r=R for a radius);
# reachable: the reference planner's label of the world (1, 0, or empty); then the path metrics


@dataclass
class Group:
    """The runs of one planner configuration on one map."""

    planner: str
    config: str
    map: str
    statuses: dict[str, int] = field(default_factory=dict)
    noise: str = ""
    ratios: list[float] = field(default_factory=list)        # successful runs only
    per_step: list[float] = field(default_factory=list)      # planning seconds per step
    #: each path metric's values over the reached runs that have it (QUALITY)
    quality: dict[str, list[float]] = field(default_factory=dict)

    @property
    def runs(self) -> int:
        return sum(self.statuses.values())

    @property
    def success(self) -> float:
        """Reached goals, plus correct ``unreachable`` verdicts on worlds the
        reference planner labelled unreachable."""
        good = self.statuses.get("reached", 0) + self.statuses.get(CORRECT_UNREACHABLE, 0)
        return good / self.runs if self.runs else math.nan

    def quantile(self, q: float) -> float:
        return float(np.quantile(self.ratios, q)) if self.ratios else math.nan

    @property
    def step_time(self) -> float:
        return float(np.median(self.per_step)) if self.per_step else math.nan

    def median(self, metric: str) -> float:
        """The median of a path metric over the reached runs (nan without any)."""
        values = self.quality.get(metric)
        return float(np.median(values)) if values else math.nan


def _experiments(conn: sqlite3.Connection, db: str, name: str | None) -> dict[int, str]:
    """The experiments selected: one by ``name``, or all."""
    exps = dict(select(conn, db, ["id", "name"], "FROM experiments ORDER BY id"))
    if name is None:
        return exps
    chosen = {i: n for i, n in exps.items() if n == name}
    if not chosen:
        raise DatabaseError(db, "--name", f"no experiment named {name!r} (experiments: "
                            f"{', '.join(exps.values()) or 'none'})")
    return chosen


def commands(db: str) -> dict[str, list[str]]:
    """{experiment: the commands that brought its tasks} for each experiment holding more
    than one set of tasks (``bench --extend``)."""
    conn = open_db(db)
    try:
        if "task_sets" not in {n for (n,) in conn.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table'")}:
            return {}
        rows = select(conn, db, ["e.name", "t.command"],
                      "FROM task_sets t JOIN experiments e ON e.id = t.experiment_id "
                      "ORDER BY e.id, t.id")
    finally:
        conn.close()
    out: dict[str, list[str]] = {}
    for name, command in rows:
        out.setdefault(name, []).append(command)
    return {name: cmds for name, cmds in out.items() if len(cmds) > 1}


def config_label(planner: str, options: str, sensor_range) -> str:
    """``NAME:KEY=VALUE...`` as ``--planners`` takes it, plus `` d=R`` for a swept range."""
    import json

    label = format_label(planner, json.loads(options or "{}"))
    if sensor_range is not None:
        label += f" d={sensor_range:g}"
    return label


def noise_label(noise: str) -> str:
    """A short label of a noise setting (without its seed)."""
    import json

    d = {k: v for k, v in json.loads(noise or "{}").items() if k != "seed" and v}
    return ",".join(f"{k}={v:g}" for k, v in sorted(d.items()))


def radius_column(conn: sqlite3.Connection) -> str:
    """``r.radius``, or NULL for a database written before runs had a radius."""
    have = {c[1] for c in conn.execute("PRAGMA table_info(runs)")}
    return "r.radius" if "radius" in have else "NULL AS radius"


def quality_columns(conn: sqlite3.Connection) -> list[str]:
    """The runs' :data:`QUALITY` columns, NULL where the database predates them."""
    have = {c[1] for c in conn.execute("PRAGMA table_info(runs)")}
    return [f"r.{c}" if c in have else f"NULL AS {c}" for c in QUALITY]


def radius_label(radius) -> str:
    """`` r=R`` for a robot with a swept radius, else nothing."""
    return f" r={radius:g}" if radius is not None else ""


def load_groups(db: str, name: str | None = None) -> list[Group]:
    """The runs of a bench database, grouped by planner configuration, map and noise.

    Parameters
    ----------
    db : str
        The database (read only).
    name : str, optional
        One experiment; default all of them, each label prefixed by its
        experiment when the database holds several.

    Returns
    -------
    list of Group
        One per (configuration, map, noise level): its statuses, the
        length ÷ optimum and the path metrics of its reached runs.

    Raises
    ------
    DatabaseError
        A file that is not a bench database, or an unknown experiment ``name``.
    """
    conn = open_db(db)
    try:
        exps = _experiments(conn, db, name)
        rows = select(conn, db, [
            "c.planner", "c.options", "c.sensor_range", "r.map", "r.status", "r.path_length",
            "r.optimal_length", "r.steps", "r.planning_time_s", "r.noise", "r.reachable",
            radius_column(conn), "r.experiment_id", *quality_columns(conn)],
            "FROM runs r JOIN planner_configs c ON c.id = r.config_id ORDER BY r.map, c.id")
    finally:
        conn.close()
    several = len({r[12] for r in rows if r[12] in exps}) > 1
    groups: dict[tuple[str, str, str], Group] = {}
    for (planner, options, d, mp, status, length, opt, steps, ptime, noise, reachable, rad, exp,
         *quality) in rows:
        if exp not in exps:
            continue
        if status == "unreachable" and reachable == 0:
            status = CORRECT_UNREACHABLE
        label = config_label(planner, options, d) + radius_label(rad)
        if several:
            label = f"{exps[exp]}/{label}"
        nl = noise_label(noise)
        g = groups.setdefault((label, mp, nl), Group(planner, label, mp, noise=nl))
        g.statuses[status] = g.statuses.get(status, 0) + 1
        if status == "reached" and opt:
            g.ratios.append(length / opt)
        if status == "reached":
            for metric, v in zip(QUALITY, quality):
                if v is not None:
                    g.quality.setdefault(metric, []).append(v)
        if steps and ptime is not None:
            g.per_step.append(ptime / steps)
    return list(groups.values())


ALL_MAPS = "(all maps)"


def pooled(groups: list[Group]) -> list[Group]:
    """One group per planner configuration (and noise level) over every map,
    each run counted once; empty when the runs cover a single map."""
    if len({g.map for g in groups}) < 2:
        return []
    out: dict[tuple[str, str], Group] = {}
    for g in groups:
        p = out.setdefault((g.config, g.noise), Group(g.planner, g.config, ALL_MAPS,
                                                      noise=g.noise))
        for status, n in g.statuses.items():
            p.statuses[status] = p.statuses.get(status, 0) + n
        p.ratios.extend(g.ratios)
        p.per_step.extend(g.per_step)
        for metric, values in g.quality.items():
            p.quality.setdefault(metric, []).extend(values)
    return list(out.values())


def run_rows(db: str, name: str | None = None) -> list[tuple]:
    """One row per stored run, with the columns :data:`CSV_COLUMNS` (what ``--csv`` writes).

    Parameters
    ----------
    db : str
        A database written by ``nspmr bench``.
    name : str, optional
        Only this experiment's runs (default: every experiment's).

    Returns
    -------
    list of tuple
        In the order experiment, map, row, planner configuration, run id.

    Raises
    ------
    DatabaseError
        When ``db`` is not a bench database, has no experiment ``name``, or holds a value
        nspmr does not write (every value is checked).
    """
    conn = open_db(db)
    try:
        exps = _experiments(conn, db, name)
        got = select(conn, db, [
            "r.map", "r.row", "c.planner", "r.status", "r.path_length", "r.optimal_length",
            "r.steps", "r.planning_time_s", "r.experiment_id", "r.sensor_rays",
            "r.sensor_range AS srange", "r.seed", "r.noise", radius_column(conn), "r.id",
            "c.options", "c.sensor_range", "r.reachable", *quality_columns(conn)],
            "FROM runs r JOIN planner_configs c ON c.id = r.config_id "
            "ORDER BY r.experiment_id, r.map, r.row, c.id, r.id")
    finally:
        conn.close()
    rows = []
    for r in got:
        if r[8] not in exps:
            continue
        config = config_label(r[2], r[15], r[16]) + radius_label(r[13])
        rows.append((*r[:8], exps[r[8]], *r[9:15], config, r[17], *r[18:]))
    return rows


def experiments(db: str, name: str | None = None) -> list[dict]:
    """The experiments of ``db`` (or the one named): name, created_at, host, command, version."""
    conn = open_db(db)
    try:
        ids = _experiments(conn, db, name)
        got = select(conn, db, ["id", "name", "created_at", "host", "command",
                                "nspmr_version"], "FROM experiments ORDER BY id")
    finally:
        conn.close()
    return [{"id": i, "name": n, "created_at": c, "host": h, "command": cmd, "nspmr_version": v}
            for i, n, c, h, cmd, v in got if i in ids]


def write_csv(db: str, path: str, name: str | None = None) -> int:
    """One row per run of experiment ``name`` (or all) in ``path``; return the row count.

    Text cells pass OWASP's rule against formula injection
    (:func:`nspmr.core.cells.csv_cell`), and the file is written whole or
    not at all (:func:`nspmr.core.output.replacing`).
    """
    rows = run_rows(db, name)
    with output.replacing(path, "--csv") as tmp, \
            open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        w.writerows(csv_row(r) for r in rows)
    return len(rows)
