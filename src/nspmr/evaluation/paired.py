"""Paired comparison of two planner configurations on the same rows of a bench database.

A claim such as "nspmr-m is shorter than D* Lite" is only worth its noise.
This module compares two configurations A and B run by ``nspmr bench`` on the
same worlds (same map or suite, same row, same noise setting), row by row:

* a row is *won* by A when A reached the goal and B did not, or both reached
  it and A's length is more than 1 % below B's (``TIE`` = 0.01, relative to
  B's length); *lost* symmetrically; a *tie* otherwise (both within 1 %, or
  both failed);
* per map (or suite) and pooled over a chosen set of maps: wins, ties,
  losses, the median and 90th percentile of length / optimum of each side
  over the rows that both reached (the same rows), and a seeded bootstrap
  95 % interval of each median (``BOOT`` resamples of those rows, percentile
  method; seed ``SEED``, so that a report is reproducible).

``nspmr report DB --paired A B`` prints the table; the labels A and B are
the configuration labels that ``nspmr report`` prints (``NAME:KEY=VALUE``),
or a *virtual best*: ``virtual-best`` followed by the options both baselines
ran with (``virtual-best:rays=8``), which is, row by row, the better of
``dstar-lite`` and ``field-dstar`` with those options (the same ring): the one
that reached the goal, or, both reached, the shorter path (a tie to
dstar-lite), with that run's planning time and steps.  A claim against "the
best baseline" is then one table (issue 23).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .bench.schema import open_db
from .bench.values import select
from .report import config_label, noise_label

TIE = 0.01          # a row within 1 % is a tie
BOOT = 2000         # bootstrap resamples
SEED = 12           # the bootstrap's seed
POOLED = "(pooled)"
VIRTUAL = "virtual-best"                     # the label prefix of the virtual best
BASELINES = ("dstar-lite", "field-dstar")    # ... of these two, with the same options


@dataclass
class Run:
    status: str
    length: float | None
    optimum: float | None
    planning_s: float
    steps: int


@dataclass
class Paired:
    """The paired figures of A against B on one map (or pooled)."""

    map: str
    wins: int = 0
    ties: int = 0
    losses: int = 0
    rows: int = 0
    a_ok: int = 0                                  # rows A reached
    b_ok: int = 0
    ratios_a: list[float] = field(default_factory=list)   # length / optimum, rows both reached
    ratios_b: list[float] = field(default_factory=list)
    step_a: list[tuple[float, int]] = field(default_factory=list)  # (planning s, steps) per row
    step_b: list[tuple[float, int]] = field(default_factory=list)

    def median(self, side: str) -> float:
        r = self.ratios_a if side == "a" else self.ratios_b
        return float(np.median(r)) if r else math.nan

    def p90(self, side: str) -> float:
        r = self.ratios_a if side == "a" else self.ratios_b
        return float(np.quantile(r, 0.9)) if r else math.nan

    def interval(self, side: str) -> tuple[float, float]:
        r = self.ratios_a if side == "a" else self.ratios_b
        return bootstrap_median(r)

    def step_time(self, side: str) -> float:
        """Pooled planning time per step: total planning seconds over total steps."""
        s = self.step_a if side == "a" else self.step_b
        steps = sum(n for _, n in s)
        return sum(t for t, _ in s) / steps if steps else math.nan


def bootstrap_median(values, boot: int = BOOT, seed: int = SEED) -> tuple[float, float]:
    """A seeded percentile-bootstrap 95 % interval of the median of ``values``.

    The values are sorted first, so that the interval depends on the values only, not on
    the order a database returns its rows in (a resumed sweep stores them in another)."""
    x = np.sort(np.asarray(values, dtype=float))
    if x.size == 0:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(boot, x.size))
    meds = np.median(x[idx], axis=1)
    lo, hi = np.quantile(meds, [0.025, 0.975])
    return (float(lo), float(hi))


def load_runs(db: str, experiment: str | None = None) -> dict[str, dict[tuple, Run]]:
    """{configuration label: {(map, row, noise): Run}} from a bench database."""
    conn = open_db(db)
    rest = "FROM runs r JOIN planner_configs c ON c.id = r.config_id"
    args: tuple = ()
    if experiment is not None:
        rest += " JOIN experiments e ON e.id = r.experiment_id WHERE e.name = ?"
        args = (experiment,)
    try:
        rows = select(conn, db, ["c.planner", "c.options", "c.sensor_range", "r.map", "r.row",
                                 "r.noise", "r.status", "r.path_length", "r.optimal_length",
                                 "r.planning_time_s", "r.steps", "r.reachable", "r.id"],
                      rest, args)
    finally:
        conn.close()
    out: dict[str, dict[tuple, Run]] = {}
    for (planner, options, d, mp, row, noise, status, length, opt, ptime, steps,
         reachable, _) in rows:
        if status == "unreachable" and reachable == 0:
            status = "reached"          # a correct verdict counts as a success, length-less
            length = opt = None
        label = config_label(planner, options, d)
        out.setdefault(label, {})[(mp, row, noise_label(noise))] = Run(
            status, length, opt, float(ptime or 0.0), int(steps or 0))
    out.update(virtual_best(out))
    return out


def better(a: Run, b: Run) -> Run:
    """The better of two runs of one row: the one that reached the goal, else the shorter
    path; ``a`` on a tie (and when neither reached it)."""
    ok_a, ok_b = a.status == "reached", b.status == "reached"
    if ok_a != ok_b:
        return a if ok_a else b
    if ok_a and a.length is not None and b.length is not None and b.length < a.length:
        return b
    return a


def virtual_best(runs: dict[str, dict[tuple, Run]]) -> dict[str, dict[tuple, Run]]:
    """The virtual best of :data:`BASELINES` for every set of options both ran with:
    {``virtual-best`` + options: {row: the better run}} over the rows both ran."""
    first, second = BASELINES
    out: dict[str, dict[tuple, Run]] = {}
    for label, rows_a in runs.items():
        rest = label[len(first):]
        if not label.startswith(first) or (rest and rest[0] not in ": "):
            continue
        rows_b = runs.get(second + rest)
        if rows_b is None:
            continue
        out[VIRTUAL + rest] = {k: better(rows_a[k], rows_b[k]) for k in rows_a if k in rows_b}
    return out


def compare(runs_a: dict[tuple, Run], runs_b: dict[tuple, Run],
            pool: dict[str, list[str]] | None = None) -> list[Paired]:
    """Paired figures per map, then one pooled entry per named set of maps in ``pool``
    (default: one over every map).  Only rows both configurations ran are compared."""
    per_map: dict[str, Paired] = {}
    for key in sorted(set(runs_a) & set(runs_b), key=lambda k: (k[0], k[1], k[2])):
        a, b = runs_a[key], runs_b[key]
        p = per_map.setdefault(key[0], Paired(key[0]))
        _add(p, a, b)
    out = list(per_map.values())
    if pool is None:
        pool = {POOLED: list(per_map)} if len(per_map) > 1 else {}
    for name, maps in pool.items():
        q = Paired(name)
        for key in set(runs_a) & set(runs_b):
            if key[0] in maps:
                _add(q, runs_a[key], runs_b[key])
        if q.rows:
            out.append(q)
    return out


def _add(p: Paired, a: Run, b: Run) -> None:
    p.rows += 1
    ok_a, ok_b = a.status == "reached", b.status == "reached"
    p.a_ok += ok_a
    p.b_ok += ok_b
    p.step_a.append((a.planning_s, a.steps))
    p.step_b.append((b.planning_s, b.steps))
    if ok_a and not ok_b:
        p.wins += 1
    elif ok_b and not ok_a:
        p.losses += 1
    elif ok_a and ok_b and a.length is not None and b.length is not None:
        if a.length < b.length * (1.0 - TIE):
            p.wins += 1
        elif a.length > b.length * (1.0 + TIE):
            p.losses += 1
        else:
            p.ties += 1
        if a.optimum and b.optimum:
            p.ratios_a.append(a.length / a.optimum)
            p.ratios_b.append(b.length / b.optimum)
    else:
        p.ties += 1


def _f(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.3f}"


def table(entries: list[Paired], a: str, b: str) -> str:
    """The paired table in Markdown."""
    lines = [f"A = `{a}`, B = `{b}`; rows both ran; a row within {TIE:.0%} is a tie; medians "
             f"and p90 of length ÷ optimum over the rows both reached, with a seeded bootstrap "
             f"95 % interval of each median ({BOOT} resamples, seed {SEED})", "",
             "| map | rows | A ok | B ok | wins | ties | losses | median A [95 %] | "
             "median B [95 %] | p90 A | p90 B | A ÷ B step time |",
             "|---|---:|---:|---:|---:|---:|---:|---|---|---:|---:|---:|"]
    for p in entries:
        la, ha = p.interval("a")
        lb, hb = p.interval("b")
        ta, tb = p.step_time("a"), p.step_time("b")
        ratio = ta / tb if tb and not math.isnan(tb) and tb > 0 else math.nan
        lines.append(f"| {p.map} | {p.rows} | {p.a_ok} | {p.b_ok} | {p.wins} | {p.ties} | "
                     f"{p.losses} | {_f(p.median('a'))} [{_f(la)}, {_f(ha)}] | "
                     f"{_f(p.median('b'))} [{_f(lb)}, {_f(hb)}] | {_f(p.p90('a'))} | "
                     f"{_f(p.p90('b'))} | {_f(ratio)} |")
    return "\n".join(lines)
