"""The worker's side of a sweep: one task in, one row out.

A worker rebuilds the task's world (cached per world), computes the reference
optimum once per world and robot radius (cached for the worker's life; within the
optimum's time budget, or the run's ``--timeout`` if smaller: beyond it the optimum is
stored as not computed, with why), runs the
planner and returns the row to store.  A task whose set-up is bad input (a world
that cannot be rebuilt, a noise setting refused) comes back as a row with status
``error`` and the message, so that a sweep goes on.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from functools import lru_cache

from nspmr._version import __version__
from nspmr.core.errors import InputError
from nspmr.core.limits import OPTIMUM_BUDGET_S

from .records import ERROR, Task, _scenario, version_of

#: how many worlds' optima a worker keeps (a world's optimum is the costly part of a run)
OPTIMUM_CACHE = 256


@lru_cache(maxsize=OPTIMUM_CACHE)
def _optimum(kind: str, source: str, scen: str | None, row: int, seed: int,
             cells: tuple | None, radius: float | None, budget: float):
    """The reference optimum of a world, once per world, radius and budget in a worker."""
    from nspmr.evaluation.optimum import shortest_path

    s = _scenario(kind, source, scen, row, seed, cells)
    if radius is not None:
        s = s.with_overrides(radius=radius)
    return shortest_path(s, budget)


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
    from .digest import planner_digest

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
    """Run one task (in a worker) and return the row to store.

    Parameters
    ----------
    task
        The run to make.
    paths
        Maps a file of the task to a local copy of it (a Dask worker's).

    Returns
    -------
    dict
        The ``runs`` columns, and ``_trajectory`` when the task stores its path.  A set-up
        that is bad input gives a row with status ``error`` and the message.
    """
    t0 = time.perf_counter()
    try:
        return _run(task, paths or {}, t0)
    except InputError as e:
        return failed_row(task, ERROR, f"bad set-up: {e}", time.perf_counter() - t0)


def _run(task: Task, paths: dict[str, str], t0: float) -> dict:
    from nspmr.api import simulate
    from nspmr.evaluation import metrics as _metrics
    from nspmr.evaluation import trajectories as _traj
    from nspmr.sim.noise import parse_noise

    from .digest import planner_digest

    w = task.case
    source = paths.get(w.source, w.source)
    scen_path = paths.get(w.scen, w.scen) if w.scen else None
    scen = _scenario(w.kind, source, scen_path, w.row, w.seed, w.cells)
    octile = w.optimal
    if task.radius is not None:
        scen = scen.with_overrides(radius=task.radius)
        if scen.robot.radius > 0:
            octile = None        # the .scen's length is a point robot's
    budget = OPTIMUM_BUDGET_S if task.timeout is None else min(task.timeout, OPTIMUM_BUDGET_S)
    opt = _optimum(w.kind, source, scen_path, w.row, w.seed, w.cells, task.radius, budget)
    noise = None
    if task.noise != "{}":
        noise = parse_noise(json.loads(task.noise), "bench")
    r = simulate(scen, task.config, sensor_range=task.sensor_range, max_steps=task.max_steps,
                 noise=noise, timeout=task.timeout)
    return {
        "task_key": task.key, "map": w.map, "row": w.row, "source": w.source,
        "seed": w.seed, "reachable": int(opt.reachable) if opt.computed else None,
        "optimal_length": opt.length if opt.reachable else None, "noise": task.noise,
        "octile_length": octile, "optimum_note": None if opt.computed else opt.reason,
        "nspmr_version": __version__, "planner_version": version_of(task.config),
        "planner_digest": planner_digest(task.config),
        "status": r.status.value, "path_length": r.path_length, "steps": r.steps,
        "planning_time_s": r.planning_time_s, "travel_time_s": r.travel_time_s,
        "sensor_rays": r.sensor.rays, "sensor_range": r.sensor.range, "step": r.step,
        "wall_time_s": time.perf_counter() - t0, "message": r.message,
        "radius": task.radius if task.radius is not None else (scen.robot.radius or None),
        **_metrics.path_metrics(scen, r).row(),
        **({"_trajectory": _traj.record(r, task.world_record)} if task.trajectories else {}),
    }
