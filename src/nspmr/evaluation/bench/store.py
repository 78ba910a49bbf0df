"""The writer's side of the bench database: experiments, configurations, claims and runs.

* **Experiments are separate.**  A run's key is its task key *within its
  experiment*: ``runs`` is UNIQUE on (experiment, task key) and rows are written
  with INSERT OR IGNORE, so two runs of one key never both land in one experiment.
  An experiment keeps the command that created it; each resume is a row of
  ``resumes``, each set of tasks (the first, and each ``--extend``) a row of
  ``task_sets``.
* **Resume and two writers.**  Each result is written by the coordinating
  process as soon as it arrives, in its own transaction.  Before a task is handed
  to a worker it is *claimed* (``claims``: claimed_by = host:pid:start,
  claimed_at), so two sweeps on one database share the work; a claim of a process
  that no longer runs (on this host) is taken over.

Every SQLite failure leaves as a one-line :class:`DatabaseError` naming its kind
(:func:`~nspmr.evaluation.bench.schema.failure`).
"""

from __future__ import annotations

import functools
import json
import os
import platform
import socket
import sqlite3
import time
from collections.abc import Iterable, Sequence

from nspmr._version import __version__
from nspmr.core.errors import DatabaseError
from nspmr.evaluation import trajectories as _traj
from nspmr.planners.registry import PlannerConfig

from . import schema
from .records import TIMEOUT, version_of
from .schema import transaction


def _no_id(db: str) -> int:
    """After an INSERT that wrote its row ``lastrowid`` is that row's id (never 0: ids
    start at 1); it is None only when no row was written, which would be a bug here."""
    raise DatabaseError(db, None, "an INSERT wrote no row (no row id)")


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def _started(pid: int) -> str:
    """When process ``pid`` started (clock ticks since boot, from /proc on Linux), or ""."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return ""


def _me() -> str:
    """host:pid:start of this process (the start time tells a reused pid apart)."""
    pid = os.getpid()
    return f"{socket.gethostname()}:{pid}:{_started(pid)}"


def _alive(claimed_by: str) -> bool:
    """Whether the process of a claim still runs (one on another host counts as alive)."""
    host, pid, started = (str(claimed_by).split(":") + ["", ""])[:3]
    if host != socket.gethostname():
        return True
    try:
        os.kill(int(pid), 0)
    except (ProcessLookupError, ValueError, OverflowError):
        return False
    except PermissionError:
        pass
    return not started or started == _started(int(pid))


def _sql(doing: str):
    """Method decorator: an SQLite failure becomes one :class:`DatabaseError` line."""
    def wrap(method):
        @functools.wraps(method)
        def inner(self, *args, **kwargs):
            try:
                return method(self, *args, **kwargs)
            except sqlite3.Error as e:
                raise schema.failure(self.path, e, None, doing) from None
        return inner
    return wrap


def _check_path(path: str, flag: str) -> None:
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise DatabaseError(path, flag, f"directory {parent} does not exist")
    if os.path.isdir(path):
        raise DatabaseError(path, flag, "is a directory")
    if os.path.exists(path) and not os.path.isfile(path):
        raise DatabaseError(path, flag, "is not a regular file")
    try:
        read_only = bool(os.statvfs(parent).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):
        read_only = False
    if read_only:
        raise DatabaseError(path, flag, "is on a read-only filesystem")
    if (os.path.exists(path) and not os.access(path, os.W_OK)) or \
            not os.access(parent, os.W_OK):
        raise DatabaseError(path, flag, "cannot be written (permission denied)")


class Store:
    """The SQLite database, opened for writing; each result is one transaction.

    Opening checks the schema: an older database is migrated, a newer one or a
    foreign SQLite file raises :class:`DatabaseError` naming the file.
    """

    def __init__(self, path: str, flag: str = "--db") -> None:
        _check_path(path, flag)
        self.path = path
        self.conn = schema.connect(path, flag)
        try:
            self.conn.execute("PRAGMA journal_mode=WAL")
            with transaction(self.conn) as c:
                schema.migrate(c, schema.schema_version(c, path))
        except sqlite3.Error as e:
            self.conn.close()
            raise schema.failure(path, e, flag) from None
        except BaseException:
            self.conn.close()
            raise

    # -- experiments ----------------------------------------------------------------------
    @_sql("recording the experiment")
    def experiment(self, name: str, command: str) -> int:
        """The experiment's id; a new one keeps ``command``, a resume is recorded apart."""
        now = _now()
        with transaction(self.conn) as c:
            got = c.execute("SELECT id FROM experiments WHERE name = ?", (name,)).fetchone()
            if got is None:
                return c.execute(
                    "INSERT INTO experiments (name, created_at, updated_at, nspmr_version, "
                    "python, host, command) VALUES (?, ?, ?, ?, ?, ?, ?)",
                    (name, now, now, __version__, platform.python_version(),
                     socket.gethostname(), command)).lastrowid or _no_id(self.path)
            exp = got[0]
            c.execute("UPDATE experiments SET updated_at = ? WHERE id = ?", (now, exp))
            c.execute("INSERT INTO resumes (experiment_id, started_at, nspmr_version, host, "
                      "pid, command) VALUES (?, ?, ?, ?, ?, ?)",
                      (exp, now, __version__, socket.gethostname(), os.getpid(), command))
        return exp

    @_sql("reading the experiment")
    def find_experiment(self, name: str) -> int | None:
        got = self.conn.execute("SELECT id FROM experiments WHERE name = ?", (name,)).fetchone()
        return None if got is None else got[0]

    @_sql("reading the experiment's task sets")
    def task_sets(self, experiment_id: int) -> list[tuple[str, int, str]]:
        """(digest, tasks, command) of each task set recorded in the experiment."""
        return [(str(d), n, str(cmd)) for d, n, cmd in self.conn.execute(
            "SELECT digest, tasks, command FROM task_sets WHERE experiment_id = ? ORDER BY id",
            (experiment_id,))]

    @_sql("recording the task set")
    def add_task_set(self, experiment_id: int, digest: str, tasks: int, command: str) -> None:
        with transaction(self.conn) as c:
            c.execute("INSERT OR IGNORE INTO task_sets (experiment_id, digest, tasks, command, "
                      "created_at) VALUES (?, ?, ?, ?, ?)",
                      (experiment_id, digest, tasks, command, _now()))

    @_sql("reading the experiment")
    def experiment_command(self, experiment_id: int) -> str:
        got = self.conn.execute("SELECT command FROM experiments WHERE id = ?",
                                (experiment_id,)).fetchone()
        return str(got[0]) if got else ""

    @_sql("storing a planner configuration")
    def config(self, config: PlannerConfig, sensor_range: float | None) -> int:
        options = config.options_json()
        version = version_of(config)
        key = json.dumps([config.name, options, sensor_range, version])
        c = self.conn
        c.execute("INSERT OR IGNORE INTO planner_configs (key, planner, options, sensor_range, "
                  "version) VALUES (?, ?, ?, ?, ?)",
                  (key, config.name, options, sensor_range, version))
        return c.execute("SELECT id FROM planner_configs WHERE key = ?", (key,)).fetchone()[0]

    @_sql("reading the stored runs' versions")
    def stored_versions(self, experiment_id: int, config: PlannerConfig,
                        sensor_range: float | None) -> list[tuple[str, str, str | None, int]]:
        """(planner version, nspmr version, planner digest, count) of the stored runs of one
        configuration in the experiment."""
        return self.conn.execute(
            "SELECT c.version, r.nspmr_version, r.planner_digest, count(*) FROM runs r JOIN "
            "planner_configs c ON c.id = r.config_id WHERE r.experiment_id = ? AND "
            "c.planner = ? AND c.options = ? AND c.sensor_range IS ? "
            "GROUP BY c.version, r.nspmr_version, r.planner_digest",
            (experiment_id, config.name, config.options_json(), sensor_range)).fetchall()

    @_sql("deleting changed runs")
    def forget(self, experiment_id: int, config: PlannerConfig, sensor_range: float | None,
               keep_digest: str) -> int:
        """Delete the stored runs of one configuration not made by this nspmr and planner
        (``--rerun-changed``); returns how many."""
        sel = ("SELECT r.id FROM runs r JOIN planner_configs c ON c.id = r.config_id WHERE "
               "r.experiment_id = ? AND c.planner = ? AND c.options = ? AND "
               "c.sensor_range IS ? AND (c.version != ? OR r.nspmr_version IS NOT ? OR "
               "(r.planner_digest IS NOT NULL AND r.planner_digest != ?))")
        args = (experiment_id, config.name, config.options_json(), sensor_range,
                version_of(config), __version__, keep_digest)
        with transaction(self.conn) as c:
            ids = [i for (i,) in c.execute(sel, args)]
            c.executemany("DELETE FROM trajectories WHERE run_id = ?", [(i,) for i in ids])
            c.executemany("DELETE FROM runs WHERE id = ?", [(i,) for i in ids])
        return len(ids)

    # -- runs and claims --------------------------------------------------------------------
    @_sql("reading the stored runs")
    def done(self, experiment_id: int, keep_timeouts: bool = False) -> set[str]:
        """The task keys stored in the experiment (timeouts only with ``keep_timeouts``)."""
        q = "SELECT task_key FROM runs WHERE experiment_id = ?"
        if not keep_timeouts:
            q += f" AND status != '{TIMEOUT}'"
        return {str(k) for (k,) in self.conn.execute(q, (experiment_id,))}

    @_sql("claiming tasks")
    def claim(self, experiment_id: int, keys: Sequence[str], keep_timeouts: bool = False,
              me: str | None = None) -> tuple[list[str], int, int]:
        """Claim the keys not stored and not claimed by a live process, in one transaction.

        Returns (claimed keys, keys stored meanwhile, keys held by another live process).
        """
        me = me or _me()
        now = _now()
        mine, stored, held = [], 0, 0
        with transaction(self.conn) as c:
            for key in keys:
                got = c.execute("SELECT status FROM runs WHERE experiment_id = ? AND "
                                "task_key = ?", (experiment_id, key)).fetchone()
                if got is not None and (got[0] != TIMEOUT or keep_timeouts):
                    stored += 1
                    continue
                claim = c.execute("SELECT claimed_by FROM claims WHERE experiment_id = ? AND "
                                  "task_key = ?", (experiment_id, key)).fetchone()
                if claim is not None and claim[0] != me and _alive(claim[0]):
                    held += 1
                    continue
                c.execute("INSERT OR REPLACE INTO claims VALUES (?, ?, ?, ?)",
                          (experiment_id, key, me, now))
                mine.append(key)
        return mine, stored, held

    @_sql("releasing claims")
    def release(self, experiment_id: int, keys: Iterable[str], me: str | None = None) -> None:
        me = me or _me()
        with_keys = [(experiment_id, k, me) for k in keys]
        if with_keys:
            with transaction(self.conn) as c:
                c.executemany("DELETE FROM claims WHERE experiment_id = ? AND task_key = ? "
                              "AND claimed_by = ?", with_keys)

    @_sql("storing a run")
    def write(self, experiment_id: int, config_id: int, row: dict) -> bool:
        """Store a run (replacing a stored timeout of its key) and drop its claim; its
        trajectory (the row's ``_trajectory``) goes to the ``trajectories`` table."""
        row = dict(row)
        trajectory = row.pop("_trajectory", None)
        cols = ["experiment_id", "config_id", *row.keys(), "finished_at"]
        vals = [experiment_id, config_id, *row.values(), _now()]
        with transaction(self.conn) as c:
            c.execute("DELETE FROM trajectories WHERE run_id IN (SELECT id FROM runs WHERE "
                      "experiment_id = ? AND task_key = ? AND status = ?)",
                      (experiment_id, row["task_key"], TIMEOUT))
            c.execute("DELETE FROM runs WHERE experiment_id = ? AND task_key = ? AND status = ?",
                      (experiment_id, row["task_key"], TIMEOUT))
            cur = c.execute(f"INSERT OR IGNORE INTO runs ({', '.join(cols)}) "
                            f"VALUES ({', '.join('?' * len(cols))})", vals)
            if cur.rowcount == 1 and trajectory is not None:
                _traj.write(c, cur.lastrowid or _no_id(self.path), trajectory)
            c.execute("DELETE FROM claims WHERE experiment_id = ? AND task_key = ?",
                      (experiment_id, row["task_key"]))
        return cur.rowcount == 1

    def close(self) -> None:
        self.conn.close()


def load_run(db: str, run_id: int):
    """(Result, Scenario) of a stored run; the world is rebuilt from its source.

    Raises
    ------
    DatabaseError, ScenarioError
        The database cannot be read, the run is not there, or a stored value is not one
        nspmr writes.
    """
    from .records import scenario_of

    conn = schema.open_db(db)
    try:
        rec = _traj.read(conn, run_id, db)
    except sqlite3.Error as e:
        raise schema.failure(db, e, None, "reading the run") from None
    finally:
        conn.close()
    return _traj.to_result(rec, db), scenario_of(rec["meta"].get("world"), db)
