"""The ``nspmr`` command line.

Exit codes: 0 when a run completed (whatever its status), 2 for bad input or
usage, with one line ``error: ...`` on stderr and no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from typing import Sequence

from nspmr._version import __version__
from nspmr.api import load_scenario, simulate
from nspmr.planners import PLANNERS
from nspmr.sim.result import Result
from nspmr.scenarios.spec import Scenario, ScenarioError


class UsageError(Exception):
    """Bad command-line input: printed as one ``error:`` line, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        raise UsageError(f"{message} (see '{self.prog} --help')")


def _positive_float(flag: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not math.isfinite(v) or v <= 0:
            raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
        return v
    parse.__name__ = flag
    return parse


def _int_at_least(low: int):
    """An argparse type: a whole number no smaller than ``low``."""
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if v < low:
            raise argparse.ArgumentTypeError(
                f"must be {'at least 1' if low == 1 else f'{low} or more'}, got {text!r}")
        return v
    return parse


_positive_int = _int_at_least(1)
_nonneg_int = _int_at_least(0)


def _option(text: str) -> tuple[str, object]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    low = value.lower()
    if low in ("true", "false"):
        return key, low == "true"
    for cast in (int, float):
        try:
            return key, cast(value)
        except ValueError:
            pass
    return key, value


def _point_arg(flag: str):
    def parse(text: str) -> tuple[float, float]:
        parts = text.split(",")
        try:
            x, y = (float(v) for v in parts)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected X,Y, got {text!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
        return (x, y)
    parse.__name__ = flag
    return parse


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="a built-in scenario name (see 'nspmr list'), a scenario "
                   "YAML file, or a map: MovingAI .map, ROS map_server .yaml, .png/.pgm image")
    p.add_argument("--start", type=_point_arg("--start"), metavar="X,Y",
                   help="start: a MovingAI cell (x, y from the top) on a .map, metres otherwise")
    p.add_argument("--goal", type=_point_arg("--goal"), metavar="X,Y", help="goal, like --start")
    p.add_argument("--scen", metavar="FILE.scen", help="a MovingAI scenario file (with --row)")
    p.add_argument("--row", type=_nonneg_int, metavar="K",
                   help="0-based row of --scen, counted after the version line")
    p.add_argument("--resolution", type=_positive_float("--resolution"), metavar="M",
                   help="metres per pixel of a .png/.pgm map")


def _load(args) -> Scenario:
    return load_scenario(args.scenario, start=args.start, goal=args.goal, scen=args.scen,
                         row=args.row, resolution=args.resolution)


def _add_run_args(p: argparse.ArgumentParser) -> None:
    _add_scenario_args(p)
    p.add_argument("--sensor-range", type=_positive_float("--sensor-range"), metavar="D",
                   help="range d of every ray in metres (default: the scenario's)")
    p.add_argument("--step", type=_positive_float("--step"), metavar="DELTA",
                   help="robot length delta in metres; NSPMR's lattice pitch is delta/2 "
                        "(default: the scenario's)")
    p.add_argument("--max-steps", type=_positive_int, metavar="N",
                   help="safety bound on steps (default: 16 per lattice point of the "
                        "world's extent, plus 10,000)")
    p.add_argument("--option", "-o", type=_option, action="append", default=[],
                   metavar="KEY=VALUE",
                   help="a planner option, e.g. -o standoff=0.25 or -o rule_ii=false "
                        "(repeatable; see 'nspmr list')")
    p.add_argument("--noise", metavar="K=V[,K=V...]",
                   help="sensor and odometry noise, e.g. range_sigma=0.05,dropout=0.01,"
                   "heading_sigma=1,scale_sigma=0.01,seed=3 (default: the scenario's)")
    p.add_argument("--goal-tolerance", type=_positive_float("--goal-tolerance"), metavar="M",
                   help="how near the goal counts as reached (default 1e-6 m; 0.25 m with "
                   "odometry noise)")
    p.add_argument("--animate", metavar="FILE.gif",
                   help="write an animation (.gif, or .mp4 where ffmpeg is installed)")
    p.add_argument("--frames", type=_positive_int, default=200, metavar="N",
                   help="at most N animation frames (default 200); long runs are thinned")
    p.add_argument("--json", action="store_true", help="print JSON on stdout instead of text")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="nspmr", description=(
        "Local planners for a mobile robot in an unknown 2D world: NSPMR (Nguyen & Le) and "
        "the Bug family. The robot knows only its position, the goal and its range sensors."))
    parser.add_argument("--version", action="version", version=f"nspmr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("run", help="run one planner on one scenario",
                       description="Run one planner on one scenario and report how it stopped: "
                       "reached, unreachable, step_limit or collision.")
    _add_run_args(p)
    p.add_argument("--planner", "-p", default="nspmr",
                   help=f"planner name: {', '.join(PLANNERS)} (default: nspmr)")
    p.add_argument("--plot", metavar="FILE.png", help="save a plot of the run")

    p = sub.add_parser("compare", help="run several planners on one scenario (Fig. 11, Table 5)",
                       description="Run several planners on one scenario, print a table of "
                       "path lengths beside the true shortest path, and optionally overlay "
                       "the trajectories like the paper's Fig. 11.")
    _add_run_args(p)
    p.add_argument("--planners", "-p", default=",".join(PLANNERS),
                   help="comma-separated planners, each NAME or NAME:KEY=VALUE:KEY=VALUE, e.g. "
                   f"nspmr,nspmr:forget_after=5:caution=0.3 (default: {','.join(PLANNERS)})")
    p.add_argument("--plot", metavar="FILE.png", help="save the overlaid trajectories")

    p = sub.add_parser("optimal", help="the true shortest path length of a scenario",
                       description="Print the reference optimum: the exact shortest start-goal "
                       "path among the scenario's polygons (visibility graph, zero clearance), "
                       "or the 8-connected octile optimum on a grid map (A*, no corner cutting).")
    _add_scenario_args(p)
    p.add_argument("--json", action="store_true", help="print JSON on stdout")

    p = sub.add_parser("scenario", help="show a scenario, or export it as a YAML file to edit",
                       description="Print a scenario (built-in or file) in the scenario file "
                       "format, or write it with --export, so that a user can start from a "
                       "built-in world and edit it.")
    _add_scenario_args(p)
    p.add_argument("--export", metavar="FILE.yaml", help="write the scenario to this file")

    p = sub.add_parser("reproduce", help="re-run the paper's comparison (Tables 4-6, Figs. 11-12)",
                       description="Run every planner on paper-1 and on the office world, and "
                       "NSPMR's sensor-range study, in worker processes; write report.md (our "
                       "numbers beside the paper's and the true optimum), fig11.png, fig12.png "
                       "and results.json.")
    p.add_argument("--out", default="reproduce", metavar="DIR",
                   help="output directory (default: ./reproduce)")
    p.add_argument("--workers", type=_positive_int, metavar="N",
                   help="worker processes (default: one per core)")

    p = sub.add_parser("bench", help="a benchmark sweep stored in SQLite (resumable)",
                       description="Run planners over maps and scenario files, built-in or "
                       "YAML scenarios and generated suites, at one or more sensor ranges, and "
                       "store every run in an SQLite database (experiments, planner_configs, "
                       "runs). Runs are written as they finish; started again, a sweep skips "
                       "what is stored. Local worker processes by default, or a Dask cluster.")
    p.add_argument("--map", action="append", default=[], metavar="FILE.map",
                   help="a MovingAI map (repeatable; each with the --scen at the same position)")
    p.add_argument("--scen", action="append", default=[], metavar="FILE.scen",
                   help="the MovingAI scenario file of the --map at the same position")
    p.add_argument("--scenario", action="append", default=[], metavar="NAME|FILE.yaml",
                   help="a built-in scenario or a scenario file (repeatable)")
    p.add_argument("--suite", action="append", default=[], metavar="KIND:COUNT[:SEED]",
                   help="a generated suite of COUNT seeded worlds, e.g. indoor:20:1; KIND is "
                   "indoor (rooms, corridors, doors), random (polygons), traps (cups, spirals, "
                   "mazes) or dynamic (moving boxes) (repeatable); each world is labelled "
                   "reachable or not by the reference planner")
    p.add_argument("--planners", "-p", default=",".join(PLANNERS),
                   help="comma-separated planners, each NAME or NAME:KEY=VALUE:KEY=VALUE for "
                   f"a configuration, e.g. nspmr,nspmr:forget_after=5 (default: "
                   f"{','.join(PLANNERS)})")
    p.add_argument("--noise", action="append", default=[], metavar="K=V[,K=V...]",
                   help="a noise level to sweep (repeatable), e.g. range_sigma=0.05,dropout=0.01 "
                   "or heading_sigma=2,scale_sigma=0.02; keys: range_sigma, dropout, "
                   "heading_sigma, scale_sigma, seed")
    p.add_argument("--seeds", type=_positive_int, default=1, metavar="N",
                   help="repeat every noisy run with N noise seeds (default 1)")
    p.add_argument("--option", "-o", action="append", default=[], metavar="PLANNER.KEY=VALUE",
                   help="a planner option, e.g. -o bug2.standoff=0.2 (repeatable)")
    p.add_argument("--sensor-range", metavar="D[,D...]",
                   help="sensor ranges in metres to sweep (default: each world's own)")
    p.add_argument("--limit", type=_positive_int, metavar="N",
                   help="take N rows spread evenly over each .scen file (every k-th row)")
    p.add_argument("--max-steps", type=_positive_int, metavar="N", help="safety bound per run")
    p.add_argument("--db", required=True, metavar="FILE.sqlite", help="the results database")
    p.add_argument("--name", default="bench", help="experiment name (default: bench); the "
                   "same name resumes the same experiment")
    p.add_argument("--workers", type=_positive_int, metavar="N",
                   help="local worker processes, or Dask LocalCluster workers (default: cores)")
    p.add_argument("--dask", metavar="ADDRESS|local",
                   help="run on a Dask distributed scheduler at ADDRESS, or 'local' for a "
                   "LocalCluster on this machine (needs the [dask] extra)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser("report", help="success rates and normalised lengths from a bench database",
                       description="Per planner configuration and map, and pooled over all "
                       "maps: success rate (goals reached, plus correct 'unreachable' verdicts "
                       "on worlds the reference planner labelled unreachable), median and 90th "
                       "percentile of path length / optimum over the successful runs, failures "
                       "by status, and the median planning time per step.")
    p.add_argument("db", metavar="DB", help="a database written by 'nspmr bench'")
    p.add_argument("--out", metavar="DIR", help="write report.md, lengths.png and success.png here")
    p.add_argument("--csv", metavar="FILE", help="write one CSV row per run")
    p.add_argument("--pivot", action="store_true",
                   help="one row per map, one column per planner: success rate / median "
                   "length / optimum (a single run: its length / optimum, or its status)")

    sub.add_parser("list", help="list the planners and the built-in scenarios",
                   description="List the planners (with their sources and options) and the "
                   "built-in scenarios.")
    return parser


def _planner_names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise UsageError("--planners: give at least one planner name")
    for n in names:
        if n not in PLANNERS:
            raise UsageError(f"--planner: unknown planner {n!r} (known: {', '.join(PLANNERS)})")
    return names


def _check_plot_path(path: str | None) -> None:
    if path is None:
        return
    from matplotlib.backend_bases import FigureCanvasBase

    ext = os.path.splitext(path)[1].lower().lstrip(".")
    supported = FigureCanvasBase.get_supported_filetypes()
    if ext not in supported:
        raise UsageError(f"{path}: --plot: unknown image extension {('.' + ext) if ext else '(none)'}"
                         f" (use one of: {', '.join('.' + e for e in sorted(supported))})")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise UsageError(f"{path}: --plot: directory {parent} does not exist")


def _planner_options(name: str) -> list[str]:
    from dataclasses import fields

    return [f.name for f in fields(PLANNERS[name]) if f.init and f.name not in ("step", "sensor_range")]


def _noise(args):
    if args.noise is None:
        return None
    from nspmr.sim.noise import parse_noise
    return parse_noise(args.noise, args.noise, "--noise")


def _check_animation_path(path: str | None) -> None:
    if path is not None:
        from nspmr.viz.animate import check_path
        check_path(path)


def _animate(args, scen: Scenario, results: list[Result]) -> None:
    from nspmr.viz.animate import animate

    frames = animate(args.animate, scen.with_overrides(step=args.step,
                                                       sensor_range=args.sensor_range), results,
                     max_frames=max(2, args.frames))
    print(f"wrote {args.animate} ({frames} frames)", file=sys.stderr)


def _simulate(scen: Scenario, planner: str, args, inline: dict | None = None) -> Result:
    """One run; ``inline`` holds the options of a ``NAME:KEY=VALUE`` spec, which
    win over the ``--option`` ones."""
    known = _planner_options(planner)
    for key, _ in args.option:
        if key not in known:
            raise UsageError(f"--option {key}: {planner} has no such option "
                             f"(its options: {', '.join(known)})")
    noise = _noise(args)
    options = {**dict(args.option), **(inline or {})}
    try:
        r = simulate(scen, planner, sensor_range=args.sensor_range, step=args.step,
                     max_steps=args.max_steps, noise=noise,
                     goal_tolerance=args.goal_tolerance, **options)
    except (TypeError, ValueError) as e:
        raise UsageError(f"{scen.source or scen.name}: {planner}: {e}") from None
    if inline:
        from nspmr.evaluation.report import config_label
        r.planner = config_label(planner, json.dumps(inline), None)
    return r


def _fmt(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "-"


def _cmd_run(args) -> int:
    names = _planner_names(args.planner)
    if len(names) != 1:
        raise UsageError("--planner: give one planner name (use 'nspmr compare' for several)")
    _check_plot_path(args.plot)
    _check_animation_path(args.animate)
    scen = _load(args)
    r = _simulate(scen, names[0], args)
    if args.animate:
        _animate(args, scen, [r])
    if args.plot:
        from nspmr.viz.plots import save_runs
        save_runs(args.plot, scen.with_overrides(step=args.step, sensor_range=args.sensor_range),
                  [r])
    if args.json:
        print(json.dumps(r.to_dict()))
    else:
        print(f"{r.planner} on {r.scenario}: {r.status}")
        print(f"  path length   {r.path_length:.3f} m")
        print(f"  travel time   {r.travel_time_s:.3f} s at {r.speed:g} m/s")
        print(f"  steps         {r.steps}")
        print(f"  planning time {r.planning_time_s:.4f} s")
        print(f"  sensor        {r.sensor.rays} rays, range {r.sensor.range:g} m")
        if r.message:
            print(f"  note          {r.message}")
    return 0


def _cmd_compare(args) -> int:
    from nspmr.evaluation.optimum import shortest_path

    specs = _planner_specs(args.planners)
    _check_plot_path(args.plot)
    _check_animation_path(args.animate)
    scen = _load(args)
    results = [_simulate(scen, n, args, inline) for n, inline in specs]
    if args.animate:
        _animate(args, scen, results)
    opt = shortest_path(scen)
    if args.plot:
        from nspmr.viz.plots import save_runs
        save_runs(args.plot, scen.with_overrides(step=args.step, sensor_range=args.sensor_range),
                  results)
    if args.json:
        out = []
        for r in results:
            d = r.to_dict()
            d["optimal_length"] = opt.length if opt.reachable else None
            out.append(d)
        print(json.dumps(out))
        return 0
    print(f"{scen.name}: shortest path {_fmt(opt.length)} m (visibility graph, zero clearance)")
    width = max(10, *(len(r.planner) for r in results))
    header = (f"{'planner':<{width}} {'status':<12} {'length (m)':>11} {'/ optimum':>10} "
              f"{'time (s)':>9} {'steps':>8} {'planning (s)':>13}")
    print(header)
    print("-" * len(header))
    for r in results:
        ratio = r.path_length / opt.length if opt.reachable and opt.length > 0 else math.nan
        print(f"{r.planner:<{width}} {r.status.value:<12} {r.path_length:>11.2f} {_fmt(ratio, 3):>10} "
              f"{r.travel_time_s:>9.2f} {r.steps:>8d} {r.planning_time_s:>13.4f}")
    return 0


def _cmd_optimal(args) -> int:
    from nspmr.evaluation.optimum import shortest_path

    scen = _load(args)
    sp = shortest_path(scen)
    if args.json:
        print(json.dumps({"scenario": scen.name, **sp.to_dict()}))
    elif sp.reachable:
        print(f"{scen.name}: {sp.length:.4f} m via "
              + " -> ".join(f"({x:g}, {y:g})" for x, y in sp.points))
    else:
        print(f"{scen.name}: the goal cannot be reached")
    return 0


def _cmd_list(args) -> int:
    from dataclasses import fields

    from nspmr.scenarios.catalogue import BUILTIN

    print("planners:")
    for name, cls in PLANNERS.items():
        opts = [f"{f.name}={f.default!r}" for f in fields(cls)
                if f.init and f.name not in ("step", "sensor_range")]
        print(f"  {name:<10} {cls.reference}")
        if opts:
            print(f"  {'':<10} options: {', '.join(opts)}")
    print("scenarios:")
    for name, b in BUILTIN.items():
        print(f"  {name:<12} {b.description}")
    return 0


def _cmd_scenario(args) -> int:
    import yaml

    scen = _load(args)
    text = yaml.safe_dump(scen.to_dict(), sort_keys=False, default_flow_style=None, width=100)
    if args.export is None:
        print(text, end="")
        return 0
    parent = os.path.dirname(os.path.abspath(args.export))
    if not os.path.isdir(parent):
        raise UsageError(f"{args.export}: --export: directory {parent} does not exist")
    try:
        with open(args.export, "w", encoding="utf-8") as f:
            f.write(f"# exported by nspmr {__version__} from {scen.source or scen.name}\n")
            f.write(text)
    except OSError as e:
        raise UsageError(f"{args.export}: --export: cannot write: {e.strerror}") from None
    print(f"wrote {args.export}")
    return 0


def _cmd_reproduce(args) -> int:
    from nspmr.evaluation.reproduce import reproduce

    out = args.out
    if os.path.exists(out) and not os.path.isdir(out):
        raise UsageError(f"{out}: --out: exists and is not a directory")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise UsageError(f"{out}: --out: cannot create: {e.strerror}") from None
    if not os.access(out, os.W_OK):
        raise UsageError(f"{out}: --out: not writable")

    def progress(job, result):
        print(f"  {job.scenario:<8} {job.label:<22} {result.status.value:<12} "
              f"{result.path_length:>12,.2f} m", flush=True)

    print(f"reproducing the paper's comparison into {out}/ ...", flush=True)
    reproduce(out, workers=args.workers, progress=progress)
    print(f"wrote {out}/report.md, {out}/fig11.png, {out}/fig12.png, {out}/results.json")
    return 0


def _planner_specs(text: str) -> list[tuple[str, dict]]:
    """``name`` or ``name:key=value:key=value``, comma-separated."""
    out = []
    for spec in (p.strip() for p in text.split(",")):
        if not spec:
            continue
        name, *items = spec.split(":")
        _planner_names(name)
        opts = {}
        known = _planner_options(name)
        for item in items:
            key, value = _option(item)
            if key not in known:
                raise UsageError(f"--planners {spec}: {name} has no option {key} "
                                 f"(its options: {', '.join(known)})")
            opts[key] = value
        out.append((name, opts))
    if not out:
        raise UsageError("--planners: give at least one planner name")
    if len({json.dumps(c, sort_keys=True) for c in out}) < len(out):
        raise UsageError("--planners: the same configuration is given twice")
    return out


def _bench_options(items: list[str], planners: list[str]) -> dict[str, dict]:
    out: dict[str, dict] = {}
    for item in items:
        name, dot, rest = item.partition(".")
        if not dot or name not in PLANNERS:
            raise UsageError(f"--option {item}: expected PLANNER.KEY=VALUE with a known planner")
        if name not in planners:
            raise UsageError(f"--option {item}: {name} is not among --planners")
        key, value = _option(rest)
        known = _planner_options(name)
        if key not in known:
            raise UsageError(f"--option {item}: {name} has no option {key} "
                             f"(its options: {', '.join(known)})")
        out.setdefault(name, {})[key] = value
    return out


def _cmd_bench(args) -> int:
    from nspmr.evaluation import bench as b

    configs = _planner_specs(args.planners)
    planners = [name for name, _ in configs]
    options = _bench_options(args.option, planners)
    configs = [(name, {**options.get(name, {}), **inline}) for name, inline in configs]
    noises: list[dict | None] = [None]
    if args.noise:
        from nspmr.sim.noise import parse_noise
        noises = []
        for spec in args.noise:
            n = parse_noise(spec, spec, "--noise")
            noises.append({k: v for k, v in n.to_dict().items() if v} or None)
    ranges: list[float | None] = [None]
    if args.sensor_range:
        try:
            ranges = [_positive_float("--sensor-range")(v) for v in args.sensor_range.split(",")]
        except argparse.ArgumentTypeError as e:
            raise UsageError(f"--sensor-range: {e}") from None
    if len(args.map) != len(args.scen):
        raise UsageError(f"--map and --scen go in pairs: got {len(args.map)} maps and "
                         f"{len(args.scen)} scenario files")
    worlds = []
    for mp, sc in zip(args.map, args.scen):
        worlds += b.movingai_tasks(mp, sc, args.limit)
    for sc in args.scenario:
        worlds += b.scenario_tasks(sc)
    for su in args.suite:
        worlds += b.suite_tasks(su)
    if not worlds:
        raise UsageError("nothing to run: give --map/--scen, --scenario or --suite")
    tasks = b.make_tasks(worlds, configs, ranges, args.max_steps, noises, args.seeds)
    from nspmr.planners import make_planner
    for name, opts in configs:               # fail fast on a bad option value
        try:
            make_planner(name, **opts)
        except (TypeError, ValueError) as e:
            raise UsageError(f"--planners/--option: {name}: {e}") from None
    store = b.Store(args.db)                 # check the database before any work
    store.conn.close()
    print(f"bench {args.name}: {b.task_summary(tasks)} -> {args.db}", flush=True)
    counts = b.bench(args.db, tasks, name=args.name, workers=args.workers, dask=args.dask,
                     command="nspmr " + " ".join(sys.argv[1:]), progress=not args.no_progress)
    print(f"done: {counts['ran']} run now, {counts['skipped']} already stored, "
          f"{counts['total']} in all")
    return 0


def _cmd_report(args) -> int:
    from nspmr.evaluation import report as rp

    groups = rp.load_groups(args.db)
    text = rp.pivot(groups) if args.pivot else rp.table(groups)
    print(text)
    if args.csv:
        n = rp.write_csv(args.db, args.csv)
        print(f"wrote {n} rows to {args.csv}")
    if args.out:
        try:
            os.makedirs(args.out, exist_ok=True)
        except OSError as e:
            raise UsageError(f"{args.out}: --out: cannot create: {e.strerror}") from None
        with open(os.path.join(args.out, "report.md"), "w", encoding="utf-8") as f:
            f.write(f"# nspmr report of {os.path.basename(args.db)}\n\n{text}\n")
        for path in rp.plots(groups, args.out):
            print(f"wrote {path}")
    return 0


COMMANDS = {"run": _cmd_run, "bench": _cmd_bench, "report": _cmd_report, "compare": _cmd_compare, "optimal": _cmd_optimal,
            "scenario": _cmd_scenario, "reproduce": _cmd_reproduce, "list": _cmd_list}


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        return COMMANDS[args.command](args)
    except (UsageError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
