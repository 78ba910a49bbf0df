"""Plots in the style of the paper's Fig. 11: obstacles, trajectories, hit and leave points.

Functions return the matplotlib figure and draw nothing as a side effect;
:func:`save_runs` writes a PNG with the headless Agg backend.
"""

from __future__ import annotations

import os
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from nspmr.sim.result import Result  # noqa: E402
from nspmr.scenarios.spec import Scenario  # noqa: E402

COLORS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown",
          "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]
EVENT_MARKERS = {"hit": ("x", "hit point"), "leave": ("o", "leave point"),
                 "collision": ("*", "collision")}


def draw_scenario(ax, scenario: Scenario) -> None:
    if scenario.grid is not None:
        (x0, y0), (x1, y1) = scenario.grid.bounds()
        ax.imshow(scenario.grid.blocked, origin="lower", extent=(x0, x1, y0, y1),
                  cmap="Greys", vmin=0, vmax=1.6, interpolation="nearest", zorder=0)
    for i, poly in enumerate(scenario.obstacles):
        ax.add_patch(PolygonPatch(poly, closed=True, facecolor="0.75", edgecolor="0.3",
                                  linewidth=0.8, zorder=1))
    for m in scenario.dynamic_obstacles:
        ax.add_patch(PolygonPatch(m.polygon, closed=True, facecolor="none", edgecolor="tab:purple",
                                  linestyle="--", linewidth=1.0, zorder=1))
    if scenario.bounds is not None:
        (x0, y0), (x1, y1) = scenario.bounds
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="0.2",
                               linewidth=1.5, zorder=1))
    ax.plot(*scenario.start, marker="s", color="black", markersize=7, zorder=5, linestyle="")
    ax.plot(*scenario.goal, marker="*", color="gold", markeredgecolor="black",
            markersize=14, zorder=5, linestyle="")
    ax.annotate("O", scenario.start, textcoords="offset points", xytext=(-12, -12))
    ax.annotate("S", scenario.goal, textcoords="offset points", xytext=(6, 6))
    ax.set_aspect("equal")
    x0, y0, x1, y1 = scenario.extent()
    pad = 0.05 * max(x1 - x0, y1 - y0, 1.0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, linewidth=0.3, alpha=0.5)


def plot_runs(scenario: Scenario, results: Sequence[Result], title: str | None = None,
              ax=None) -> Figure:
    """Overlay the trajectories of several runs on one scenario."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(9.5, 7.0))
    else:
        fig = ax.figure
    draw_scenario(ax, scenario)
    seen_markers = set()
    for i, r in enumerate(results):
        color = COLORS[i % len(COLORS)]
        xs = [p[0] for p in r.trajectory]
        ys = [p[1] for p in r.trajectory]
        label = f"{r.planner}: {r.path_length:.2f} m" + ("" if r.reached else f" ({r.status})")
        ax.plot(xs, ys, color=color, linewidth=1.4, label=label, zorder=3)
        for e in r.events:
            if e.kind not in EVENT_MARKERS:
                continue
            marker, name = EVENT_MARKERS[e.kind]
            if name not in seen_markers:   # one neutral legend entry per kind of event
                seen_markers.add(name)
                ax.plot([], [], marker=marker, color="0.2", linestyle="", label=name,
                        markerfacecolor="none" if marker == "o" else "0.2")
            ax.plot(*e.position, marker=marker, color=color, markersize=7,
                    markerfacecolor="none" if marker == "o" else color, linestyle="",
                    zorder=4)
    ax.set_title(title or scenario.name)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    return fig


def save_runs(path: str | os.PathLike, scenario: Scenario, results: Sequence[Result],
              title: str | None = None) -> None:
    fig = plot_runs(scenario, results, title)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
