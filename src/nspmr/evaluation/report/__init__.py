"""``nspmr report``: success rates, normalised lengths and path metrics from a
bench database.

Three layers, each reading only the one before: :mod:`.runs` reads the
database (groups of runs, one row per run, the CSV), :mod:`.tables` writes the
markdown tables and :mod:`.figures` the figures.  The names below are the
interface; ``nspmr.evaluation.html``, ``frames`` and ``ompl_log`` build on it.
"""

# a run stopped by ``bench --timeout``, not by its planner (a column of its own)
from nspmr.evaluation.bench.records import TIMEOUT
from nspmr.evaluation.report.figures import (
    MAX_PANELS,
    PANEL_COLUMNS,
    figure,
    noise_order,
    noise_plot,
    panel_maps,
    plots,
)
from nspmr.evaluation.report.runs import (
    ALL_MAPS,
    CORRECT_UNREACHABLE,
    CSV_COLUMNS,
    QUALITY,
    Group,
    commands,
    config_label,
    experiments,
    load_groups,
    noise_label,
    pooled,
    quality_columns,
    radius_column,
    radius_label,
    run_rows,
    write_csv,
)
from nspmr.evaluation.report.tables import QUALITY_HEADS, pivot, status_columns, table

__all__ = [
    "ALL_MAPS", "CORRECT_UNREACHABLE", "CSV_COLUMNS", "MAX_PANELS", "PANEL_COLUMNS", "QUALITY",
    "QUALITY_HEADS", "TIMEOUT", "Group", "commands", "config_label", "experiments", "figure",
    "load_groups", "noise_label", "noise_order", "noise_plot", "panel_maps", "pivot", "plots",
    "pooled", "quality_columns", "radius_column", "radius_label", "run_rows", "status_columns",
    "table", "write_csv",
]
