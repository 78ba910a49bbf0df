"""``nspmr bench``: benchmark sweeps stored in SQLite, resumable, on processes or Dask.

The database follows OMPL's benchmark database in spirit: an ``experiments``
table, a ``planner_configs`` table, and a ``runs`` table with one row per run.

* Every task has a key (world, row, planner config, sensor setting, seed);
  ``runs.task_key`` is UNIQUE and rows are written with INSERT OR IGNORE, so
  two runs of the same key never both land.
* Each result is written by the coordinating process as soon as it arrives,
  in its own transaction; a sweep that is killed and started again skips the
  keys already stored and loses nothing but the runs in flight.
* Tasks run in local worker processes (``workers``) or on a Dask distributed
  cluster (``dask``: an address, or ``"local"`` for a LocalCluster on this
  machine).  A task is a plain picklable record; workers need nspmr installed
  and the map files at the same paths.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import socket
import sqlite3
import sys
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Iterable, Sequence

import numpy as np

from nspmr._version import __version__
from nspmr.api import load_scenario, simulate
from nspmr.core.errors import ScenarioError
from nspmr.scenarios.generate import SUITES
from nspmr.world.maps import load_movingai_map, load_movingai_scen
from nspmr.sim.noise import parse_noise
from nspmr.evaluation.optimum import shortest_path
from nspmr.evaluation import trajectories as _traj

SCHEMA = """
CREATE TABLE IF NOT EXISTS experiments (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    created_at TEXT NOT NULL,
    updated_at TEXT NOT NULL,
    nspmr_version TEXT NOT NULL,
    python TEXT NOT NULL,
    host TEXT NOT NULL,
    command TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS planner_configs (
    id INTEGER PRIMARY KEY,
    key TEXT NOT NULL UNIQUE,       -- JSON [planner, options, sensor_range]
    planner TEXT NOT NULL,
    options TEXT NOT NULL,          -- JSON, sorted keys
    sensor_range REAL               -- requested range; NULL: the world's default
);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    config_id INTEGER NOT NULL REFERENCES planner_configs(id),
    task_key TEXT NOT NULL UNIQUE,
    map TEXT NOT NULL,              -- the map file's name, or the scenario / suite world name
    row INTEGER NOT NULL,           -- 0-based row of the .scen file (or index in a suite)
    source TEXT NOT NULL,           -- where the world came from (path, built-in, suite)
    seed INTEGER NOT NULL,
    reachable INTEGER,              -- the reference planner's label (1, 0, or NULL)
    status TEXT NOT NULL,
    path_length REAL,
    optimal_length REAL,
    steps INTEGER,
    planning_time_s REAL,
    travel_time_s REAL,
    sensor_rays INTEGER,
    sensor_range REAL,
    step REAL,
    noise TEXT NOT NULL,            -- JSON of the noise settings, "{}" for none
    wall_time_s REAL,
    message TEXT,
    finished_at TEXT NOT NULL,
    radius REAL                     -- the robot's radius (m); NULL: the world's own
);
CREATE INDEX IF NOT EXISTS runs_by_config ON runs (config_id, map);
""" + _traj.SCHEMA

#: columns added to ``runs`` after it was first released: (name, SQL type)
ADDED_RUN_COLUMNS = (("radius", "REAL"),)


@dataclass(frozen=True)
class Task:
    """One run to make: a world, a planner configuration, a seed."""

    kind: str                      # "movingai", "scenario" or "suite"
    source: str                    # map path, scenario name/path, or suite kind
    world_id: str                  # content-derived identity of the world (for the key)
    map: str                       # name stored in runs.map
    row: int
    planner: str
    options: str                   # JSON with sorted keys
    sensor_range: float | None
    seed: int = 0
    scen: str | None = None
    optimal: float | None = None   # known optimum (the .scen column), else computed
    max_steps: int | None = None
    noise: str = "{}"              # JSON of nspmr.noise.Noise fields, "{}" for none
    radius: float | None = None    # the robot's radius (m); None: the world's own
    trajectories: bool = True      # store the run's trajectory and events (not in the key)

    @property
    def key(self) -> str:
        parts = [self.world_id, self.row, self.planner, self.options, self.sensor_range,
                 self.seed, self.max_steps]
        if self.noise != "{}":
            parts.append(self.noise)
        if self.radius is not None:
            parts.append({"radius": self.radius})
        return json.dumps(parts)

    @property
    def world(self) -> dict:
        """How to rebuild this task's world (stored with its trajectory, for ``nspmr show``)."""
        return {"kind": self.kind, "source": self.source, "scen": self.scen, "row": self.row,
                "seed": self.seed, "radius": self.radius}


def _digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha1(f.read()).hexdigest()[:12]


@lru_cache(maxsize=64)
def _scenario(kind: str, source: str, scen: str | None, row: int, seed: int):
    if kind == "movingai":
        return load_scenario(source, scen=scen, row=row)
    if kind == "suite":
        return SUITES[source](seed * 100_003 + row)
    return load_scenario(source)


def scenario_of(world: dict, db: str = ""):
    """The scenario of a stored run's ``world`` record (see :attr:`Task.world`)."""
    try:
        scen = _scenario(world["kind"], world["source"], world["scen"], world["row"],
                         world["seed"])
    except ScenarioError as e:
        raise ScenarioError(db, "RUN_ID", f"cannot rebuild the run's world: {e}") from None
    return scen.with_overrides(radius=world.get("radius"))


def run_task(task: Task) -> dict:
    """Run one task (in a worker) and return the row to store."""
    t0 = time.perf_counter()
    scen = _scenario(task.kind, task.source, task.scen, task.row, task.seed)
    optimal = task.optimal
    if task.radius is not None:
        scen = scen.with_overrides(radius=task.radius)
        if scen.robot.radius > 0:
            optimal = None       # the .scen's optimum is a point robot's
    if optimal is None:
        optimal = shortest_path(scen).length
    noise = None
    if task.noise != "{}":
        noise = parse_noise(json.loads(task.noise), "bench")
    r = simulate(scen, task.planner, sensor_range=task.sensor_range, max_steps=task.max_steps,
                 noise=noise, **json.loads(task.options))
    return {
        "task_key": task.key, "map": task.map, "row": task.row, "source": task.source,
        "seed": task.seed, "reachable": None if optimal is None else int(math.isfinite(optimal)),
        "status": r.status.value, "path_length": r.path_length,
        "optimal_length": optimal if math.isfinite(optimal) else None, "steps": r.steps,
        "planning_time_s": r.planning_time_s, "travel_time_s": r.travel_time_s,
        "sensor_rays": r.sensor.rays, "sensor_range": r.sensor.range, "step": r.step,
        "noise": task.noise,
        "wall_time_s": time.perf_counter() - t0, "message": r.message,
        "radius": task.radius if task.radius is not None else (scen.robot.radius or None),
        **({"_trajectory": _traj.record(r, task.world)} if task.trajectories else {}),
    }


def spread(n_rows: int, limit: int | None) -> list[int]:
    """``limit`` row indices spread evenly over ``n_rows`` (every k-th row), or all."""
    if limit is None or limit >= n_rows:
        return list(range(n_rows))
    return sorted({int(round(v)) for v in np.linspace(0, n_rows - 1, limit)})


def movingai_tasks(map_path: str, scen_path: str, limit: int | None) -> list[tuple]:
    """(kind, source, world_id, map name, row, scen, optimal) for the chosen rows."""
    grid = load_movingai_map(map_path)
    rows = load_movingai_scen(scen_path, grid)
    ident = f"{os.path.basename(map_path)}@{_digest(map_path)}/{_digest(scen_path)}"
    return [("movingai", os.path.abspath(map_path), ident, os.path.basename(map_path), r.row,
             os.path.abspath(scen_path), rows[r.row].optimal_length)
            for r in (rows[i] for i in spread(len(rows), limit))]


def scenario_tasks(name_or_path: str) -> list[tuple]:
    scen = load_scenario(name_or_path)   # validates now, in the coordinating process
    ident = name_or_path if not os.path.exists(name_or_path) else \
        f"{os.path.basename(name_or_path)}@{_digest(name_or_path)}"
    source = name_or_path if not os.path.exists(name_or_path) else os.path.abspath(name_or_path)
    return [("scenario", source, ident, scen.name, 0, None, None)]


def suite_tasks(spec: str) -> list[tuple]:
    """``KIND:COUNT[:SEED]``, e.g. ``indoor:20:1``."""
    parts = spec.split(":")
    if len(parts) not in (2, 3) or parts[0] not in SUITES:
        raise ScenarioError(spec, "--suite", f"expected KIND:COUNT[:SEED] with KIND one of "
                            f"{', '.join(SUITES)}")
    try:
        count = int(parts[1])
        seed = int(parts[2]) if len(parts) == 3 else 0
    except ValueError:
        raise ScenarioError(spec, "--suite", "COUNT and SEED must be whole numbers") from None
    if count < 1:
        raise ScenarioError(spec, "--suite", "COUNT must be at least 1")
    return [("suite", parts[0], f"suite:{parts[0]}:{seed}", f"{parts[0]}-s{seed}", k, None, None,
             seed) for k in range(count)]


def make_tasks(worlds: Iterable[tuple], configs: Sequence[tuple[str, dict]],
               sensor_ranges: Sequence[float | None] = (None,), max_steps: int | None = None,
               noises: Sequence[dict | None] = (None,), seeds: int = 1,
               radii: Sequence[float | None] = (None,),
               trajectories: bool = True) -> list[Task]:
    """Every world x planner configuration x sensor range x noise level (x seed) x radius.

    ``configs`` are (planner name, options) pairs, so that one planner may
    appear with several settings.  With noise, each run is repeated with
    ``seeds`` seeds: the noise's own seed plus 0, 1, ...  ``radii`` are robot
    radii (None: each world's own); ``trajectories`` stores each run's path.
    """
    tasks = []
    for w in worlds:
        kind, source, ident, name, row, scen, optimal = w[:7]
        world_seed = w[7] if len(w) > 7 else 0
        for planner, opts in configs:
            opts_json = json.dumps(opts, sort_keys=True)
            for d in sensor_ranges:
                for n in noises:
                    for k in range(seeds if n else 1):
                        noise = "{}" if not n else json.dumps(
                            {**n, "seed": int(n.get("seed", 0)) + k}, sort_keys=True)
                        for rad in radii:
                            tasks.append(Task(kind, source, ident, name, row, planner,
                                              opts_json, d, world_seed, scen, optimal,
                                              max_steps, noise, rad, trajectories))
    return tasks


class Store:
    """The SQLite database; each result is one transaction."""

    def __init__(self, path: str) -> None:
        parent = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(parent):
            raise ScenarioError(path, "--db", f"directory {parent} does not exist")
        if os.path.isdir(path):
            raise ScenarioError(path, "--db", "is a directory")
        if (os.path.exists(path) and not os.access(path, os.W_OK)) or \
                not os.access(parent, os.W_OK):
            raise ScenarioError(path, "--db", "cannot be written")
        try:
            self.conn = sqlite3.connect(path, timeout=60)
            self.conn.execute("PRAGMA journal_mode=WAL")
            self.conn.executescript(SCHEMA)
            have = {c[1] for c in self.conn.execute("PRAGMA table_info(runs)")}
            for col, kind in ADDED_RUN_COLUMNS:
                if col not in have:
                    with self.conn:
                        self.conn.execute(f"ALTER TABLE runs ADD COLUMN {col} {kind}")
        except sqlite3.DatabaseError as e:
            raise ScenarioError(path, "--db", f"not a usable SQLite database: {e}") from None
        self.path = path

    def experiment(self, name: str, command: str) -> int:
        now = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        with self.conn:
            self.conn.execute(
                "INSERT OR IGNORE INTO experiments (name, created_at, updated_at, nspmr_version, "
                "python, host, command) VALUES (?, ?, ?, ?, ?, ?, ?)",
                (name, now, now, __version__, platform.python_version(), socket.gethostname(),
                 command))
            self.conn.execute("UPDATE experiments SET updated_at = ?, command = ? WHERE name = ?",
                              (now, command, name))
        return self.conn.execute("SELECT id FROM experiments WHERE name = ?", (name,)).fetchone()[0]

    def config(self, planner: str, options: str, sensor_range: float | None) -> int:
        key = json.dumps([planner, options, sensor_range])
        with self.conn:
            self.conn.execute("INSERT OR IGNORE INTO planner_configs (key, planner, options, "
                              "sensor_range) VALUES (?, ?, ?, ?)",
                              (key, planner, options, sensor_range))
        return self.conn.execute("SELECT id FROM planner_configs WHERE key = ?",
                                 (key,)).fetchone()[0]

    def done(self) -> set[str]:
        return {k for (k,) in self.conn.execute("SELECT task_key FROM runs")}

    def write(self, experiment_id: int, config_id: int, row: dict) -> bool:
        row = dict(row)
        trajectory = row.pop("_trajectory", None)
        cols = ["experiment_id", "config_id", *row.keys(), "finished_at"]
        vals = [experiment_id, config_id, *row.values(), time.strftime("%Y-%m-%dT%H:%M:%S%z")]
        with self.conn:
            cur = self.conn.execute(
                f"INSERT OR IGNORE INTO runs ({', '.join(cols)}) "
                f"VALUES ({', '.join('?' * len(cols))})", vals)
            if cur.rowcount == 1 and trajectory is not None:
                _traj.write(self.conn, cur.lastrowid, trajectory)
        return cur.rowcount == 1


def _local_results(tasks: list[Task], workers: int):
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(run_task, t): t for t in tasks}
        try:
            for f in as_completed(futures):
                yield futures[f], f.result()
        except BaseException:
            for f in futures:
                f.cancel()
            raise


def _dask_results(tasks: list[Task], address: str, workers: int):
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ScenarioError(address, "--dask", "needs dask[distributed]: "
                            "pip install 'nspmr[dask]'") from None
    cluster = None
    if address == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout="20s")
        except (OSError, TimeoutError, ValueError) as e:
            raise ScenarioError(address, "--dask", f"cannot reach the scheduler: {e}") from None
    try:
        futures = client.map(run_task, tasks, pure=False)
        index = {f.key: t for f, t in zip(futures, tasks)}
        for f in as_completed(futures):
            yield index[f.key], f.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def bench(db: str, tasks: list[Task], name: str = "bench", workers: int | None = None,
          dask: str | None = None, command: str = "", progress: bool = True,
          on_result: Callable[[Task, dict], None] | None = None) -> dict:
    """Run the tasks not stored yet; return counts ``{"total", "skipped", "ran"}``."""
    store = Store(db)
    exp = store.experiment(name, command or " ".join(sys.argv))
    configs = {}
    for t in tasks:
        ck = (t.planner, t.options, t.sensor_range)
        if ck not in configs:
            configs[ck] = store.config(*ck)
    done = store.done()
    seen, pending = set(), []
    for t in tasks:
        if t.key not in done and t.key not in seen:
            seen.add(t.key)
            pending.append(t)
    workers = workers or os.cpu_count() or 1
    bar = None
    if progress and pending:
        from tqdm import tqdm
        tty = sys.stderr.isatty()
        bar = tqdm(total=len(pending), unit="run", desc="bench", file=sys.stderr,
                   dynamic_ncols=True, mininterval=0.1 if tty else 30.0)
    results = _dask_results(pending, dask, workers) if dask else \
        _local_results(pending, workers)
    ran = 0
    try:
        for task, row in results:
            store.write(exp, configs[(task.planner, task.options, task.sensor_range)], row)
            ran += 1
            if bar:
                bar.update(1)
            if on_result:
                on_result(task, row)
    finally:
        if bar:
            bar.close()
        store.conn.close()
    return {"total": len(tasks), "skipped": len(tasks) - len(pending), "ran": ran}


def task_summary(tasks: list[Task]) -> str:
    worlds = len({(t.world_id, t.row) for t in tasks})
    configs = len({(t.planner, t.options) for t in tasks})
    noises = len({t.noise for t in tasks})
    radii = len({t.radius for t in tasks})
    return (f"{len(tasks)} runs: {worlds} worlds x {configs} planner configs x "
            f"{len({t.sensor_range for t in tasks})} sensor settings x {noises} noise settings"
            + (f" x {radii} robot radii" if radii > 1 or None not in {t.radius for t in tasks}
               else ""))


__all__ = ["Task", "Store", "bench", "make_tasks", "movingai_tasks", "scenario_tasks",
           "suite_tasks", "run_task", "scenario_of", "spread"]
