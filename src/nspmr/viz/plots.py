"""Plots in the style of the paper's Fig. 11: obstacles, trajectories, hit and leave points.

The start is marked "O" and the goal "S", the paper's letters; the legend
says so ("start (O)", "goal (S)").  Hit and leave points are drawn in the
colour of the run they belong to, with one neutral legend entry per kind.
A plot is framed on what matters: the scenario's bounds or obstacles, or on
a grid map the bounding box of its free cells (a ROS map is often a small
arena in a large unknown image), always with the start, the goal and the
trajectories, plus a margin.

Functions return a matplotlib figure and show nothing; :func:`save_runs`
writes the file without pyplot, so no backend is chosen or changed here.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patches import Rectangle

from nspmr.core import output
from nspmr.core.cells import plain
from nspmr.core.observation import Point
from nspmr.scenarios.spec import Scenario
from nspmr.sim.result import Result

COLORS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown",
          "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]
EVENT_MARKERS = {"hit": ("x", "hit point"), "leave": ("o", "leave point"),
                 "collision": ("*", "collision")}
#: margin around what a plot is framed on, as a fraction of its larger side
MARGIN = 0.05


def frame(scenario: Scenario, results: Sequence[Result] = ()) -> tuple[float, float, float, float]:
    """The box a plot of ``scenario`` shows, margin included.

    A grid map is framed on its known free cells (a ROS map's unknown
    surroundings, free or blocked, and a MovingAI map's solid border are left out); anything else on its
    bounds, or its obstacles.  The start, the goal and every trajectory are
    always inside.

    Parameters
    ----------
    scenario : Scenario
        The world.
    results : sequence of Result
        Runs whose trajectories must be inside.

    Returns
    -------
    (float, float, float, float)
        (xmin, ymin, xmax, ymax) in metres.
    """
    if scenario.grid is not None:
        g = scenario.grid
        known = ~g.blocked if g.unknown is None else ~g.blocked & ~g.unknown
        rows, cols = np.nonzero(known)
        if len(rows):
            x0 = g.origin[0] + (cols.min() - 1) * g.resolution
            x1 = g.origin[0] + (cols.max() + 2) * g.resolution
            y0 = g.origin[1] + (rows.min() - 1) * g.resolution
            y1 = g.origin[1] + (rows.max() + 2) * g.resolution
        else:
            (x0, y0), (x1, y1) = g.bounds()
        (bx0, by0), (bx1, by1) = g.bounds()
        x0, y0, x1, y1 = max(x0, bx0), max(y0, by0), min(x1, bx1), min(y1, by1)
    else:
        x0, y0, x1, y1 = scenario.extent()
    xs = [x0, x1, scenario.start[0], scenario.goal[0]]
    ys = [y0, y1, scenario.start[1], scenario.goal[1]]
    for r in results:
        if r.trajectory:
            t = np.asarray(r.trajectory, dtype=float)
            xs += [float(t[:, 0].min()), float(t[:, 0].max())]
            ys += [float(t[:, 1].min()), float(t[:, 1].max())]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    pad = MARGIN * max(x1 - x0, y1 - y0, 1e-9)
    if scenario.grid is None:
        pad = max(pad, 0.05)
    return x0 - pad, y0 - pad, x1 + pad, y1 + pad


def draw_scenario(ax, scenario: Scenario, results: Sequence[Result] = ()) -> None:
    """Obstacles, bounds, moving obstacles (dashed, at t = 0), start and goal, framed."""
    if scenario.grid is not None:
        (x0, y0), (x1, y1) = scenario.grid.bounds()
        ax.imshow(scenario.grid.blocked, origin="lower", extent=(x0, x1, y0, y1),
                  cmap="Greys", vmin=0, vmax=1.6, interpolation="nearest", zorder=0)
    if scenario.robot.radius > 0:
        _draw_configuration_space(ax, scenario)
    for poly in scenario.obstacles:
        ax.add_patch(PolygonPatch(poly, closed=True, facecolor="0.75", edgecolor="0.3",
                                  linewidth=0.8, zorder=1))
    for i, m in enumerate(scenario.dynamic_obstacles):
        ax.add_patch(PolygonPatch(m.polygon, closed=True, facecolor="none", edgecolor="tab:purple",
                                  linestyle="--", linewidth=1.0, zorder=1,
                                  label="moving obstacle at t = 0" if i == 0 else None))
    if scenario.bounds is not None:
        (x0, y0), (x1, y1) = scenario.bounds
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="0.2",
                               linewidth=1.5, zorder=1))
    # the paper's letters: O the start (origin), S the goal; the legend says which is which
    ax.plot(*scenario.start, marker="s", color="black", markersize=7, zorder=5, linestyle="",
            label="start (O)")
    ax.plot(*scenario.goal, marker="*", color="gold", markeredgecolor="black",
            markersize=14, zorder=5, linestyle="", label="goal (S)")
    x0, y0, x1, y1 = frame(scenario, results)
    for letter, (x, y) in (("O", scenario.start), ("S", scenario.goal)):
        # beside the marker, on the side towards the middle of the plot, so never cut
        off = (7 if x <= (x0 + x1) / 2 else -15, 7 if y <= (y0 + y1) / 2 else -16)
        ax.annotate(letter, (x, y), textcoords="offset points", xytext=off, zorder=5,
                    fontweight="bold", fontsize=11,
                    annotation_clip=False)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, linewidth=0.3, alpha=0.5)


def _draw_configuration_space(ax, scenario: Scenario) -> None:
    """Where a round robot's centre may not go: grown polygons dashed, inflated cells light."""
    import numpy as np

    from nspmr.world import configspace as cs

    r = scenario.robot.radius
    if scenario.grid is not None:
        g = scenario.grid
        grown = cs.inflate_grid(g, r).blocked & ~g.blocked
        (x0, y0), (x1, y1) = g.bounds()
        ax.imshow(np.ma.masked_where(~grown, grown.astype(float)), origin="lower",
                  extent=(x0, x1, y0, y1), cmap="Greys", vmin=0, vmax=8,
                  interpolation="nearest", zorder=0.5)
        ax.fill([], [], color="0.93", label=f"inflated by the robot radius {r:g} m")
    else:
        ax.fill([], [], fill=False, edgecolor="0.55", linestyle="--",
                label=f"grown by the robot radius {r:g} m")
    for ring in cs.rings(cs.grow_polygons(scenario.obstacles, r)):
        ax.add_patch(PolygonPatch(ring, closed=True, fill=False, edgecolor="0.55",
                                  linestyle="--", linewidth=0.7, zorder=1))


def plot_runs(scenario: Scenario, results: Sequence[Result], title: str | None = None,
              ax=None, optimum: Sequence[Point] | None = None) -> Figure:
    """Overlay the trajectories of several runs on one scenario.

    Parameters
    ----------
    scenario : Scenario
        The world, drawn with its start ("O") and goal ("S").
    results : sequence of Result
        The runs, each in its colour with its hit and leave points.
    title : str, optional
        The axes' title; default the scenario's name.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes (a panel of the caller's figure): the legend then
        goes inside it, so that it never spills over a neighbouring panel.
        Without it a new :class:`~matplotlib.figure.Figure` is made (not
        through pyplot, so nothing is shown and no backend is touched; a
        notebook displays the returned figure), with the legend in an axes of
        its own beside the map.
    optimum : sequence of (float, float), optional
        The waypoints of the reference shortest path, drawn dashed.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn into.
    """
    legend_ax = None
    if ax is None:
        fig = Figure(figsize=(9.5, 7.0))
        grid = fig.add_gridspec(1, 2, width_ratios=(3.0, 1.0), wspace=0.04)
        ax = fig.add_subplot(grid[0])
        legend_ax = fig.add_subplot(grid[1])
        legend_ax.set_axis_off()
    else:
        fig = ax.figure
    draw_scenario(ax, scenario, results)
    if optimum:
        length = sum(math.dist(a, b) for a, b in zip(optimum, optimum[1:]))
        ax.plot([p[0] for p in optimum], [p[1] for p in optimum], color="black", linestyle=(0, (4, 3)), linewidth=0.9, zorder=2,
                label=f"shortest path: {length:.2f} m")
    kinds = []
    for i, r in enumerate(results):
        color = COLORS[i % len(COLORS)]
        xs = [p[0] for p in r.trajectory]
        ys = [p[1] for p in r.trajectory]
        label = plain(f"{r.planner}: {r.path_length:.2f} m"
                      + ("" if r.reached else f" ({r.status})"))
        ax.plot(xs, ys, color=color, linewidth=1.4, label=label, zorder=3)
        for e in r.events:
            if e.kind not in EVENT_MARKERS:
                continue
            marker, _ = EVENT_MARKERS[e.kind]
            if e.kind not in kinds:
                kinds.append(e.kind)
            ax.plot(*e.position, marker=marker, color=color, markersize=7,
                    markerfacecolor="none" if marker == "o" else color, linestyle="",
                    zorder=4)
    for kind in kinds:          # one neutral legend entry per kind of event, after the runs
        marker, name = EVENT_MARKERS[kind]
        ax.plot([], [], marker=marker, color="0.2", linestyle="",
                label=f"{name} (in the run's colour)" if len(results) > 1 else name,
                markerfacecolor="none" if marker == "o" else "0.2")
    ax.set_title(plain(title or scenario.name))
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: _legend_rank(labels[i]))
    handles, labels = [handles[i] for i in order], [labels[i] for i in order]
    if legend_ax is not None:
        legend_ax.legend(handles, labels, loc="upper left", fontsize=8, frameon=False,
                         borderaxespad=0.0)
    else:
        ax.legend(handles, labels, loc="best", fontsize=7, framealpha=0.85)
    return fig


def _legend_rank(label: str) -> int:
    """Start and goal first, then the optimum and the runs, then the rest of the world, events."""
    if label.startswith(("start (O)", "goal (S)")):
        return 0
    if label.startswith("moving obstacle"):
        return 2
    if any(label.startswith(name) for _, name in EVENT_MARKERS.values()):
        return 3
    return 1


def save_runs(path: str | os.PathLike, scenario: Scenario, results: Sequence[Result],
              title: str | None = None, optimum: Sequence[Point] | None = None,
              flag: str = "--plot") -> None:
    """Write the plot of :func:`plot_runs` to a file.

    Parameters
    ----------
    path : str or os.PathLike
        The file; its extension (``.png``, ``.svg``, ``.pdf``) chooses the format.
    scenario, results, title, optimum
        As for :func:`plot_runs`.
    flag : str
        The flag named by an error.

    Raises
    ------
    OutputError
        The file cannot be written (a full disk, a folder that is not
        writable); it is written whole or not at all.
    """
    fig = plot_runs(scenario, results, title, optimum=optimum)
    output.save_figure(fig, path, flag, dpi=110, bbox_inches="tight")
