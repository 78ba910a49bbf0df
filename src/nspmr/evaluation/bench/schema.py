"""The bench database's layout, its migrations, and opening it.

``meta.schema_version`` is :data:`SCHEMA_VERSION`.  A 0.1 database (no ``meta``
table, version 1) and versions 2 and 3 are migrated in place by the writer; a
newer layout or a foreign SQLite file is refused with :class:`DatabaseError`.

A database is always opened as a file, by its path, never through an SQLite URI
built from the path (a ``?``, ``#`` or ``%`` in a file name would change what is
opened).  Readers (``report``, ``show``, the HTML page) open an existing regular file
and set ``query_only``; a failure is named by its kind (locked, read-only, corrupt),
in one line (:func:`failure`).
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager

from nspmr._version import __version__
from nspmr.core.errors import DatabaseError
from nspmr.evaluation import metrics as _metrics
from nspmr.evaluation import trajectories as _traj

#: the layout this code writes (0.1 databases had none: version 1; 2 had no trajectories
#: and no runs.radius; 3 no runs.octile_length and optimum_note, and its grid rows'
#: optimal_length was the octile length; 4 no path metrics; 5 no runs.planner_digest and
#: no task_sets)
SCHEMA_VERSION = 6
#: seconds a writer waits for another process's lock before it gives up
LOCK_WAIT_S = 60.0

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS experiments (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    created_at TEXT NOT NULL,
    updated_at TEXT NOT NULL,
    nspmr_version TEXT NOT NULL,    -- at creation
    python TEXT NOT NULL,
    host TEXT NOT NULL,
    command TEXT NOT NULL           -- the command that created it (never overwritten)
);
CREATE TABLE IF NOT EXISTS resumes (
    id INTEGER PRIMARY KEY,
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    started_at TEXT NOT NULL,
    nspmr_version TEXT NOT NULL,
    host TEXT NOT NULL,
    pid INTEGER NOT NULL,
    command TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS task_sets (
    id INTEGER PRIMARY KEY,
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    digest TEXT NOT NULL,           -- sha256 of the sorted task keys of one command
    tasks INTEGER NOT NULL,         -- how many task keys
    command TEXT NOT NULL,          -- the command that brought them (the first, or --extend)
    created_at TEXT NOT NULL,
    UNIQUE (experiment_id, digest)
);
CREATE TABLE IF NOT EXISTS planner_configs (
    id INTEGER PRIMARY KEY,
    key TEXT NOT NULL UNIQUE,       -- JSON [planner, options, sensor_range, version]
    planner TEXT NOT NULL,
    options TEXT NOT NULL,          -- JSON, sorted keys
    sensor_range REAL,              -- requested range; NULL: the world's default
    version TEXT NOT NULL           -- the planner's version (nspmr's for a built-in)
);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    config_id INTEGER NOT NULL REFERENCES planner_configs(id),
    task_key TEXT NOT NULL,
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
    nspmr_version TEXT,             -- of the process that ran it
    planner_version TEXT,
    radius REAL,                    -- the robot's radius (m); NULL: the world's own
    octile_length REAL,             -- MovingAI's 8-connected length (a .scen row's), else NULL
    optimum_note TEXT,              -- why the optimum was not computed (then NULL), or
                                    -- which an older schema stored
    clearance_min_m REAL,           -- path metrics (nspmr.evaluation.metrics); NULL: none
    clearance_mean_m REAL,
    heading_change_per_m REAL,
    sharp_turns INTEGER,
    planner_digest TEXT,            -- sha256 (16 hex) of the planner's source; NULL: unknown
    UNIQUE (experiment_id, task_key)
);
CREATE INDEX IF NOT EXISTS runs_by_config ON runs (config_id, map);
CREATE TABLE IF NOT EXISTS claims (
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    task_key TEXT NOT NULL,
    claimed_by TEXT NOT NULL,       -- host:pid:start time of the coordinating process
    claimed_at TEXT NOT NULL,
    PRIMARY KEY (experiment_id, task_key)
);
""" + _traj.SCHEMA

#: columns added to ``runs`` after version 2: (name, SQL type)
ADDED_RUN_COLUMNS = (("radius", "REAL"), ("octile_length", "REAL"), ("optimum_note", "TEXT"),
                     *_metrics.RUN_COLUMNS, ("planner_digest", "TEXT"))

#: some columns of a 0.1 database's runs (no meta table), migrated in place
_V1_RUN_COLUMNS = {"experiment_id", "config_id", "task_key", "map", "row", "status", "noise",
                   "finished_at"}


# -- failures ---------------------------------------------------------------------------

def failure(path: str, e: sqlite3.Error, flag: str | None = None,
            doing: str = "") -> DatabaseError:
    """The one-line :class:`DatabaseError` for an SQLite failure, named by its kind."""
    code = getattr(e, "sqlite_errorcode", None)
    base = None if code is None else code & 0xFF
    what = f" while {doing}" if doing else ""
    if base in (5, 6) or "locked" in str(e):                      # SQLITE_BUSY, SQLITE_LOCKED
        problem = (f"is locked by another process{what} (waited {LOCK_WAIT_S:g} s); let it "
                   "finish, or stop it, and run the same command again")
    elif base == 8 or "readonly" in str(e) or "read-only" in str(e):   # SQLITE_READONLY
        problem = f"is read-only{what} (a file or folder that cannot be written)"
    elif base == 14:                                              # SQLITE_CANTOPEN
        problem = f"cannot be opened as an SQLite database: {e}"
    elif base == 26:                                              # SQLITE_NOTADB
        problem = "is not an SQLite database"
    elif base == 11:                                              # SQLITE_CORRUPT
        problem = f"is corrupt{what} ({e}); restore it from a copy"
    elif base == 13:                                              # SQLITE_FULL
        problem = f"cannot grow{what}: the disk is full"
    elif "no such table" in str(e) or "no such column" in str(e) or "has no column" in str(e):
        problem = (f"is missing part of the bench layout{what} ({e}): not a database nspmr "
                   "wrote, or a damaged one")
    elif base in (19, 20, 25) or isinstance(e, sqlite3.IntegrityError):  # constraint, ...
        problem = f"refused a write{what} ({e}): a trigger or constraint nspmr did not make"
    else:
        problem = f"not a usable SQLite database{what}: {e}"
    return DatabaseError(path, flag, problem)


@contextmanager
def transaction(conn: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
    """``BEGIN IMMEDIATE`` ... ``COMMIT``; on any exception a ROLLBACK, only if a transaction
    is still open (an interrupt just after COMMIT leaves none) and never raising itself."""
    conn.execute("BEGIN IMMEDIATE")
    try:
        yield conn
        conn.execute("COMMIT")
    except BaseException:
        if conn.in_transaction:
            try:
                conn.execute("ROLLBACK")
            except sqlite3.Error:
                pass
        raise


# -- layout -------------------------------------------------------------------------------

def tables(conn: sqlite3.Connection) -> set[str]:
    return {n for (n,) in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}


def columns(conn: sqlite3.Connection, table: str) -> set[str]:
    return {r[1] for r in conn.execute(f"PRAGMA table_info({table})")}


def schema_version(conn: sqlite3.Connection, path: str) -> int | None:
    """The database's schema version; None for an empty file.

    Raises
    ------
    DatabaseError
        A foreign SQLite file or a newer layout.
    """
    have = tables(conn)
    if not have:
        return None
    if "meta" in have:
        got = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        try:
            version = int(got[0]) if got else None
        except (TypeError, ValueError):
            version = None
        if version is None:
            raise DatabaseError(path, None, "not an nspmr bench database (its meta table has "
                                "no schema_version)")
        if version > SCHEMA_VERSION:
            raise DatabaseError(path, None, f"written by a newer nspmr (schema version "
                                f"{version}; this nspmr {__version__} reads up to "
                                f"{SCHEMA_VERSION}): upgrade nspmr")
        if version < 1:
            raise DatabaseError(path, None, f"unknown schema version {version}")
        return version
    if {"experiments", "planner_configs", "runs"} <= have and \
            _V1_RUN_COLUMNS <= columns(conn, "runs"):
        return 1                                     # nspmr 0.1: no meta table yet
    what = (f"a table 'runs' without the columns "
            f"{', '.join(sorted(_V1_RUN_COLUMNS - columns(conn, 'runs')))}"
            if "runs" in have else f"tables {', '.join(sorted(have)[:10])}")
    raise DatabaseError(path, None, f"not an nspmr bench database (it has {what})")


def create(c: sqlite3.Connection) -> None:
    """Every table and index of :data:`SCHEMA` not there yet (inside the caller's transaction)."""
    text = "\n".join(line.split("--")[0] for line in SCHEMA.splitlines())
    for stmt in text.split(";"):
        if stmt.strip():
            c.execute(stmt)


def _set_version(c: sqlite3.Connection, old: int | None) -> None:
    c.execute("INSERT OR REPLACE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
    if old is not None:
        c.execute("INSERT OR REPLACE INTO meta VALUES ('migrated_from', ?)", (str(old),))


def migrate(c: sqlite3.Connection, version: int | None) -> None:
    """Bring a database of ``version`` (None: an empty file) to :data:`SCHEMA_VERSION`,
    inside the caller's transaction."""
    if version == SCHEMA_VERSION:
        return
    if version is None:
        create(c)
    elif version == 1:
        _migrate_v1(c)
    else:
        have = columns(c, "runs")
        for col, kind in ADDED_RUN_COLUMNS:
            if col not in have:
                c.execute(f"ALTER TABLE runs ADD COLUMN {col} {kind}")
        if version in (2, 3):          # their optimum stays, noted as the old one
            c.execute("UPDATE runs SET optimum_note = ? WHERE optimal_length IS NOT NULL",
                      (f"stored by schema {version}: on a grid this optimum is the 8-connected "
                       "octile length, not the any-angle one",))
        create(c)
    _set_version(c, version)


def _migrate_v1(c: sqlite3.Connection) -> None:
    """0.1 -> now: runs become unique per experiment and record versions (a 0.1 run gets
    its experiment's nspmr version); configs get a version; the other tables are added."""
    kept = "trajectories" in tables(c)      # a 0.1 database written by the viewer branch
    if kept:
        c.execute("ALTER TABLE trajectories RENAME TO trajectories_v1")
    c.execute("ALTER TABLE runs RENAME TO runs_v1")
    c.execute("DROP INDEX IF EXISTS runs_by_config")
    c.execute("ALTER TABLE planner_configs RENAME TO planner_configs_v1")
    create(c)
    first = c.execute("SELECT nspmr_version FROM experiments ORDER BY id LIMIT 1").fetchone()
    version = first[0] if first else "0.1.0"
    import json

    for cid, planner, options, d in c.execute(
            "SELECT id, planner, options, sensor_range FROM planner_configs_v1").fetchall():
        c.execute("INSERT INTO planner_configs (id, key, planner, options, sensor_range, "
                  "version) VALUES (?, ?, ?, ?, ?, ?)",
                  (cid, json.dumps([planner, options, d, version]), planner, options, d,
                   version))
    shared = [col for col in columns(c, "runs_v1") if col in columns(c, "runs")]
    c.execute(f"INSERT INTO runs ({', '.join(shared)}, nspmr_version, planner_version) "
              f"SELECT {', '.join('r.' + s for s in shared)}, e.nspmr_version, e.nspmr_version "
              "FROM runs_v1 r JOIN experiments e ON e.id = r.experiment_id")
    if kept:
        c.execute("INSERT INTO trajectories SELECT * FROM trajectories_v1")
        c.execute("DROP TABLE trajectories_v1")
    c.execute("DROP TABLE runs_v1")
    c.execute("DROP TABLE planner_configs_v1")


# -- opening --------------------------------------------------------------------------------

def connect(path: str, flag: str | None = None) -> sqlite3.Connection:
    """A connection to the file at ``path`` (opened as a file, never as a URI)."""
    try:
        return sqlite3.connect(path, timeout=LOCK_WAIT_S, isolation_level=None,
                               uri=False, check_same_thread=True)
    except sqlite3.Error as e:
        raise failure(path, e, flag) from None


def open_db(db: str, flag: str | None = None) -> sqlite3.Connection:
    """An existing bench database, for reading, after its schema check (a 0.1 database is
    read as it is).

    Raises
    ------
    DatabaseError
        No such file, not a regular file, empty, locked, unreadable, corrupt, foreign or
        newer: one line naming the file and the kind.
    """
    if not os.path.exists(db):
        raise DatabaseError(db, flag, "no such database file")
    if not os.path.isfile(db):
        raise DatabaseError(db, flag, "is not a regular file")
    if not os.access(db, os.R_OK):
        raise DatabaseError(db, flag, "cannot be read (permission denied)")
    conn = connect(db, flag)
    try:
        conn.execute("PRAGMA query_only = ON")
        if schema_version(conn, db) is None:
            raise DatabaseError(db, flag, "an empty database (no runs)")
        conn.execute("SELECT count(*) FROM runs").fetchone()
    except sqlite3.Error as e:
        conn.close()
        raise failure(db, e, flag, "reading it") from None
    except BaseException:
        conn.close()
        raise
    return conn
