"""``nspmr reproduce``: the paper's comparison (Tables 4-6, Figs. 11-12), re-run.

Every number in the report comes from a run made here, except the paper's
own numbers, which are quoted from the paper and marked as such.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from dataclasses import dataclass

import shapely

from nspmr._version import __version__
from nspmr.api import load_scenario, simulate
from nspmr.core import output
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners import PLANNERS
from nspmr.sim.result import Result

#: Table 5 of the paper (m); the fuzzy approach of [19] is our ``fuzzy``
PAPER_TABLE5 = {"bug1": 97.1, "bug2": 45.71, "fuzzy": 45.6, "nspmr": 40.5}
PAPER_TABLE5_OTHERS = {"Approach [20]": 43.8}
#: Table 4 of the paper: the vertices of each path on scenario 1
PAPER_TABLE4 = {
    "bug1": [(0, 0), (5.6, 2), (5.6, 0.6), (7.8, 0.6), (7.8, 10.2), (5.4, 10.2), (5.4, 0.3),
             (8.2, 0.3), (8.2, 5.3), (18.5, 12.5), (18.5, 22.2), (21, 22.2), (21, 11.7),
             (18.5, 11.7), (18.5, 12.5), (18, 12.1), (18, 11.3), (21.5, 11.3), (21.5, 15.5),
             (25, 25)],
    "bug2": [(0, 0), (5.3, 5.3), (5.3, 10.3), (8, 10.3), (8, 8), (18.3, 18.3), (18.3, 22.3),
             (21, 22.3), (21, 21), (25, 25)],
    "nspmr": [(0, 0), (5.3, 5.3), (5.3, 10.3), (9.3, 14.3), (14.3, 14.3), (18.3, 18.3),
              (18.3, 22.3), (20.3, 24.3), (25, 25)],
}
PAPER_TABLE4_LENGTH = {"bug1": 97.1, "bug2": 45.7, "nspmr": 40.5}
#: Table 6 of the paper: NSPMR on the office world by sensor range, and PointBug
PAPER_TABLE6 = {"d < 2": 134.6, "d = 10": 96.8, "d > 20": 78.21,
                "PointBug, unlimited range": 82.5}
RANGES = (1.0, 1.5, 2.0, 5.0, 10.0, 20.0, 25.0)
#: rows that are not the paper's: marked as such in the report
NOT_IN_PAPER = {"nspmr-m": "ours: NSPMR with memory, not the paper's",
                "dstar-lite": "baseline, not in the paper",
                "field-dstar": "baseline, not in the paper"}
FIG12_RANGES = (1.5, 10.0, 25.0)


def paper_row_for_range(d: float) -> str | None:
    if d < 2:
        return "d < 2"
    if d == 10:
        return "d = 10"
    if d > 20:
        return "d > 20"
    return None


@dataclass(frozen=True)
class Job:
    scenario: str
    planner: str
    sensor_range: float | None = None
    options: tuple = ()
    label: str = ""


def run_job(job: Job) -> Result:
    return simulate(job.scenario, job.planner, sensor_range=job.sensor_range,
                    **dict(job.options))


def jobs(ranges: tuple[float, ...] = RANGES, planners=None) -> list[Job]:
    planners = list(PLANNERS) if planners is None else list(planners)
    out = [Job("paper-1", p, label=p) for p in planners]
    out += [Job("office", p, label=p) for p in planners if p != "nspmr"]
    out += [Job("office", "nspmr", d, label=f"nspmr d={d:g}") for d in ranges]
    if "pointbug" in planners:
        out.append(Job("office", "pointbug", options=(("unlimited", True),),
                       label="pointbug unlimited"))
    return out


@dataclass
class Outcome:
    job: Job
    result: Result
    optimum: float

    @property
    def ratio(self) -> float:
        return self.result.path_length / self.optimum if self.optimum > 0 else math.nan


def vertices(traj, tolerance: float = 0.05) -> list[tuple[float, float]]:
    """The turning points of a trajectory (Douglas-Peucker), as in the paper's Table 4."""
    if len(traj) < 3:
        return [tuple(p) for p in traj]
    line = shapely.LineString(traj).simplify(tolerance, preserve_topology=False)
    return [(round(x, 2), round(y, 2)) for x, y in line.coords]


def _fmt(x: float | None, digits: int = 2) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:,.{digits}f}"


def _result_row(o: Outcome, paper: float | None) -> str:
    r = o.result
    label = o.job.label
    if label in NOT_IN_PAPER:
        label = f"{label} ({NOT_IN_PAPER[label]})"
    return (f"| {label} | {r.status.value} | {_fmt(r.path_length)} | {_fmt(o.optimum)} "
            f"| {_fmt(o.ratio, 2)} | {_fmt(paper) if paper is not None else '-'} "
            f"| {r.steps:,} | {r.sensor.rays} x {r.sensor.range:g} m |")


HEADER = ("| run | status | length (m) | optimum (m) | ÷ optimum | paper (m) | steps | sensor |\n"
          "|---|---|---:|---:|---:|---:|---:|---|")


def report(outcomes: list[Outcome], seconds: float, workers: int) -> str:
    by = {(o.job.scenario, o.job.label): o for o in outcomes}
    lines = [
        "# NSPMR paper, re-run",
        "",
        f"Made by `nspmr reproduce` (nspmr {__version__}, Python {platform.python_version()}, "
        f"{workers} worker processes, {seconds:.1f} s). Every length below comes from a run "
        "made by that command; the *paper* column quotes the paper (Nguyen & Le), it was not "
        "measured here. The optimum is the exact shortest path among the polygons "
        "(`nspmr optimal`, visibility graph, zero clearance), so every ratio is at least 1.",
        "",
        "## Scenario 1 (Tables 4 and 5, Fig. 11)",
        "",
        HEADER,
    ]
    for p in PLANNERS:
        o = by.get(("paper-1", p))
        if o:
            lines.append(_result_row(o, PAPER_TABLE5.get(p)))
    for name, v in PAPER_TABLE5_OTHERS.items():
        lines.append(f"| {name} (not implemented) | - | - | - | - | {_fmt(v)} | - | - |")
    lines += ["", "### Table 4: the vertices of each path", "",
              "Our vertices are the trajectory simplified with a 0.05 m tolerance.", ""]
    for p, verts in PAPER_TABLE4.items():
        o = by.get(("paper-1", p))
        if not o:
            continue
        ours = vertices(o.result.trajectory)
        lines.append(f"* **{p}**, paper ({PAPER_TABLE4_LENGTH[p]} m): "
                     + ", ".join(f"({x:g}, {y:g})" for x, y in verts))
        shown = [f"({x}, {y})" for x, y in ours]
        if len(shown) > 40:
            shown = shown[:20] + ["(..., ...)"] + shown[-19:]
        lines.append(f"* **{p}**, ours ({o.result.path_length:.2f} m, {len(ours)} vertices): "
                     + ", ".join(shown))
    lines += ["", "## Scenario 2: the office world (Table 6, Fig. 12)", "",
              "The paper gives no coordinates for the office world of [18]; `office` is our "
              "reconstruction (see `nspmr.generate.office`), so the paper's numbers are a "
              "reference for scale, not a like-for-like comparison.", "",
              "### Table 6: NSPMR by sensor range", "", HEADER]
    for d in sorted({o.job.sensor_range for o in outcomes if o.job.sensor_range}):
        o = by.get(("office", f"nspmr d={d:g}"))
        if o:
            row = paper_row_for_range(d)
            lines.append(_result_row(o, PAPER_TABLE6.get(row) if row else None)
                         .replace(f"| nspmr d={d:g} |", f"| nspmr d = {d:g} m"
                                  + (f" (paper: {row})" if row else "") + " |"))
    o = by.get(("office", "pointbug unlimited"))
    if o:
        lines.append(_result_row(o, PAPER_TABLE6["PointBug, unlimited range"]))
    lines += ["", "### Every planner on the office world (scenario defaults, d = 1 m)", "",
              HEADER]
    for p in PLANNERS:
        label = "nspmr d=1" if p == "nspmr" else p   # the study's d = 1 m run
        o = by.get(("office", label))
        if o:
            lines.append(_result_row(o, None).replace("| nspmr d=1 |", "| nspmr |"))
    lines += ["", "## Where the runs contradict the paper", ""]
    lines += contradictions(by)
    lines.append("")
    return "\n".join(lines)


def contradictions(by: dict) -> list[str]:
    """Plain statements, each computed from the runs above."""
    out = []
    n = by.get(("paper-1", "nspmr"))
    if n and n.result.reached:
        shorter = [p for p in PLANNERS if p != "nspmr" and (("paper-1", p) in by)
                   and by[("paper-1", p)].result.reached
                   and by[("paper-1", p)].result.path_length < n.result.path_length]
        if shorter:
            out.append(f"* On scenario 1, NSPMR ({n.result.path_length:.2f} m) is not the "
                       f"shortest: {', '.join(shorter)} found shorter paths.")
        else:
            out.append(f"* On scenario 1, NSPMR ({n.result.path_length:.2f} m) is the shortest "
                       "of the planners run, as the paper says.")
    b1 = by.get(("paper-1", "bug1"))
    if b1:
        out.append(f"* Bug1 measures {b1.result.path_length:.2f} m against the paper's 97.1 m. "
                   "The paper's Table 4 path does not head for the goal from O and leaves OB1 "
                   "at (8.2, 5.3), not at OB1's point closest to the goal; from that closest "
                   "point the way to the goal clips OB2's corner, so a faithful Bug1 also goes "
                   "round OB2.")
    office = sorted((o for (scen, label), o in by.items()
                     if scen == "office" and label.startswith("nspmr d=")),
                    key=lambda o: o.job.sensor_range)
    if office:
        lengths = [o.result.path_length for o in office]
        monotone = all(b <= a + 1e-9 for a, b in zip(lengths, lengths[1:]))
        short, long_ = office[0], office[-1]
        out.append(f"* Table 6 says a longer range gives a shorter path (134.6 m for d < 2 down "
                   f"to 78.21 m for d > 20). Here NSPMR needs {short.result.path_length:,.1f} m "
                   f"at d = {short.job.sensor_range:g} m and {long_.result.path_length:,.1f} m "
                   f"at d = {long_.job.sensor_range:g} m"
                   + ("" if monotone else ", and the length does not fall steadily with range")
                   + ". Rules II and III make NSPMR a depth-first search of its lattice: it "
                   "leaves a dead-end room only after filling it, whatever the range, and with "
                   "a long range Eq. 3's 'open' directions (free for the whole range) vanish "
                   "indoors, so the robot moves on the 'passable' tier alone.")
    return out


def _slim(result: Result, max_points: int = 2000) -> dict:
    """A run for results.json: everything but a long trajectory, which is thinned."""
    d = result.to_dict(trajectory=False)
    traj = result.trajectory
    k = max(1, math.ceil(len(traj) / max_points))
    kept = traj[::k] if traj[-1] in traj[::k][-1:] else traj[::k] + [traj[-1]]
    d["trajectory"] = [[x, y] for x, y in kept]
    if k > 1:
        d["trajectory_note"] = (f"every {k}th of {len(traj)} points; `nspmr run` gives the "
                                "full trajectory")
    return d


def figures(outcomes: list[Outcome], out_dir: str) -> None:
    import matplotlib.pyplot as plt

    from nspmr.viz.plots import plot_runs

    by = {(o.job.scenario, o.job.label): o for o in outcomes}
    paper1 = load_scenario("paper-1")
    fig = plot_runs(paper1, [o.result for o in outcomes if o.job.scenario == "paper-1"],
                    title="Scenario 1 (the paper's Fig. 11), every planner",
                    optimum=shortest_path(paper1).points)
    output.save_figure(fig, os.path.join(out_dir, "fig11.png"), "--out", dpi=110,
                       bbox_inches="tight")
    plt.close(fig)
    office = load_scenario("office")
    office_best = shortest_path(office).points
    ranges = [d for d in FIG12_RANGES if ("office", f"nspmr d={d:g}") in by] or sorted(
        o.job.sensor_range for o in outcomes if o.job.sensor_range)[:3]
    wanted = [(f"NSPMR, d = {d:g} m", ("office", f"nspmr d={d:g}")) for d in ranges]
    wanted.append(("PointBug, unlimited range", ("office", "pointbug unlimited")))
    panels = [(title, by[key]) for title, key in wanted if key in by]
    fig, axes = plt.subplots(2, 2, figsize=(16, 11))
    for ax, (title, o) in zip(axes.ravel(), panels):
        plot_runs(office, [o.result], title=f"{title}: {o.result.path_length:,.1f} m "
                  f"({o.result.status.value})", ax=ax, optimum=office_best)
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    fig.suptitle("Office world (our reconstruction), the paper's Fig. 12")
    fig.tight_layout()
    output.save_figure(fig, os.path.join(out_dir, "fig12.png"), "--out", dpi=90,
                       bbox_inches="tight")
    plt.close(fig)


def _run_all(todo: list[Job], order: list[int], workers: int, progress) -> dict[int, Result]:
    """Every job on the bench's local worker processes (a worker that dies is replaced;
    its job's failure is raised here, naming the job)."""
    from nspmr.evaluation.bench.executors import LocalProcesses

    pool = LocalProcesses(workers)
    finished = False
    try:
        tickets = {pool.submit(run_job, todo[i]): i for i in order}
        results: dict[int, Result] = {}
        while len(results) < len(todo):
            for done in pool.wait():
                i = tickets[done.ticket]
                if done.failure is not None:
                    raise RuntimeError(f"reproduce: {todo[i].label} on {todo[i].scenario}: "
                                       f"{done.failure}")
                results[i] = done.value
                if progress:
                    progress(todo[i], results[i])
        finished = True
        return results
    finally:
        pool.close(cancel=not finished)


def reproduce(out_dir: str, workers: int | None = None, progress=None,
              ranges: tuple[float, ...] = RANGES, planners=None) -> list[Outcome]:
    """Run everything, write report.md, fig11.png, fig12.png and results.json in ``out_dir``.

    ``ranges`` are the sensor ranges of the NSPMR study on the office world
    (Table 6) and ``planners`` the planners compared (default: the full study,
    every registered planner).
    """
    output.check_folder(out_dir, "--out")
    from nspmr.evaluation.bench.executors import worker_count

    todo = jobs(ranges, planners)
    workers = worker_count(workers, len(todo))
    optimum = {name: shortest_path(load_scenario(name)).length for name in ("paper-1", "office")}
    t0 = time.perf_counter()
    # the longest runs first, so that the pool stays busy to the end
    order = sorted(range(len(todo)), key=lambda i: todo[i].scenario != "office")
    results = _run_all(todo, order, workers, progress)
    seconds = time.perf_counter() - t0
    outcomes = [Outcome(todo[i], results[i], optimum[todo[i].scenario])
                for i in range(len(todo))]
    output.write_text(os.path.join(out_dir, "report.md"), "--out",
                      report(outcomes, seconds, workers))
    output.write_text(os.path.join(out_dir, "results.json"), "--out", json.dumps(
        {"nspmr_version": __version__, "seconds": seconds, "workers": workers,
         "optimum": optimum, "paper": {"table5": PAPER_TABLE5, "table6": PAPER_TABLE6},
         "runs": [{"label": o.job.label, "sensor_range_override": o.job.sensor_range,
                   "optimal_length": o.optimum, **_slim(o.result)} for o in outcomes]}))
    figures(outcomes, out_dir)
    return outcomes
