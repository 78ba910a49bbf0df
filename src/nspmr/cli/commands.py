"""The ``nspmr`` commands: each turns parsed arguments into calls on the API and prints."""

from __future__ import annotations

import json
import math
import os
import sys

from nspmr._version import __version__
from nspmr.api import simulate
from nspmr.cli.parser import UsageError, _configs, _load
from nspmr.evaluation.metrics import SHARP_TURN_DEG, path_metrics
from nspmr.planners import PlannerConfig
from nspmr.scenarios.spec import Scenario
from nspmr.sim.result import Result


def _note(args, text: str) -> None:
    """A note on stderr (``wrote FILE``), unless ``-q``."""
    if not getattr(args, "quiet", 0):
        print(text, file=sys.stderr)


def _check_output_file(path: str, flag: str) -> None:
    """An output file we can write, checked before any work (see :mod:`nspmr.core.output`)."""
    from nspmr.core.output import check_target

    check_target(path, flag)


def _check_plot_path(path: str | None) -> None:
    if path is None:
        return
    from matplotlib.backend_bases import FigureCanvasBase

    _check_output_file(path, "--plot")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    supported = FigureCanvasBase.get_supported_filetypes()
    if ext not in supported:
        raise UsageError(f"{path}: --plot: unknown image extension {('.' + ext) if ext else '(none)'}"
                         f" (use one of: {', '.join('.' + e for e in sorted(supported))})")


def _noise(args):
    if args.noise is None:
        return None
    from nspmr.sim.noise import parse_noise
    return parse_noise(args.noise, args.noise, "--noise")


def _check_animation_path(path: str | None) -> None:
    if path is not None:
        from nspmr.viz.animate import check_path
        _check_output_file(path, "--animate")
        check_path(path)


def _animate(args, scen: Scenario, results: list[Result]) -> None:
    from nspmr.viz.animate import animate

    frames = animate(args.animate, scen.with_overrides(step=args.step,
                                                       sensor_range=args.sensor_range), results,
                     max_frames=max(2, args.frames))
    _note(args, f"wrote {args.animate} ({frames} frames)")


def _simulate(scen: Scenario, config: PlannerConfig, args) -> Result:
    """One run; the options of a ``NAME:KEY=VALUE`` spec win over the ``--option`` ones."""
    noise = _noise(args)
    full = config.with_text_options(args.option, "--option") if args.option else config
    kw = dict(sensor_range=args.sensor_range, step=args.step, max_steps=args.max_steps,
              noise=noise, goal_tolerance=args.goal_tolerance, timeout=args.timeout)
    if args.timeout is None:
        r = simulate(scen, full, **kw)
    else:
        from nspmr.cli.outside import simulate_bounded

        r = simulate_bounded(scen, full, kw, args.timeout)
    if config.options:
        r.planner = config.label()
    return r


def _body(scen: Scenario, args) -> Scenario:
    """The scenario with ``--radius`` applied (a start or goal too near an obstacle is refused)."""
    if getattr(args, "radius", None) is None:
        return scen
    return scen.with_overrides(radius=args.radius)


def _print_provenance(r: Result, scen: Scenario) -> None:
    """The last lines of a run's summary: the sensor, the robot's body, the planner's note."""
    print(f"  sensor        {r.sensor.rays} rays, range {r.sensor.range:g} m")
    if scen.robot.radius > 0:
        print(f"  robot radius  {scen.robot.radius:g} m (obstacles grown by it)")
    if r.message:
        print(f"  note          {r.message}")


def _fmt(x: float | None, digits: int = 2) -> str:
    return f"{x:.{digits}f}" if x is not None and math.isfinite(x) else "-"


def _print_quality(m) -> None:
    """The path's clearance and smoothness (nspmr.evaluation.metrics), two lines."""
    if m.clearance_min_m is None:
        print("  clearance     - (no obstacle and no bounds)")
    else:
        print(f"  clearance     min {m.clearance_min_m:.3f} m, mean {m.clearance_mean_m:.3f} m "
              "(the centre's distance to the true obstacles)")
    print(f"  smoothness    {_fmt(m.heading_change_per_m, 3)} rad/m of heading change, "
          f"{m.sharp_turns} turn{'' if m.sharp_turns == 1 else 's'} sharper than "
          f"{SHARP_TURN_DEG:g} degrees")


def _optimum_kind(scen: Scenario, opt) -> str:
    """How the reference optimum ``opt`` of ``scen`` was computed, in a few words: the
    optimum's own ``method``, so the label cannot disagree with what was computed."""
    kind = opt.method
    if scen.robot.radius > 0:
        kind += (f", over the cells inflated by the robot radius {scen.robot.radius:g} m"
                 if scen.grid is not None else
                 f", among obstacles grown by the robot radius {scen.robot.radius:g} m")
    if scen.dynamic_obstacles:
        kind += ", moving obstacles left out"
    return kind


def _optimum(scen: Scenario, args):
    """The reference optimum (the denominator of length ÷ optimum) within its budget, or
    within ``--timeout`` when that is shorter."""
    from nspmr.core.limits import OPTIMUM_BUDGET_S
    from nspmr.evaluation.optimum import shortest_path
    timeout = getattr(args, "timeout", None)
    return shortest_path(scen, OPTIMUM_BUDGET_S if timeout is None
                         else min(timeout, OPTIMUM_BUDGET_S))


def _cmd_run(args) -> int:
    names = _configs(args.planner, "--planner")
    if len(names) != 1:
        raise UsageError("--planner: give one planner name (use 'nspmr compare' for several)")
    _check_plot_path(args.plot)
    _check_animation_path(args.animate)
    scen = _body(_load(args), args)
    r = _simulate(scen, names[0], args)
    if args.animate:
        _animate(args, scen, [r])
    opt = _optimum(scen, args)
    if args.plot:
        from nspmr.viz.plots import save_runs
        save_runs(args.plot, scen.with_overrides(step=args.step, sensor_range=args.sensor_range),
                  [r], optimum=opt.points if opt.reachable else None)
        _note(args, f"wrote {args.plot}")
    quality = path_metrics(scen, r)
    if args.json:
        d = r.to_dict()
        d["optimal_length"] = opt.length if opt.reachable else None
        d.update(quality.row())
        if not opt.computed:
            d["optimum_not_computed"] = opt.reason
        print(json.dumps(d))
    else:
        print(f"{r.planner} on {r.scenario}: {r.status}")
        print(f"  path length   {r.path_length:.3f} m")
        if opt.reachable:
            ratio = (f", this path {opt.ratio(r.path_length):.3f} x" if r.reached
                     and opt.length > 0 else "")
            print(f"  optimum       {opt.length:.3f} m ({_optimum_kind(scen, opt)}){ratio}")
        elif not opt.computed:
            print(f"  optimum       not computed: {opt.reason}")
        else:
            print(f"  optimum       none: the goal cannot be reached ({_optimum_kind(scen, opt)})")
        print(f"  travel time   {r.travel_time_s:.3f} s at {r.speed:g} m/s")
        _print_quality(quality)
        print(f"  steps         {r.steps}")
        print(f"  planning time {r.planning_time_s:.4f} s")
        _print_provenance(r, scen)
    return 0


def _cmd_compare(args) -> int:
    specs = _configs(args.planners)
    _check_plot_path(args.plot)
    _check_animation_path(args.animate)
    scen = _body(_load(args), args)
    results = [_simulate(scen, c, args) for c in specs]
    if args.animate:
        _animate(args, scen, results)
    opt = _optimum(scen, args)
    if args.plot:
        from nspmr.viz.plots import save_runs
        save_runs(args.plot, scen.with_overrides(step=args.step, sensor_range=args.sensor_range),
                  results, optimum=opt.points if opt.reachable else None)
        _note(args, f"wrote {args.plot}")
    quality = [path_metrics(scen, r) for r in results]
    if args.json:
        out = []
        for r, m in zip(results, quality):
            d = r.to_dict()
            d["optimal_length"] = opt.length if opt.reachable else None
            d.update(m.row())
            if not opt.computed:
                d["optimum_not_computed"] = opt.reason
            out.append(d)
        print(json.dumps(out))
        return 0
    if opt.computed:
        print(f"{scen.name}: shortest path {_fmt(opt.length)} m ({_optimum_kind(scen, opt)})")
    else:
        print(f"{scen.name}: shortest path not computed: {opt.reason}")
    width = max(10, *(len(r.planner) for r in results))
    header = (f"{'planner':<{width}} {'status':<12} {'length (m)':>11} {'/ optimum':>10} "
              f"{'time (s)':>9} {'clear min':>10} {'clear mean':>11} {'turn/m':>7} "
              f"{'sharp':>6} {'steps':>8} {'planning (s)':>13}")
    print(header)
    print("-" * len(header))
    for r, m in zip(results, quality):
        ratio = opt.ratio(r.path_length)
        print(f"{r.planner:<{width}} {r.status.value:<12} {r.path_length:>11.2f} {_fmt(ratio, 3):>10} "
              f"{r.travel_time_s:>9.2f} {_fmt(m.clearance_min_m, 3):>10} "
              f"{_fmt(m.clearance_mean_m, 3):>11} {_fmt(m.heading_change_per_m, 2):>7} "
              f"{m.sharp_turns:>6d} {r.steps:>8d} {r.planning_time_s:>13.4f}")
    print(f"clear: the path's distance to the true obstacles (m); turn/m: heading change "
          f"(rad/m); sharp: turns over {SHARP_TURN_DEG:g} degrees")
    return 0


def _cmd_optimal(args) -> int:
    scen = _body(_load(args), args)
    sp = _optimum(scen, args)
    octile = _octile(scen)
    if args.json:
        d = {"scenario": scen.name, **sp.to_dict()}
        if octile is not None:
            d["octile_length"] = octile.length if octile.reachable else None
        print(json.dumps(d))
    elif sp.reachable:
        print(f"{scen.name}: {sp.length:.4f} m ({_optimum_kind(scen, sp)}), "
              f"{len(sp.points)} waypoints:")
        for x, y in sp.points:
            print(f"  {x:g} {y:g}")
    elif not sp.computed:
        print(f"{scen.name}: not computed: {sp.reason}")
    else:
        print(f"{scen.name}: the goal cannot be reached ({_optimum_kind(scen, sp)})")
    if octile is not None and not args.json:
        value = (f"{octile.length:.4f} m" if octile.reachable else
                 "none (no 8-connected path)" if octile.computed else
                 f"not computed: {octile.reason}")
        print(f"  octile length {value} (MovingAI's 8-connected optimum, between the cells' "
              f"centres)")
    return 0


#: the largest grid whose octile length ``nspmr optimal`` prints (a pure-Python A*)
OCTILE_MAX_CELLS = 1_000_000


def _octile(scen: Scenario):
    """The MovingAI octile path of a grid scenario (None for polygons), over the inflated
    cells for a robot with a radius, within the optimum's budget."""
    import time

    from nspmr.core.limits import OPTIMUM_BUDGET_S
    from nspmr.evaluation.optimum import OCTILE_ASTAR, not_computed, octile_path
    if scen.grid is None:
        return None
    if scen.grid.blocked.size > OCTILE_MAX_CELLS:
        return not_computed(f"{scen.grid.blocked.size:,} cells, more than the "
                            f"{OCTILE_MAX_CELLS:,} of the octile search", OCTILE_ASTAR)
    grid = scen.grid
    if scen.robot.radius > 0:
        from nspmr.world.configspace import inflate_grid
        grid = inflate_grid(grid, scen.robot.radius)
    return octile_path(grid, scen.start, scen.goal, time.perf_counter() + OPTIMUM_BUDGET_S)


def _cmd_scenario(args) -> int:
    import yaml

    scen = _load(args)
    text = yaml.safe_dump(scen.to_dict(), sort_keys=False, default_flow_style=None, width=100)
    if args.export is None:
        print(text, end="")
        return 0
    from nspmr.core.output import write_text

    _check_output_file(args.export, "--export")
    write_text(args.export, "--export",
               f"# exported by nspmr {__version__} from {scen.source or scen.name}\n{text}")
    print(f"wrote {args.export}")
    return 0


def _cmd_reproduce(args) -> int:
    from nspmr.core.output import check_folder
    from nspmr.evaluation.reproduce import reproduce

    out = args.out
    check_folder(out, "--out")

    def progress(job, result):
        print(f"  {job.scenario:<8} {job.label:<22} {result.status.value:<12} "
              f"{result.path_length:>12,.2f} m", flush=True)

    print(f"reproducing the paper's comparison into {out}/ ...", flush=True)
    reproduce(out, workers=args.workers, progress=progress)
    print(f"wrote {out}/report.md, {out}/fig11.png, {out}/fig12.png, {out}/results.json")
    return 0


def _cmd_report(args) -> int:
    from nspmr.evaluation import report as rp

    for path, flag in ((args.csv, "--csv"), (args.parquet, "--parquet"),
                       (args.ompl_log, "--ompl-log")):
        if path:
            _check_output_file(path, flag)
    if args.parquet:
        from nspmr.evaluation.frames import check_parquet
        check_parquet(args.parquet)
    if args.out:
        from nspmr.core.output import resolve

        real = resolve(args.out, "--out")
        if os.path.exists(real) and not os.path.isdir(real):
            raise UsageError(f"{args.out}: --out: exists and is not a directory")
    if args.paired:
        from nspmr.evaluation import paired as pr

        runs = pr.load_runs(args.db)
        for label in args.paired:
            if label not in runs:
                raise UsageError(f"--paired: no configuration {label!r} in {args.db} "
                                 f"(known: {', '.join(sorted(runs))})")
        a, b = args.paired
        print(pr.table(pr.compare(runs[a], runs[b]), a, b))
        return 0
    groups = rp.load_groups(args.db, args.name)
    if args.out:                    # before any output: a folder we can write
        from nspmr.core.output import check_folder

        check_folder(args.out, "--out")
    text = rp.pivot(groups) if args.pivot else rp.table(groups)
    print(text)
    for exp, cmds in rp.commands(args.db).items():
        if args.name in (None, exp):
            print(f"\nexperiment {exp} holds the tasks of {len(cmds)} commands (--extend):")
            for cmd in cmds:
                print(f"  {cmd}")
    if args.csv:
        n = rp.write_csv(args.db, args.csv, args.name)
        print(f"wrote {n} rows to {args.csv}")
    if args.parquet:
        from nspmr.evaluation.frames import write_parquet
        n = write_parquet(args.db, args.parquet, args.name)
        print(f"wrote {n} rows to {args.parquet}")
    if args.ompl_log:
        from nspmr.evaluation.ompl_log import write_ompl_log
        n = write_ompl_log(args.db, args.ompl_log, args.name)
        print(f"wrote {n} runs to {args.ompl_log} (an OMPL benchmark log)")
    if args.html:
        from nspmr.evaluation.html import write_html
        path = write_html(args.db, args.html, groups)
        print(f"wrote {path}")
    if args.out:
        from nspmr.core.output import write_text

        write_text(os.path.join(args.out, "report.md"), "--out",
                   f"# nspmr report of {os.path.basename(args.db)}\n\n{text}\n")
        for path in rp.plots(groups, args.out):
            print(f"wrote {path}")
    return 0


def _cmd_show(args) -> int:
    from nspmr.evaluation.bench import load_run

    _check_plot_path(args.plot)
    _check_animation_path(args.animate)
    r, scen = load_run(args.db, args.run_id)
    if args.animate:
        from nspmr.viz.animate import animate
        frames = animate(args.animate, scen, [r], max_frames=max(2, args.frames))
        _note(args, f"wrote {args.animate} ({frames} frames)")
    if args.plot:
        from nspmr.viz.plots import save_runs
        opt = _optimum(scen, args)      # drawn as 'nspmr run --plot' draws it
        save_runs(args.plot, scen, [r], optimum=opt.points if opt.reachable else None)
        _note(args, f"wrote {args.plot}")
    quality = path_metrics(scen, r)     # from the stored (whole) trajectory, as 'run' does
    if args.json:
        d = r.to_dict()
        d["run_id"] = args.run_id
        d.update(quality.row())
        print(json.dumps(d))
    else:
        print(f"run {args.run_id}: {r.planner} on {r.scenario}: {r.status}")
        print(f"  path length   {r.path_length:.3f} m")
        if r.travel_time_s is not None:
            print(f"  travel time   {r.travel_time_s:.3f} s at {r.speed:g} m/s")
        _print_quality(quality)
        print(f"  steps         {r.steps} ({len(r.trajectory)} points stored)")
        _print_provenance(r, scen)
    return 0


def _cmd_completion(args) -> int:
    from nspmr.cli.completion import bash_script
    from nspmr.cli.parser import build_parser

    print(bash_script(build_parser()), end="")
    return 0


def _cmd_bench(args) -> int:
    from nspmr.cli.bench_command import run

    return run(args)


def _cmd_list(args) -> int:
    from nspmr.cli.listing import list_json, list_text

    print(json.dumps(list_json()) if args.json else list_text())
    return 0


COMMANDS = {"run": _cmd_run, "bench": _cmd_bench, "report": _cmd_report,
            "compare": _cmd_compare, "optimal": _cmd_optimal, "scenario": _cmd_scenario,
            "reproduce": _cmd_reproduce, "list": _cmd_list, "show": _cmd_show,
            "completion": _cmd_completion}

