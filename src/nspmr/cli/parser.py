"""The ``nspmr`` argument parser: commands, flags, their types and their ``--help``."""

from __future__ import annotations

import argparse
import sys
import textwrap
from typing import TYPE_CHECKING, NoReturn

from nspmr._version import __version__
from nspmr.cli.values import (
    _frames_int,
    _length,
    _limit_int,
    _nonneg_float,
    _option,
    _point_arg,
    _positive_float,
    _row_int,
    _run_id_int,
    _seeds_int,
    _steps_int,
    _timeout,
    _workers_int,
)
from nspmr.planners import PLANNERS, PlannerConfig

if TYPE_CHECKING:
    from nspmr.scenarios.spec import Scenario


#: the ``--help`` epilog of ``run``, ``compare`` and ``bench``: every status, one line each
STATUSES_EPILOG = """\
statuses (how a run stopped; see docs/statuses.md):
  reached         within the goal tolerance
  unreachable     the planner's verdict, by the rule its source defines
  gave_up         the planner stopped on a heuristic that proves nothing
  step_limit      the --max-steps bound was hit
  timeout         the --timeout wall-clock bound was hit
  collision       a move would have touched an obstacle
  invalid_action  the planner asked for a move that is not a legal move
  error           the planner raised an exception or broke its own invariant
  lost            with odometry noise: stopped where it wrongly believed the goal was"""


class UsageError(Exception):
    """Bad command-line input: printed as one ``error:`` line, exit 2."""


#: flags whose value may start with a minus sign: X,Y points (``--start -4,-4``)
POINT_FLAGS = ("--start", "--goal")


def join_negative_points(argv: list[str]) -> list[str]:
    """``--start -4,-4`` as ``--start=-4,-4``: argparse would take ``-4,-4`` for a flag.

    Only a value that follows a point flag, starts with ``-`` and holds a comma is
    joined, so every other argument is read as before.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok in POINT_FLAGS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and "," in argv[i + 1]:
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Help that never cuts a word at a hyphen (``dstar-`` / ``lite``) or inside a word.

    A one-line description is wrapped to the terminal; a text of several lines
    (the statuses epilog) is printed as written.
    """

    def _split_lines(self, text: str, width: int) -> list[str]:
        text = " ".join(text.split())
        return textwrap.wrap(text, width, break_on_hyphens=False, break_long_words=False) or [""]

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        if "\n" in text.strip():
            return super()._fill_text(text, width, indent)
        return textwrap.fill(" ".join(text.split()), width, initial_indent=indent,
                             subsequent_indent=indent, break_on_hyphens=False,
                             break_long_words=False)


def _verbosity(p: argparse.ArgumentParser, sub: bool) -> None:
    """``-v``/``-q``, before the command (``nspmr -v run``) or after it (``nspmr run -v``)."""
    pre = "sub_" if sub else ""
    g = p.add_mutually_exclusive_group()
    g.add_argument("-v", "--verbose", action="count", default=0, dest=pre + "verbose",
                   help="say more on stderr (-v what runs, -vv every detail)")
    g.add_argument("-q", "--quiet", action="count", default=0, dest=pre + "quiet",
                   help="only errors on stderr: no progress bar, no notes")


class _Parser(argparse.ArgumentParser):
    def __init__(self, *a, **k) -> None:
        k.setdefault("formatter_class", _Formatter)
        super().__init__(*a, **k)

    def error(self, message: str) -> NoReturn:  # one line, exit 2
        raise UsageError(f"{message} (see '{self.prog} --help')")

    def parse_known_args(self, args=None, namespace=None):
        args = sys.argv[1:] if args is None else list(args)
        return super().parse_known_args(join_negative_points(args), namespace)


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="a built-in scenario name (see 'nspmr list'), a scenario "
                   "YAML file, or a map: MovingAI .map, ROS map_server .yaml, .png/.pgm image")
    p.add_argument("--start", type=_point_arg("--start"), metavar="X,Y",
                   help="start: a MovingAI cell (x, y from the top) on a .map, metres otherwise")
    p.add_argument("--goal", type=_point_arg("--goal"), metavar="X,Y", help="goal, like --start")
    p.add_argument("--scen", metavar="FILE.scen", help="a MovingAI scenario file (with --row)")
    p.add_argument("--row", type=_row_int, metavar="K",
                   help="0-based row of --scen, counted after the version line")
    p.add_argument("--resolution", type=_length("--resolution"), metavar="M",
                   help="metres per pixel of a .png/.pgm map")
    p.add_argument("--unknown", choices=("blocked", "free"),
                   help="what a ROS map's unknown cells are (default: free, as nav2's "
                   "track_unknown_space: false)")


def _load(args) -> Scenario:
    from nspmr.api import load_scenario

    return load_scenario(args.scenario, start=args.start, goal=args.goal, scen=args.scen,
                         row=args.row, resolution=args.resolution,
                         unknown=getattr(args, "unknown", None))


def _add_run_args(p: argparse.ArgumentParser) -> None:
    _add_scenario_args(p)
    p.add_argument("--sensor-range", type=_length("--sensor-range"), metavar="D",
                   help="range d of every ray in metres (default: the scenario's)")
    p.add_argument("--step", type=_length("--step"), metavar="DELTA",
                   help="robot length delta in metres; NSPMR's lattice pitch is delta/2 "
                        "(default: the scenario's)")
    p.add_argument("--max-steps", type=_steps_int, metavar="N",
                   help="safety bound on steps, at most 10^9 (default: 16 per lattice point "
                        "of the world's extent, plus 10,000, at most 5,000,000)")
    p.add_argument("--option", "-o", type=_option, action="append", default=[],
                   metavar="KEY=VALUE",
                   help="a planner option, e.g. -o standoff=0.25 or -o rule_ii=false "
                        "(repeatable; see 'nspmr list')")
    p.add_argument("--noise", metavar="K=V[,K=V...]",
                   help="sensor and odometry noise, e.g. range_sigma=0.05,dropout=0.01,"
                   "heading_sigma=1,scale_sigma=0.01,seed=3 (default: the scenario's)")
    p.add_argument("--radius", type=_nonneg_float("--radius"), metavar="R",
                   help="the robot's radius in metres (nav2's robot_radius; e.g. 0.105 for a "
                   "TurtleBot3 Burger): obstacles grow by R, so every planner keeps its body "
                   "clear (default: the scenario's robot.radius, 0 for a point)")
    p.add_argument("--timeout", type=_timeout("--timeout"), metavar="SECONDS",
                   help="wall-clock bound of each run, at most 10^6 s; a run that passes it "
                   "stops with status timeout (default: none)")
    p.add_argument("--goal-tolerance", type=_positive_float("--goal-tolerance"), metavar="M",
                   help="how near the goal counts as reached (default 1e-6 m; 0.25 m with "
                   "odometry noise)")
    _add_animation_args(p)
    _switch(p, "--json", "print JSON on stdout instead of text")


def _add_animation_args(p: argparse.ArgumentParser) -> None:
    """``--animate`` and ``--frames`` (run, compare, show: one animation code)."""
    p.add_argument("--animate", metavar="FILE.gif",
                   help="write an animation (.gif, or .mp4 where ffmpeg is installed)")
    p.add_argument("--frames", type=_frames_int, default=200, metavar="N",
                   help="at most N animation frames (default 200, at most 10,000); long runs "
                   "are thinned")


def _switch(p: argparse.ArgumentParser, flag: str, help: str) -> None:
    """An on/off flag (``store_true``)."""
    p.add_argument(flag, action="store_true", help=help)


def _add_db_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("db", metavar="DB", help="a database written by 'nspmr bench'")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="nspmr", description=(
        "Local planners for a mobile robot in an unknown 2D world: NSPMR (Nguyen & Le) and "
        "the Bug family. The robot knows only its position, the goal and its range sensors."))
    parser.add_argument("--version", action="version", version=f"nspmr {__version__}")
    _verbosity(parser, sub=False)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("run", help="run one planner on one scenario",
                       description="Run one planner on one scenario and report how it stopped "
                       "(its status, listed below).", epilog=STATUSES_EPILOG,
                       formatter_class=_Formatter)
    _add_run_args(p)
    p.add_argument("--planner", "-p", default="nspmr",
                   help=f"planner name: {', '.join(PLANNERS)} (default: nspmr)")
    p.add_argument("--plot", metavar="FILE.png", help="save a plot of the run")

    p = sub.add_parser("compare", help="run several planners on one scenario (Fig. 11, Table 5)",
                       description="Run several planners on one scenario, print a table of "
                       "path lengths beside the true shortest path, and optionally overlay "
                       "the trajectories like the paper's Fig. 11.", epilog=STATUSES_EPILOG,
                       formatter_class=_Formatter)
    _add_run_args(p)
    p.add_argument("--planners", "-p", default=",".join(PLANNERS),
                   help="comma-separated planners, each NAME or NAME:KEY=VALUE:KEY=VALUE, e.g. "
                   f"nspmr,nspmr:forget_after=5:caution=0.3 (default: all, {', '.join(PLANNERS)})")
    p.add_argument("--plot", metavar="FILE.png", help="save the overlaid trajectories")

    p = sub.add_parser("optimal", help="the true shortest path length of a scenario",
                       description="Print the reference optimum, the denominator of length ÷ "
                       "optimum: the exact shortest start-goal path among the scenario's "
                       "polygons (visibility graph, zero clearance), or on a grid map the exact "
                       "any-angle shortest path among the blocked cells (visibility graph over "
                       "their corners), with the MovingAI octile length (8-connected A*, no "
                       "corner cutting) beside it.  A world beyond the optimum's budget gets "
                       "'not computed' and the reason.")
    _add_scenario_args(p)
    p.add_argument("--radius", type=_nonneg_float("--radius"), metavar="R",
                   help="the robot's radius in metres, as for 'run': the optimum of the disc, "
                   "among obstacles grown by R (or over the cells inflated by R)")
    _switch(p, "--json", "print JSON on stdout")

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
    p.add_argument("--workers", type=_workers_int, metavar="N",
                   help="worker processes, at most 1,024 (default: one per core)")

    p = sub.add_parser("bench", help="a benchmark sweep stored in SQLite (resumable)",
                       description="Run planners over maps and scenario files, built-in or "
                       "YAML scenarios and generated suites, at one or more sensor ranges, and "
                       "store every run in an SQLite database (experiments, planner_configs, "
                       "runs; schema version 2, a 0.1 database is migrated). Runs are stored "
                       "per experiment (--name) as they finish; started again with the same "
                       "--name, a sweep skips what that experiment holds. Tasks are claimed "
                       "before they run, so two sweeps on one database share the work. Local "
                       "worker processes (which exit with this process) by default, or a Dask "
                       "cluster. See docs/benchmarks.md.",
                       epilog=STATUSES_EPILOG,
                       formatter_class=_Formatter)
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
                   f"a configuration, e.g. nspmr,nspmr:forget_after=5 (default: all, "
                   f"{', '.join(PLANNERS)})")
    p.add_argument("--noise", action="append", default=[], metavar="K=V[,K=V...]",
                   help="a noise level to sweep (repeatable), e.g. range_sigma=0.05,dropout=0.01 "
                   "or heading_sigma=2,scale_sigma=0.02; keys: range_sigma, dropout, "
                   "heading_sigma, scale_sigma, seed")
    p.add_argument("--seeds", type=_seeds_int, default=1, metavar="N",
                   help="repeat every noisy run with N noise seeds (default 1, at most 10,000)")
    p.add_argument("--option", "-o", action="append", default=[], metavar="PLANNER.KEY=VALUE",
                   help="a planner option, e.g. -o bug2.standoff=0.2 (repeatable)")
    p.add_argument("--sensor-range", metavar="D[,D...]",
                   help="sensor ranges in metres to sweep (default: each world's own)")
    p.add_argument("--radius", metavar="R[,R...]",
                   help="robot radii in metres to sweep (a round body: obstacles grow by R; "
                   "default: each world's own)")
    _switch(p, "--no-trajectories",
            "do not store each run's trajectory and events (stored by default, "
            "for 'nspmr show' and 'report --html')")
    p.add_argument("--limit", type=_limit_int, metavar="N",
                   help="take N rows spread evenly over each .scen file (every k-th row)")
    p.add_argument("--max-steps", type=_steps_int, metavar="N",
                   help="safety bound per run, at most 10^9")
    p.add_argument("--db", required=True, metavar="FILE.sqlite", help="the results database")
    p.add_argument("--name", default="bench", help="experiment name (default: bench). "
                   "Experiments are separate: runs are stored per experiment, and another name "
                   "runs everything again. Started again with the same name, a sweep resumes "
                   "that experiment (it keeps its first command and records the resume), "
                   "and two sweeps of one name on one database share the work")
    p.add_argument("--timeout", type=_timeout("--timeout"), metavar="SECONDS",
                   help="wall-clock bound of each run, at most 10^6 s; a run stopped by it is stored with status "
                   "'timeout', reported apart, and run again on resume")
    _switch(p, "--keep-timeouts",
            "on resume, keep the stored 'timeout' runs instead of running them again")
    _switch(p, "--extend",
            "add these tasks to an existing experiment that holds other tasks "
            "(refused without it); each command is recorded and 'report' lists them")
    _switch(p, "--rerun-changed",
            "run again the stored runs of a configuration made by another nspmr, "
            "planner version or planner source (refused without it: they would mix)")
    p.add_argument("--workers", type=_workers_int, metavar="N",
                   help="local worker processes, or Dask LocalCluster workers, at most 1,024 "
                   "(default: the cores; never more than the runs to make or the cores)")
    p.add_argument("--dask", metavar="ADDRESS|local",
                   help="run on a Dask distributed scheduler at ADDRESS, or 'local' for a "
                   "LocalCluster on this machine (needs the [dask] extra)")
    _switch(p, "--no-progress",
            "no progress bar (there is none either when stderr is not a terminal)")
    _switch(p, "--json",
            "print a JSON summary on stdout (counts, and the experiment's runs by "
            "status) instead of text")

    p = sub.add_parser("report", help="success rates and normalised lengths from a bench database",
                       description="Per planner configuration and map, and pooled over all "
                       "maps: success rate (goals reached, plus correct 'unreachable' verdicts "
                       "on worlds the reference planner labelled unreachable), median and 90th "
                       "percentile of path length / optimum over the successful runs, failures "
                       "by status, runs stopped by 'bench --timeout' in a column of their own, "
                       "and the median planning time per step. Every experiment of the "
                       "database (labelled EXPERIMENT/CONFIG when there are several), or one "
                       "with --name.")
    _add_db_arg(p)
    p.add_argument("--name", metavar="NAME", help="report only this experiment (default: all, "
                   "each labelled by its experiment when there are several)")
    p.add_argument("--out", metavar="DIR", help="write report.md, lengths.png and success.png here")
    p.add_argument("--csv", metavar="FILE", help="write one CSV row per run")
    p.add_argument("--parquet", metavar="FILE.parquet",
                   help="write one row per run to a Parquet file (needs pandas and pyarrow: "
                   "pip install 'nspmr[data]' pyarrow)")
    p.add_argument("--ompl-log", metavar="FILE.log",
                   help="write one experiment (--name, or the only one) as an OMPL benchmark "
                   "log, for OMPL's ompl_benchmark_statistics.py and Planner Arena")
    p.add_argument("--html", metavar="DIR",
                   help="write DIR/index.html: one self-contained page (no network needed) "
                   "with the tables, the figures, the runs filtered by map, planner and "
                   "status, and a viewer that draws the stored path of the run clicked")
    _switch(p, "--pivot",
            "one row per map, one column per planner: success rate / median "
            "length / optimum (a single run: its length / optimum, or its status)")
    p.add_argument("--paired", nargs=2, metavar=("A", "B"),
                   help="compare two planner configurations row by row: wins, ties (within "
                   "1 %%), losses per map and a bootstrap 95 %% interval of each median")

    p = sub.add_parser("show", help="draw a run stored by 'nspmr bench', without running it",
                       description="Print a stored run (from its trajectory in the bench "
                       "database) and draw it exactly as 'nspmr run --plot' draws it, or "
                       "animate it; the run ids are in 'nspmr report --csv' (run_id).")
    _add_db_arg(p)
    p.add_argument("run_id", type=_run_id_int, metavar="RUN_ID", help="the run's id")
    p.add_argument("--plot", metavar="FILE.png", help="save a plot of the run")
    _add_animation_args(p)
    _switch(p, "--json", "print the run as JSON")

    p = sub.add_parser("list", help="list the planners and the built-in scenarios",
                       description="List the planners (with their sources and options) and the "
                       "built-in scenarios.")
    _switch(p, "--json", "print JSON on stdout")

    p = sub.add_parser("completion", help="print a shell completion script",
                       description="Print the completion script of a shell. Enable it for "
                       "the current bash with: eval \"$(nspmr completion bash)\"; for good "
                       "with: nspmr completion bash > ~/.local/share/bash-completion/"
                       "completions/nspmr (see docs/cli.md).")
    p.add_argument("shell", choices=("bash",), help="the shell (bash; zsh reads it too with "
                   "bashcompinit)")
    for p in sub.choices.values():
        _verbosity(p, sub=True)
    return parser


def _configs(text: str, flag: str = "--planners") -> list[PlannerConfig]:
    """Comma-separated ``NAME`` or ``NAME:KEY=VALUE:...`` configurations, each checked."""
    out = [PlannerConfig.parse(spec, flag) for spec in text.split(",") if spec.strip()]
    if not out:
        raise UsageError(f"{flag}: give at least one planner name")
    if len(set(out)) < len(out):
        raise UsageError(f"{flag}: the same configuration is given twice")
    return out
