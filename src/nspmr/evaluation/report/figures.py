"""The report's figures (``nspmr report --out``, ``--html``): length ÷ optimum
and success rate per map, success against noise level; a figure is made
without pyplot (no global state, safe in a worker), and at most
:data:`MAX_PANELS` panels keep its size bounded however many maps a
database holds."""

from __future__ import annotations

import math
import os

from nspmr.core import output
from nspmr.core.cells import plain
from nspmr.evaluation.report.runs import ALL_MAPS, Group, pooled


def noise_order(label: str) -> tuple:
    """Noise levels in reading order: none, range noise, with dropout, then odometry; by size."""
    if not label:
        return (0, 0.0)
    parts = dict(part.split("=") for part in label.split(","))
    kind = 3 if ("heading_sigma" in parts or "scale_sigma" in parts) else \
        2 if "dropout" in parts else 1
    return (kind, sum(float(v) for v in parts.values()))


#: the most map panels in one figure of ``report --out`` and ``--html``; with more maps,
#: the pooled panel and an evenly spaced sample of the maps are drawn (the tables keep all)
MAX_PANELS = 12
#: panels per row of a figure
PANEL_COLUMNS = 6


def panel_maps(groups: list[Group], maps: list[str] | None = None
               ) -> tuple[list[str], list[Group], str]:
    """The maps a figure draws, the groups to draw them from, and a note on what is left out.

    Up to :data:`MAX_PANELS` maps (of ``maps``, default: every map of
    ``groups``) are all drawn; beyond, the pooled ``(all maps)`` panel and
    :data:`MAX_PANELS` - 1 maps evenly spaced in name order, so that a
    figure's size and drawing time stay bounded whatever the database holds.
    """
    if maps is None:
        maps = sorted({g.map for g in groups})
    if len(maps) <= MAX_PANELS:
        return maps, groups, ""
    k = MAX_PANELS - 1
    chosen = [maps[(i * len(maps)) // k] for i in range(k)]
    keep = set(chosen)
    note = (f"{k} of {len(maps):,} maps (evenly spaced by name) and all maps pooled; "
            "the tables hold every map")
    return [ALL_MAPS] + chosen, pooled(groups) + [g for g in groups if g.map in keep], note


def _panels(n: int, width: float, height: float, note: str):
    """A figure (not made through pyplot) of ``n`` panels sharing the y axis, in rows of at
    most :data:`PANEL_COLUMNS`, and its axes in reading order."""
    from matplotlib.figure import Figure

    cols = max(1, min(n, PANEL_COLUMNS))
    rows = max(1, math.ceil(n / cols))
    fig = Figure(figsize=(width * cols + 1, height * rows))
    axes = fig.subplots(rows, cols, squeeze=False, sharey=True).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    if note:
        fig.suptitle(plain(note), fontsize=9)
    return fig, axes


def noise_plot(groups: list[Group], out_dir: str, flag: str = "--out") -> str | None:
    """Success rate against noise level, one panel per map, one line per planner."""
    levels = sorted({g.noise for g in groups}, key=noise_order)
    if len(levels) < 2:
        return None
    maps, groups, note = panel_maps(groups)
    fig, axes = _panels(len(maps), 5.5, 4.5, note)
    for k, (ax, mp) in enumerate(zip(axes, maps)):
        for config in sorted({g.config for g in groups if g.map == mp}):
            by = {g.noise: g for g in groups if g.map == mp and g.config == config}
            ys = [100 * by[lv].success if lv in by else math.nan for lv in levels]
            ax.plot(range(len(levels)), ys, marker="o", label=plain(config))
        ax.set_xticks(range(len(levels)))
        ax.set_xticklabels([plain(lv or "none") for lv in levels], rotation=35, ha="right",
                           fontsize=7)
        ax.set_ylim(-5, 105)
        if k % PANEL_COLUMNS == 0:
            ax.set_ylabel("success rate (%)")
        ax.set_title(plain(mp), fontsize=9)
        ax.grid(True, linewidth=0.3)
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    path = os.path.join(out_dir, "noise.png")
    output.save_figure(fig, path, flag, dpi=100)
    return path


def plots(groups: list[Group], out_dir: str, flag: str = "--out") -> list[str]:
    """Write the report's figures, as ``nspmr report --out`` does.

    Parameters
    ----------
    groups : list of Group
        From :func:`load_groups`.
    out_dir : str
        An existing folder.
    flag : str
        The flag named by an error (``--out``, ``--html``).

    Returns
    -------
    list of str
        The files written: ``noise.png`` (with several noise levels),
        ``lengths.png``, and ``success.png`` when some configuration fell
        short of 100 % (see :func:`figure`).  At most :data:`MAX_PANELS`
        panels per figure (:func:`panel_maps`).

    Raises
    ------
    OutputError
        A file cannot be written (named with ``flag``); each file is written
        whole or not at all.
    """
    written = []
    extra = noise_plot(groups, out_dir, flag)
    if extra:
        written.append(extra)
    for what in ("lengths", "success"):
        fig = figure(groups, what)
        if fig is None:
            continue
        path = os.path.join(out_dir, f"{what}.png")
        output.save_figure(fig, path, flag, dpi=100)
        written.append(path)
    return written


def figure(groups: list[Group], what: str):
    """One of the report's figures: a panel per map, sharing the y axis.

    Panels share their y axis, so that one map's lengths or rates compare with
    another's at a glance.

    Parameters
    ----------
    groups : list of Group
        From :func:`load_groups`.
    what : {"lengths", "success"}
        Box plots of length ÷ optimum over the successful runs, or success
        bars: these only for the maps where some configuration fell short of
        100 % (three panels of full bars would say nothing).

    Returns
    -------
    matplotlib.figure.Figure or None
        The figure (not made through pyplot), or None when there is nothing to show.
    """
    maps = sorted({g.map for g in groups})
    if what == "success":
        maps = [mp for mp in maps if any(g.success < 1 for g in groups if g.map == mp)]
    if not maps:
        return None
    maps, groups, note = panel_maps(groups, maps)
    fig, axes = _panels(len(maps), 4.5, 4.5, note)
    for k, (ax, mp) in enumerate(zip(axes, maps)):
        gs = sorted((g for g in groups if g.map == mp),
                    key=lambda g: (g.config, noise_order(g.noise)))
        labels = [plain(g.config + (f" [{g.noise}]" if g.noise else "")) for g in gs]
        if what == "lengths":
            labels = _length_panel(ax, gs, labels)
            if k % PANEL_COLUMNS == 0:
                ax.set_ylabel("path length ÷ optimum (successful runs)")
        else:
            bars = ax.bar(range(1, len(gs) + 1), [100 * g.success for g in gs],
                          color="tab:blue")
            ax.bar_label(bars, [f"{100 * g.success:.0f} % of {g.runs}" for g in gs],
                         fontsize=7)
            ax.set_ylim(0, 110)
            if k % PANEL_COLUMNS == 0:
                ax.set_ylabel("success rate (%)")
        ax.set_xticks(range(1, len(gs) + 1))
        ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
        ax.set_title(plain(mp), fontsize=9)
    fig.tight_layout()
    return fig


def _length_panel(ax, gs: list[Group], labels: list[str]) -> list[str]:
    """One map's box plot of length ÷ optimum on a log axis; the tick labels with counts."""
    from matplotlib.ticker import FormatStrFormatter, LogFormatter

    ax.boxplot([g.ratios or [math.nan] for g in gs], showfliers=True)
    ax.axhline(1.0, color="0.5", linewidth=0.8, linestyle="--")
    ax.set_yscale("log")
    # plain numbers (1.05, 2, 10), not 1.05 x 10^0, on the log axis
    ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.yaxis.set_minor_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    return [f"{lb}\n{len(g.ratios)} run" + ("" if len(g.ratios) == 1 else "s")
            for lb, g in zip(labels, gs)]
