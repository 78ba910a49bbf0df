"""A bench experiment as an OMPL benchmark log, for ``ompl_benchmark_statistics.py``.

OMPL's benchmark tools (its ``Benchmark`` class, ``ompl_benchmark_statistics.py``
and Planner Arena, plannerarena.org) read a plain-text log whose grammar the
OMPL documentation gives in EBNF ("The benchmark logfile format", in *How to
Benchmark Planners*).  :func:`write_ompl_log` writes one experiment of an nspmr
bench database in that grammar:

* the preamble: ``nspmr version V``, ``Experiment NAME`` (white space in a
  name, a date, a planner label or a value becomes ``_``: the grammar's
  undefined symbols are words, and the script keeps a line's last word), ``Running on
  HOST``, ``Starting at DATE``, the setup between ``<<<|`` and ``|>>>`` (the
  command that made the experiment), ``0 is the random seed`` (runs carry their
  own noise seeds), ``0 seconds per run`` and ``0 MB per run`` (nspmr bounds
  runs by steps, and by wall clock only with ``bench --timeout``), the runs per
  planner when every planner has as many, the seconds spent (the sum of the
  runs' planning times), two enum types (``status`` and ``world``) and the
  planner count;
* one block per planner configuration (its label, e.g. ``nspmr:forget_after=5
  d=2``): the planner and its options as common properties, then per run
  ``time REAL`` (planning seconds), ``solved BOOLEAN`` (reached the goal),
  ``status ENUM``, ``world ENUM``, ``solution length REAL``, ``optimal length
  REAL``, ``length ratio REAL``, ``steps INTEGER``, ``sensor range REAL``,
  ``seed INTEGER``, ``radius REAL`` and ``correct verdict BOOLEAN`` (an
  ``unreachable`` verdict on a world the reference planner labelled
  unreachable); a value that does not apply is left empty, as the grammar
  allows.

``ENUM`` is the type OMPL's own ``Benchmark`` writes for its ``status``
property (the EBNF lists only ``BOOLEAN``, ``INTEGER`` and ``REAL``); the
script stores the enum's values in its ``enums`` table and plots the property
as stacked bars.  It stores an enum only under a name it has not met, so
logs read into one database must agree on their enums: the ``world`` enum
lists the worlds of every experiment of the bench database, and the logs of
one database combine (logs of other databases, or OMPL's own, whose
``status`` lists other values, go in a database of their own).
"""

from __future__ import annotations

import math

from nspmr._version import __version__
from nspmr.core.errors import DatabaseError, InputError
from nspmr.core.status import Status
from nspmr.evaluation.report import CSV_COLUMNS, experiments, run_rows

#: the status enum: every status, and the correct verdict's own value last
STATUSES = [s.value for s in Status]

#: (property as the log names it, type, how a run's row gives it)
PROPERTIES = [
    ("time", "REAL", lambda r: r["planning_time_s"]),
    ("solved", "BOOLEAN", lambda r: int(r["status"] == "reached")),
    ("status", "ENUM", lambda r: STATUSES.index(r["status"]) if r["status"] in STATUSES
     else None),
    ("world", "ENUM", None),                    # filled from the world enum
    ("solution length", "REAL", lambda r: r["path_length"] if r["status"] == "reached"
     else None),
    ("optimal length", "REAL", lambda r: r["optimal_length"]),
    ("length ratio", "REAL", lambda r: r["path_length"] / r["optimal_length"]
     if r["status"] == "reached" and r["optimal_length"] else None),
    ("steps", "INTEGER", lambda r: r["steps"]),
    ("sensor range", "REAL", lambda r: r["sensor_range"]),
    ("seed", "INTEGER", lambda r: r["seed"]),
    ("radius", "REAL", lambda r: r["radius"]),
    ("correct verdict", "BOOLEAN", lambda r: int(r["status"] == "unreachable"
                                                 and r["reachable"] == 0)),
]


def _word(text: str) -> str:
    """One token: the script keeps only the last word of a line."""
    return "_".join(str(text).split()) or "-"


def _value(v) -> str:
    """A measurement as the grammar writes it: a number, ``inf``, ``nan`` or nothing."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, int):
        return str(v)
    f = float(v)
    if math.isnan(f):
        return "nan"
    if math.isinf(f):
        return "inf"
    return repr(f)


def _setup_line(text: str) -> str:
    """One line of the setup block, never one that ends it (the script ends the block at
    the first line that starts with ``|>>>``)."""
    line = " ".join(str(text).split())
    return "command: " + line if line.startswith(("|>>>", "<<<|")) else line


def log_text(db: str, name: str | None = None) -> str:
    """The OMPL benchmark log of experiment ``name`` of ``db`` (see the module docstring).

    Parameters
    ----------
    db : str
        A database written by ``nspmr bench``.
    name : str, optional
        The experiment; needed when the database holds several.

    Returns
    -------
    str
        The log, ending with a newline.

    Raises
    ------
    DatabaseError
        When ``db`` is not a bench database, has several experiments and no
        ``name``, or has no runs in the one chosen.
    """
    exps = experiments(db, name)
    if len(exps) != 1:
        raise DatabaseError(db, "--name", "an OMPL log holds one experiment; choose one of "
                            + ", ".join(e["name"] for e in exps))
    exp = exps[0]
    every = [dict(zip(CSV_COLUMNS, r)) for r in run_rows(db)]
    rows = [r for r in every if r["experiment"] == exp["name"]]
    if not rows:
        raise DatabaseError(db, "--name", f"experiment {exp['name']!r} has no runs")
    # the worlds of every experiment of the database: the script keeps the first enum of a
    # name that it meets, so the logs of one database must share one world enum
    worlds = sorted({r["map"] for r in every})
    planners: dict[str, list[dict]] = {}
    for r in rows:
        planners.setdefault(r["config"], []).append(r)
    counts = {len(v) for v in planners.values()}
    out = [f"nspmr version {__version__}",
           f"Experiment {_word(exp['name'])}",
           f"Running on {_word(exp['host'])}",
           f"Starting at {_word(exp['created_at'])}",
           "<<<|",
           f"nspmr bench experiment {exp['name']!r}, created by nspmr {exp['nspmr_version']}",
           _setup_line(exp["command"]),
           "|>>>",
           "0 is the random seed",
           "0.0 seconds per run",
           "0.0 MB per run"]
    if len(counts) == 1:
        out.append(f"{counts.pop()} runs per planner")
    total = sum(r["planning_time_s"] or 0.0 for r in rows)
    out += [f"{total!r} seconds spent to collect the data",
            "2 enum type",
            "status|" + "|".join(STATUSES),
            "world|" + "|".join(_word(w.replace("|", "/")) for w in worlds),
            f"{len(planners)} planners"]
    for label, runs in planners.items():
        out.append(_word(label))
        first = runs[0]
        common = [("planner", first["planner"]), ("configuration", label),
                  ("sensor rays", first["sensor_rays"])]
        out.append(f"{len(common)} common properties")
        out += [f"{k} = {_word(v)}" for k, v in common]
        out.append(f"{len(PROPERTIES)} properties for each run")
        out += [f"{p} {t}" for p, t, _ in PROPERTIES]
        out.append(f"{len(runs)} runs")
        for r in runs:
            values = [worlds.index(r["map"]) if f is None else f(r) for _, _, f in PROPERTIES]
            out.append("".join(f"{_value(v)}; " for v in values))
        out.append(".")
    return "\n".join(out) + "\n"


def write_ompl_log(db: str, path: str, name: str | None = None) -> int:
    """Write :func:`log_text` to ``path``; the number of runs written.

    Raises
    ------
    DatabaseError
        As :func:`log_text`.
    InputError
        When ``path`` cannot be written.
    """
    text = log_text(db, name)
    try:
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    except OSError as e:
        raise InputError(path, "--ompl-log", f"cannot write: {e.strerror or e}") from None
    return sum(1 for line in text.splitlines() if line.endswith("; "))
