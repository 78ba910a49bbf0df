"""Building a sweep's tasks: the cases (MovingAI rows, scenarios, suite members) and every
case x planner configuration x sensor range x noise (x seed) x radius.

Every check here runs in the coordinating process, before any run, so that bad input
is refused in one line and a sweep never starts on it.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Sequence

import numpy as np

from nspmr.core.errors import InputError, ScenarioError
from nspmr.planners.registry import PlannerConfig

from .records import MAX_SUITE_WORLDS, MAX_TASKS, Case, Task


def _digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha1(f.read()).hexdigest()[:12]


def spread(n_rows: int, limit: int | None) -> list[int]:
    """``limit`` row indices spread evenly over ``n_rows`` (every k-th row), or all."""
    if limit is None or limit >= n_rows:
        return list(range(n_rows))
    return sorted({int(round(v)) for v in np.linspace(0, n_rows - 1, limit)})


def movingai_tasks(map_path: str, scen_path: str, limit: int | None) -> list[Case]:
    """The chosen rows of a MovingAI .scen file, as cases (each carries its cells: the
    .scen file is read here, once per sweep, never by a worker)."""
    from nspmr.world.maps import load_movingai_map, load_movingai_scen

    grid = load_movingai_map(map_path)
    rows = load_movingai_scen(scen_path, grid)
    ident = f"{os.path.basename(map_path)}@{_digest(map_path)}/{_digest(scen_path)}"
    return [Case("movingai", os.path.abspath(map_path), ident, os.path.basename(map_path),
                 r.row, os.path.abspath(scen_path), r.optimal_length,
                 cells=(tuple(r.start), tuple(r.goal)))
            for r in (rows[i] for i in spread(len(rows), limit))]


def scenario_tasks(name_or_path: str) -> list[Case]:
    """A built-in scenario or a scenario file, as one case (validated now)."""
    from nspmr.api import load_scenario

    scen = load_scenario(name_or_path)
    ident = name_or_path if not os.path.exists(name_or_path) else \
        f"{os.path.basename(name_or_path)}@{_digest(name_or_path)}"
    source = name_or_path if not os.path.exists(name_or_path) else os.path.abspath(name_or_path)
    return [Case("scenario", source, ident, scen.name, 0)]


def suite_tasks(spec: str) -> list[Case]:
    """``KIND:COUNT[:SEED]``, e.g. ``indoor:20:1``; COUNT at most :data:`MAX_SUITE_WORLDS`."""
    from nspmr.scenarios.generate import SUITES

    parts = spec.split(":")
    if len(parts) not in (2, 3) or parts[0] not in SUITES:
        raise ScenarioError(spec, "--suite", f"expected KIND:COUNT[:SEED] with KIND one of "
                            f"{', '.join(SUITES)}")
    try:
        count = int(parts[1])
        seed = int(parts[2]) if len(parts) == 3 else 0
    except ValueError:
        raise ScenarioError(spec, "--suite", "COUNT and SEED must be whole numbers") from None
    if count < 1:
        raise ScenarioError(spec, "--suite", "COUNT must be at least 1")
    if count > MAX_SUITE_WORLDS:
        raise ScenarioError(spec, "--suite", f"COUNT is at most {MAX_SUITE_WORLDS:,} worlds "
                            f"per suite, got {count:,}")
    if not 0 <= seed < 2**31:
        raise ScenarioError(spec, "--suite", f"SEED must be in [0, 2**31), got {seed}")
    return [Case("suite", parts[0], f"suite:{parts[0]}:{seed}", f"{parts[0]}-s{seed}", k,
                 seed=seed) for k in range(count)]


def _as_config(c) -> PlannerConfig:
    if isinstance(c, PlannerConfig):
        return c
    if isinstance(c, str):
        return PlannerConfig.parse(c)
    name, opts = c
    return PlannerConfig.of(name, opts)


def make_tasks(cases: Iterable[Case], configs: Sequence[PlannerConfig | str | tuple],
               sensor_ranges: Sequence[float | None] = (None,), max_steps: int | None = None,
               noises: Sequence[dict | None] = (None,), seeds: int = 1,
               timeout: float | None = None, radii: Sequence[float | None] = (None,),
               trajectories: bool = True) -> list[Task]:
    """Every case x planner configuration x sensor range x noise level (x seed) x radius.

    Parameters
    ----------
    cases : iterable of Case
        From :func:`movingai_tasks`, :func:`scenario_tasks` or :func:`suite_tasks`.
    configs : sequence of PlannerConfig, str or (str, dict)
        Planner configurations (or ``NAME:KEY=VALUE`` texts, or (name, options) pairs),
        so that one planner may appear with several settings.
    sensor_ranges : sequence of float or None
        Sensor ranges (m; None: each world's own).
    max_steps : int, optional
        The bound on each run's steps.
    noises : sequence of dict or None
        Noise settings (:class:`~nspmr.sim.noise.Noise` fields; None: none).
    seeds : int
        With noise, each run is repeated with this many seeds: the noise's own seed plus
        0, 1, ...
    timeout : float, optional
        Wall-clock seconds for each run (status ``timeout``).
    radii : sequence of float or None
        Robot radii (m; None: each world's own).
    trajectories : bool
        Store each run's path, clock and events.

    Returns
    -------
    list of Task
        In the order cases, configurations, ranges, noise, seeds, radii.

    Raises
    ------
    InputError
        More than :data:`MAX_TASKS` runs (refused before any is made).
    """
    cases = list(cases)
    built = [_as_config(c) for c in configs]
    per_case = len(built) * len(sensor_ranges) * len(radii) * sum(seeds if n else 1
                                                                    for n in noises)
    if len(cases) * per_case > MAX_TASKS:
        raise InputError("bench", None, f"{len(cases):,} worlds x {per_case:,} settings is "
                         f"{len(cases) * per_case:,} runs; at most {MAX_TASKS:,} in one sweep")
    noise_texts = []
    for n in noises:
        for k in range(seeds if n else 1):
            noise_texts.append("{}" if not n else json.dumps(
                {**n, "seed": int(n.get("seed", 0)) + k}, sort_keys=True))
    return [Task(w, config, d, max_steps, noise, timeout, rad, trajectories)
            for w in cases for config in built for d in sensor_ranges
            for noise in noise_texts for rad in radii]


def task_summary(tasks: list[Task]) -> str:
    """One line: how many runs, over how many worlds, configurations and settings."""
    worlds = len({(t.case.world_id, t.case.row) for t in tasks})
    configs = len({t.config for t in tasks})
    noises = len({t.noise for t in tasks})
    radii = {t.radius for t in tasks}
    return (f"{len(tasks)} runs: {worlds} worlds x {configs} planner configs x "
            f"{len({t.sensor_range for t in tasks})} sensor settings x {noises} noise settings"
            + (f" x {len(radii)} robot radii" if len(radii) > 1 or None not in radii else ""))
