"""The report's markdown tables: :func:`table` (a line per configuration and
map) and :func:`pivot` (a row per map, a column per configuration), from the
groups of :func:`~nspmr.evaluation.report.runs.load_groups`."""

from __future__ import annotations

import math

from nspmr.core.cells import md_cell
from nspmr.evaluation.report.runs import ALL_MAPS, CORRECT_UNREACHABLE, Group, pooled

#: the report table's quality columns: (metric, heading, digits); medians of reached runs
QUALITY_HEADS = [("travel_time_s", "travel (s)", 2), ("clearance_min_m", "clear min (m)", 3),
                 ("clearance_mean_m", "clear mean (m)", 3),
                 ("heading_change_per_m", "turn (rad/m)", 2), ("sharp_turns", "sharp turns", 1)]




def _f(x: float, digits: int = 3) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}f}"


def status_columns(groups: list[Group]) -> list[str]:
    """The statuses the table shows, one column each: ``reached``, then every other status
    that occurs, in the order of :class:`~nspmr.Status`, a correct ``unreachable``
    verdict (``unreachable ✓``) apart from a wrong or unchecked one."""
    from nspmr.core.status import Status

    order = ["reached", CORRECT_UNREACHABLE] + [s.value for s in Status if s.value != "reached"]
    seen = {s for g in groups for s in g.statuses}
    return ["reached"] + [s for s in order[1:] if s in seen] + sorted(seen - set(order))


def table(groups: list[Group]) -> str:
    """The report's table, as ``nspmr report`` prints it.

    Parameters
    ----------
    groups : list of Group
        From :func:`load_groups`.

    Returns
    -------
    str
        A markdown table: one line per planner configuration and map (and
        one per configuration over all maps), with the runs, the success rate,
        the median and 90th percentile of length ÷ optimum, a column per
        status and the planning time per step.  When the runs carry path
        metrics (a database of schema 5), the median of each over the reached
        runs follows: travel time, clearance (minimum, mean), heading change
        per metre and sharp turns (:mod:`nspmr.evaluation.metrics`).
    """
    noisy = any(g.noise for g in groups)
    columns = status_columns(groups)
    heads = [md_cell("unreachable ✓" if c == CORRECT_UNREACHABLE else c) for c in columns]
    shown = [q for q in QUALITY_HEADS if q[0] != "travel_time_s"]
    shown = QUALITY_HEADS if any(g.quality.get(m) for g in groups for m, *_ in shown) else []
    lines = ["| map | planner | " + ("noise | " if noisy else "") + "runs | success "
             "| median ÷ opt | p90 ÷ opt | " + " | ".join(heads) + " | planning / step (ms) |"
             + "".join(f" {head} |" for _, head, _ in shown),
             "|---|---|" + ("---|" if noisy else "") + "---:|---:|---:|---:|"
             + "---:|" * len(columns) + "---:|" + "---:|" * len(shown)]
    ordered = sorted(groups, key=lambda g: (g.map, g.config, g.noise))
    for g in ordered + sorted(pooled(groups), key=lambda g: (g.config, g.noise)):
        counts = " | ".join(str(g.statuses.get(c, 0)) for c in columns)
        noise = f"{md_cell(g.noise or 'none')} | " if noisy else ""
        lines.append(f"| {md_cell(g.map)} | {md_cell(g.config)} | {noise}{g.runs} | {100 * g.success:.1f} % "
                     f"| {_f(g.quantile(0.5))} | {_f(g.quantile(0.9))} | {counts} "
                     f"| {_f(1e3 * g.step_time, 4)} |"
                     + "".join(f" {_f(g.median(m), d)} |" for m, _, d in shown))
    return "\n".join(lines)


def pivot(groups: list[Group]) -> str:
    """A markdown table with a row per map and a column per planner configuration.

    Each cell is the success rate and the median length / optimum of the
    successful runs; a single run shows its status instead of a rate.
    """
    configs = sorted({g.config for g in groups}, key=lambda c: [g.config for g in groups].index(c))
    both = groups + pooled(groups)
    maps = sorted({(g.map, g.noise) for g in groups}) + sorted(
        {(g.map, g.noise) for g in both if g.map == ALL_MAPS})
    by = {(g.map, g.noise, g.config): g for g in both}
    head = "| map | " + " | ".join(md_cell(c) for c in configs) + " |"
    lines = [head, "|---|" + "---:|" * len(configs)]
    for mp, noise in maps:
        cells = []
        for c in configs:
            g = by.get((mp, noise, c))
            if g is None:
                cells.append("")
            elif g.runs == 1:
                status = next(iter(g.statuses))
                cells.append(f"{_f(g.quantile(0.5), 2)}" if status == "reached"
                             else "unreachable ✓" if status == CORRECT_UNREACHABLE
                             else md_cell(status))
            else:
                rate = 100 * g.success
                shown = f"{rate:.0f}" if rate in (0.0, 100.0) else f"{rate:.1f}"
                cells.append(f"{shown} % / {_f(g.quantile(0.5), 2)}")
        name = mp + (f" [{noise}]" if noise else "")
        lines.append(f"| {md_cell(name)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
