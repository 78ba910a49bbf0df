"""``nspmr bench``: plan a sweep from the flags, run it, say what it did.

The sweep itself is :func:`nspmr.evaluation.bench.bench`; this module turns
the flags into tasks, prints a header that names only the dimensions swept,
shows a progress bar only on a terminal, and ends with the experiment's runs
by status (or, on Ctrl-C, how many are stored and that the same command
resumes).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Callable

from nspmr.cli.parser import UsageError, _configs
from nspmr.cli.values import _nonneg_float, _positive_float
from nspmr.planners import PLANNERS, PlannerConfig

log = logging.getLogger(__name__)


def _bench_options(items: list[str], configs: list[PlannerConfig]) -> list[PlannerConfig]:
    """``-o PLANNER.KEY=VALUE`` under each config of that planner (a config's own win)."""
    by: dict[str, list[tuple[str, str]]] = {}
    names = {c.name for c in configs}
    for item in items:
        name, dot, rest = item.partition(".")
        if not dot or name not in PLANNERS:
            raise UsageError(f"--option {item}: expected PLANNER.KEY=VALUE with a known planner")
        if name not in names:
            raise UsageError(f"--option {item}: {name} is not among --planners")
        key, sep, value = rest.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--option {item}: expected PLANNER.KEY=VALUE")
        by.setdefault(name, []).append((key.strip(), value))
    return [c.with_text_options(by[c.name], "--option") if c.name in by else c for c in configs]


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n:,} {one if n == 1 else (many or one + 's')}"


def header(tasks: list, name: str, db: str) -> str:
    """``bench "NAME": 40 runs (20 worlds x 2 planners) -> DB``: only what is swept."""
    worlds = len({(t.case.world_id, t.case.row) for t in tasks})
    parts = [_plural(worlds, "world"), _plural(len({t.config for t in tasks}), "planner config")]
    for values, default, one, many in (
            ({t.sensor_range for t in tasks}, None, "sensor range", None),
            ({t.noise for t in tasks}, "{}", "noise setting", None),
            ({t.radius for t in tasks}, None, "robot radius", "robot radii")):
        if values != {default}:              # swept, or set to something else than the world's
            parts.append(_plural(len(values), one, many))
    return (f"bench {json.dumps(name)}: {_plural(len(tasks), 'run')} "
            f"({' x '.join(parts)}) -> {db}")


def _swept(text: str | None, parse: Callable[[str], float], flag: str) -> list[float | None]:
    """The values of a swept ``--flag A,B,...`` (``[None]``: not given, each world's own)."""
    if not text:
        return [None]
    try:
        return [parse(v) for v in text.split(",")]
    except argparse.ArgumentTypeError as e:
        raise UsageError(f"{flag}: {e}") from None


def _tasks(args, b) -> list:

    configs = _bench_options(args.option, _configs(args.planners))
    noises: list[dict | None] = [None]
    if args.noise:
        from nspmr.sim.noise import parse_noise
        noises = []
        for spec in args.noise:
            n = parse_noise(spec, spec, "--noise")
            noises.append({k: v for k, v in n.to_dict().items() if v} or None)
    radii = _swept(args.radius, _nonneg_float("--radius"), "--radius")
    ranges = _swept(args.sensor_range, _positive_float("--sensor-range"), "--sensor-range")
    if len(args.map) != len(args.scen):
        raise UsageError(f"--map and --scen go in pairs: got {len(args.map)} maps and "
                         f"{len(args.scen)} scenario files")
    suites = [b.suite_tasks(su) for su in args.suite]        # the cheap checks first
    worlds = []
    for mp, sc in zip(args.map, args.scen):
        worlds += b.movingai_tasks(mp, sc, args.limit)
    for sc in args.scenario:
        worlds += b.scenario_tasks(sc)
    for su in suites:
        worlds += su
    if not worlds:
        raise UsageError("nothing to run: give --map/--scen, --scenario or --suite")
    tasks = b.make_tasks(worlds, configs, ranges, args.max_steps, noises, args.seeds,
                         timeout=args.timeout, radii=radii,
                         trajectories=not args.no_trajectories)
    if radii != [None]:                      # refuse a body that does not fit, before any run
        for w in {json.dumps(t.world_record, sort_keys=True) for t in tasks}:
            b.scenario_of(json.loads(w))
    for config in configs:                   # fail fast on a value the planner refuses
        config.build(step=0.2, sensor_range=1.0)
    return tasks


def by_status(db: str, name: str) -> dict[str, int]:
    """The experiment's stored runs by status (through the report's reader)."""
    from nspmr.core.errors import DatabaseError
    from nspmr.evaluation import report as rp

    try:
        groups = rp.load_groups(db, name)
    except DatabaseError:                    # nothing stored yet
        return {}
    out: dict[str, int] = {}
    for g in groups:
        for status, n in g.statuses.items():
            out[status] = out.get(status, 0) + n
    return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))


def run(args) -> int:
    """The ``bench`` command: exit 0 when the sweep is done, 130 when interrupted (143:
    terminated), then saying how many runs are stored and that the same command resumes."""
    from nspmr.evaluation import bench as b

    tasks = _tasks(args, b)
    b.Store(args.db).close()                 # check the database before any work
    ran = {"n": 0}
    from nspmr.cli import Terminated, interrupt_of

    try:
        return _sweep(args, b, tasks, ran)
    except BaseException as e:                # Ctrl-C, or SIGTERM (the CLI's Terminated),
        stop = interrupt_of(e)                # or an error that wraps one
        if stop is None:
            raise
        term = isinstance(stop, Terminated)
        total = sum(by_status(args.db, args.name).values())
        print(f"{'terminated' if term else 'interrupted'}: {_plural(total, 'run')} of "
              f"experiment {json.dumps(args.name)} stored in {args.db} ({ran['n']:,} by this "
              "command); run the same command to resume", file=sys.stderr)
        return 143 if term else 130


def _sweep(args, b, tasks: list, ran: dict[str, int]) -> int:
    """The header, the sweep and the closing lines (``ran['n']`` counts the runs stored)."""
    out = sys.stderr if args.json else sys.stdout
    if not args.quiet:
        print(header(tasks, args.name, args.db), file=out, flush=True)
    # a bar only where someone watches it: on a terminal, without -q
    progress = not (args.no_progress or args.quiet) and sys.stderr.isatty()

    def stored(task, row) -> None:
        ran["n"] += 1
        log.debug("stored: %s on %s: %s", task.config, task.case.map, row.get("status"))

    log.info("%d tasks for experiment %r in %s", len(tasks), args.name, args.db)
    counts = b.bench(args.db, tasks, name=args.name, workers=args.workers, dask=args.dask,
                     command="nspmr " + " ".join(getattr(args, "argv", sys.argv[1:])),
                     progress=progress, keep_timeouts=args.keep_timeouts, on_result=stored,
                     extend=args.extend, rerun_changed=args.rerun_changed)
    statuses = by_status(args.db, args.name)
    if args.json:
        print(json.dumps({"experiment": args.name, "db": args.db, **counts.as_dict(),
                          "stored": sum(statuses.values()), "by_status": statuses}))
        return 0
    line = f"done: {counts.ran:,} run now"
    if counts.timeouts or counts.errors:
        parts = [f"{counts.timeouts:,} stopped by --timeout"] if counts.timeouts else []
        parts += [f"{counts.errors:,} stored as error"] if counts.errors else []
        line += f" ({', '.join(parts)})"
    line += f", {counts.skipped:,} already stored"
    if counts.elsewhere:
        line += f", {counts.elsewhere:,} being run by another process"
    print(f"{line}, {counts.total:,} in all")
    if counts.no_optimum:
        print(f"optimum not computed for {counts.no_optimum} of the runs "
              f"({counts.no_optimum_why}): stored with no optimum, left out of length ÷ optimum")
    if statuses:
        print(f"stored for {json.dumps(args.name)}: "
              + ", ".join(f"{s} {n:,}" for s, n in statuses.items()))
    return 0
