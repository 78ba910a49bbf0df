"""The worker's side of a sweep: one task in, one row out.

:func:`ready` makes a task ready once: its scenario loaded and checked once per world and
robot radius, its planner configured, its noise parsed, the simulator's set-up made with
the world from :func:`nspmr.world.cache.world_for`, and the reference optimum computed
once per world, radius and budget (cached for the worker's life; within the optimum's
time budget, or the run's ``--timeout`` if smaller: beyond it the optimum is stored as
not computed, with why).  :func:`run_ready` hands those objects to the simulator and
makes the row.  A task whose set-up is bad input (a world that cannot be rebuilt, a
noise setting refused) comes back as a row with status ``error`` and the message, so
that a sweep goes on.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

from nspmr._version import __version__
from nspmr.api import prepare_run, run_prepared
from nspmr.core.errors import InputError
from nspmr.core.limits import OPTIMUM_BUDGET_S
from nspmr.evaluation import metrics, trajectories
from nspmr.planners.base import Planner
from nspmr.scenarios.spec import Scenario
from nspmr.sim.noise import parse_noise
from nspmr.sim.simulator import Run

from .digest import planner_digest
from .records import ERROR, Task, _scenario, version_of

if TYPE_CHECKING:     # shapely, which the optimum imports, is loaded by the first run
    from nspmr.evaluation.optimum import ShortestPath

#: how many worlds' optima a worker keeps (a world's optimum is the costly part of a run)
OPTIMUM_CACHE = 256
#: how many worlds (each at one robot radius) a worker keeps loaded and checked
SCENARIO_CACHE = 64

#: a task's world as the caches key it: kind, source, .scen path, row, seed, cells, radius
WorldKey = tuple


@dataclass(frozen=True)
class Ready:
    """A task made ready in its worker: each part built once, handed to the simulator.

    Parameters
    ----------
    scenario : Scenario
        The task's world, checked, with its radius and sensor range (the path metrics
        measure the run in it).
    setup : Run
        The simulator's set-up: the world the robot's centre moves in, start, goal, bounds.
    planner : Planner
        Configured from the task's configuration and the scenario.
    optimum : ShortestPath
        The reference optimum of the world (cached per world).
    octile : float or None
        The .scen file's octile length (a point robot's only).
    """

    scenario: Scenario
    setup: Run
    planner: Planner
    optimum: ShortestPath
    octile: float | None


@lru_cache(maxsize=SCENARIO_CACHE)
def _scenario_at(kind: str, source: str, scen: str | None, row: int, seed: int,
                 cells: tuple | None, radius: float | None) -> Scenario:
    """A task's scenario, loaded and checked once per world and robot radius in a worker."""
    s = _scenario(kind, source, scen, row, seed, cells)
    return s if radius is None else s.with_overrides(radius=radius)


@lru_cache(maxsize=OPTIMUM_CACHE)
def _optimum(world: WorldKey, budget: float) -> ShortestPath:
    """The reference optimum of a world, once per world, radius and budget in a worker."""
    from nspmr.evaluation.optimum import shortest_path

    return shortest_path(_scenario_at(*world), budget)


def ready(task: Task, paths: dict[str, str]) -> Ready:
    """The task made ready to run: scenario, set-up, planner and optimum, each built once.

    Parameters
    ----------
    task
        The run to make.
    paths
        Maps a file of the task to a local copy of it (a Dask worker's).

    Raises
    ------
    InputError
        A set-up that is bad input: a world that cannot be rebuilt, a setting refused.
    """
    w = task.case
    budget = OPTIMUM_BUDGET_S if task.timeout is None else min(task.timeout, OPTIMUM_BUDGET_S)
    world = (w.kind, paths.get(w.source, w.source), paths.get(w.scen, w.scen) if w.scen else None,
             w.row, w.seed, w.cells, task.radius)
    scen, optimum = _scenario_at(*world), _optimum(world, budget)
    noise = None if task.noise == "{}" else parse_noise(json.loads(task.noise), "bench")
    scen, setup, planner = prepare_run(scen, task.config, sensor_range=task.sensor_range,
                                       max_steps=task.max_steps, noise=noise,
                                       timeout=task.timeout)
    octile = None if task.radius is not None and scen.robot.radius > 0 else w.optimal
    return Ready(scen, setup, planner, optimum, octile)


def _materialize(files: Sequence[tuple[str, str, bytes]]) -> dict[str, str]:
    """Write shipped files (original path, digest, bytes) once per worker and digest; return
    original path -> local copy."""
    import tempfile

    out = {}
    for original, digest, data in files:
        folder = os.path.join(tempfile.gettempdir(), f"nspmr-bench-{digest}")
        local = os.path.join(folder, os.path.basename(original))
        if not os.path.isfile(local):
            os.makedirs(folder, exist_ok=True)
            tmp = f"{local}.{os.getpid()}.part"
            with open(tmp, "wb") as f:
                f.write(data)
            os.replace(tmp, local)
        out[original] = local
    return out


def run_shipped_task(task: Task, files: Sequence[tuple[str, str, bytes]]) -> dict:
    """:func:`run_task` on a worker that got the map files from the coordinator."""
    return run_task(task, _materialize(files))


def failed_row(task: Task, status: str, message: str, wall_time_s: float | None = None) -> dict:
    """The row of a task that produced no run of its own (bad set-up, a dead or stopped
    worker): its key, world and versions, the ``status`` and why."""
    w = task.case
    return {"task_key": task.key, "map": w.map, "row": w.row, "source": w.source,
            "seed": w.seed, "reachable": None, "status": status, "path_length": None,
            "optimal_length": None, "steps": None, "planning_time_s": None,
            "travel_time_s": None, "sensor_rays": None, "sensor_range": task.sensor_range,
            "step": None, "noise": task.noise, "wall_time_s": wall_time_s,
            "message": message[:2000], "nspmr_version": __version__,
            "planner_version": version_of(task.config), "radius": task.radius,
            "planner_digest": planner_digest(task.config)}


def run_task(task: Task, paths: dict[str, str] | None = None) -> dict:
    """Run one task (in a worker) and return the row to store; the parameters are
    :func:`ready`'s (``paths`` may be None: the task's own files).

    Returns
    -------
    dict
        The ``runs`` columns, and ``_trajectory`` when the task stores its path.  A set-up
        that is bad input gives a row with status ``error`` and the message.
    """
    t0 = time.perf_counter()
    try:
        made = ready(task, paths or {})
        return run_ready(task, made, t0)
    except InputError as e:
        return failed_row(task, ERROR, f"bad set-up: {e}", time.perf_counter() - t0)


def run_ready(task: Task, made: Ready, t0: float) -> dict:
    """Run a ready task and return its row (``t0``: when the task began, for its wall time)."""
    r = run_prepared(made.setup, made.planner, made.scenario)
    opt, w = made.optimum, task.case
    return {
        "task_key": task.key, "map": w.map, "row": w.row, "source": w.source,
        "seed": w.seed, "reachable": int(opt.reachable) if opt.computed else None,
        "optimal_length": opt.length if opt.reachable else None, "noise": task.noise,
        "octile_length": made.octile, "optimum_note": None if opt.computed else opt.reason,
        "nspmr_version": __version__, "planner_version": version_of(task.config),
        "planner_digest": planner_digest(task.config),
        "status": r.status.value, "path_length": r.path_length, "steps": r.steps,
        "planning_time_s": r.planning_time_s, "travel_time_s": r.travel_time_s,
        "sensor_rays": r.sensor.rays, "sensor_range": r.sensor.range, "step": r.step,
        "wall_time_s": time.perf_counter() - t0, "message": r.message,
        "radius": task.radius if task.radius is not None else (made.scenario.robot.radius or None),
        **metrics.path_metrics(made.scenario, r).row(),
        **({"_trajectory": trajectories.record(r, task.world_record)} if task.trajectories
           else {}),
    }
