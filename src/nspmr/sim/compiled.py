"""The whole simulator loop for NSPMR, compiled: sense, plan, check, move in one call.

The readable loop (:func:`nspmr.sim.simulator.run`) calls the world's two
queries and the planner through Python for every step; for NSPMR that
overhead is most of the step.  :func:`run_nspmr` runs the same steps in one
numba function: the ring and the goal ray are cast by the world's own
kernels (:mod:`nspmr.world._kernels`, :mod:`nspmr.world._grid_kernels`), the
decision is the twin of the planner (:mod:`nspmr.planners._nspmr_twin`),
and the move is checked by the same collision kernel.  The result is the
same :class:`~nspmr.sim.result.Result`, bit for bit, as the readable loop
gives (``tests/test_nspmr_twin.py``).

It applies to the planner's default configuration (``forget_after`` and
``caution`` unset, any rules I-III and ``literal_eq3``) on a static
:class:`~nspmr.world.polygon.PolygonWorld` or
:class:`~nspmr.world.grid.GridWorld` without noise; anything else (and
everything when the environment sets ``NSPMR_REFERENCE=1``) runs through
the readable planner.  ``planning_time_s`` is then the time of the whole
compiled loop, since planning and sensing are no longer timed apart, and
the planner object is not advanced (its state stays as ``reset`` left it).
"""

from __future__ import annotations

import os
import time

import numpy as np
from numba import njit

from nspmr.core.actions import Event
from nspmr.core.status import Status
from nspmr.planners import _nspmr_twin as twin
from nspmr.planners._nspmr_twin import py_hypot
from nspmr.world import _grid_kernels as gk
from nspmr.world import _kernels as pk

POLYGON, GRID = 0, 1
# loop outcomes
_REACHED, _STEP_LIMIT, _GAVE_UP_NO_RULE_III, _GAVE_UP_EXHAUSTED, _COLLISION = range(5)


def wanted() -> bool:
    """Whether the compiled loop may be used: not when ``NSPMR_REFERENCE=1``."""
    return os.environ.get("NSPMR_REFERENCE", "") in ("", "0")


@njit(cache=True)
def _grow(a, n):
    if n < a.shape[0]:
        return a
    b = np.empty(2 * a.shape[0])
    b[:n] = a[:n]
    return b


@njit(cache=True)
def _loop(kind, sx, sy, gx, gy, tol, max_steps, speed, pitch, sensor_range, lens, angles,
          dxs, dys, reach, rule_i, rule_ii, rule_iii, literal_eq3,
          ex1, ey1, ex2, ey2, cell_start, cell_items, x0, y0, h, nx, ny, mark,
          occ, res):
    n = dxs.shape[0] - 1                       # the last slot is the goal ray
    cap = 1024 if max_steps + 1 > 1024 else max_steps + 1
    xs = np.empty(cap)
    ys = np.empty(cap)
    ts = np.empty(cap)
    xs[0] = sx
    ys[0] = sy
    ts[0] = 0.0
    out = np.empty(n + 1)
    state = np.zeros(7, dtype=np.int64)        # i, j, prev_dir, trail length, counts x3
    state[2] = -1
    state[3] = 1
    trail = np.zeros((64, 2), dtype=np.int64)
    used = dict()
    used[np.int64(0)] = np.int64(0)
    del used[np.int64(0)]
    dead = dict()
    dead[np.int64(0)] = np.int64(1)
    del dead[np.int64(0)]
    px, py = sx, sy
    length = 0.0
    t = 0.0
    steps = 0
    outcome = _STEP_LIMIT
    tx, ty = px, py
    while True:
        if py_hypot(gx - px, gy - py) <= tol:
            outcome = _REACHED
            break
        if steps >= max_steps:
            break
        # sense: the ring and one ray towards the goal (RangeSensor.observe)
        ux = gx - px
        uy = gy - py
        gd = py_hypot(ux, uy)
        if gd > 0.0:
            dxs[n] = ux / gd
            dys[n] = uy / gd
        else:
            dxs[n] = 1.0
            dys[n] = 0.0
        if kind == POLYGON:
            pk.cast_rays(px, py, dxs, dys, reach, ex1, ey1, ex2, ey2, cell_start, cell_items,
                         x0, y0, h, nx, ny, mark, out)
        else:
            gk.grid_cast_rays((px - x0) / res, (py - y0) / res, dxs, dys, reach / res,
                              occ, nx, ny, out)
            for k in range(n + 1):
                out[k] *= res
        # plan
        what, k, trail = twin.act(out, out[n], px, py, gx, gy, sensor_range, lens, angles,
                                  state, used, dead, trail, rule_i, rule_ii, rule_iii,
                                  literal_eq3)
        if what == twin.GIVE_UP_NO_RULE_III:
            outcome = _GAVE_UP_NO_RULE_III
            break
        if what == twin.GIVE_UP_EXHAUSTED:
            outcome = _GAVE_UP_EXHAUSTED
            break
        if what == twin.GOAL:
            tx, ty = gx, gy
        else:
            tx = sx + pitch * state[0]
            ty = sy + pitch * state[1]
        # check and move
        seg = py_hypot(tx - px, ty - py)
        t_end = t + seg / speed
        if kind == POLYGON:
            hit = pk.segment_hits(px, py, tx, ty, ex1, ey1, ex2, ey2, cell_start, cell_items,
                                  x0, y0, h, nx, ny, mark)
        else:
            hit = gk.grid_segment_hits((px - x0) / res, (py - y0) / res, (tx - x0) / res,
                                       (ty - y0) / res, occ, nx, ny)
        if hit:
            outcome = _COLLISION
            break
        length += seg
        t = t_end
        px, py = tx, ty
        steps += 1
        xs = _grow(xs, steps)
        ys = _grow(ys, steps)
        ts = _grow(ts, steps)
        xs[steps] = px
        ys[steps] = py
        ts[steps] = t
    return (outcome, steps, length, t, xs[:steps + 1].copy(), ys[:steps + 1].copy(),
            ts[:steps + 1].copy(), tx, ty, state, len(used), len(dead))


def _flush_stale_cache() -> None:
    """Drop the loop's on-disk compilation when a module it calls into is newer.

    numba keys a cached function on its own source file only, so an edit of
    the twin or of a world kernel would otherwise leave a stale loop behind.
    """
    try:
        index = _loop._cache._cache_file._index_path
        if not os.path.exists(index):
            return
        newest = max(os.path.getmtime(m.__file__) for m in (twin, pk, gk))
        if newest > os.path.getmtime(index):
            _loop._cache.flush()
    except (AttributeError, OSError):   # another numba: keep its own cache logic
        pass


_flush_stale_cache()


def applies(setup, planner) -> bool:
    """Whether :func:`run_nspmr` reproduces the readable loop for this run."""
    from nspmr.planners.nspmr import NSPMR
    from nspmr.world.grid import GridWorld
    from nspmr.world.polygon import PolygonWorld

    return (type(planner) is NSPMR and planner.forget_after is None and planner.caution is None
            and type(setup.world) in (PolygonWorld, GridWorld) and not setup.noise.active
            and wanted())


def run_nspmr(setup, planner, tol: float):
    """The run of ``planner`` (an NSPMR) in ``setup``, in one compiled loop; see the module."""
    from nspmr.sim.result import Result
    from nspmr.sim.sensing import RangeSensor
    from nspmr.world.grid import GridWorld

    sensor_cfg = planner.sensor()
    sensor = RangeSensor(sensor_cfg)
    world = setup.world
    goal = (float(setup.goal[0]), float(setup.goal[1]))
    start = (float(setup.start[0]), float(setup.start[1]))
    planner.reset(start, goal)
    dxs = sensor._dx.copy()
    dys = sensor._dy.copy()
    lens = np.array(planner._len, dtype=np.float64)
    from nspmr.planners.nspmr import ANGLES
    angles = np.array(ANGLES, dtype=np.float64)
    if isinstance(world, GridWorld):
        kind = GRID
        g = _EMPTY_EDGES
        occ, res, x0, y0, nx, ny = world.occ, world.res, world.x0, world.y0, world.nx, world.ny
        h = 1.0
    else:
        kind = POLYGON
        g = world.grid
        occ, res, x0, y0, nx, ny, h = _NO_OCC, 1.0, g.x0, g.y0, g.nx, g.ny, g.h
    t0 = time.perf_counter()
    (outcome, steps, length, sim_time, xs, ys, ts, tx, ty, state, n_used,
     n_dead) = _loop(kind, start[0], start[1], goal[0], goal[1], float(tol),
                     int(setup.max_steps), float(setup.speed), float(planner.pitch),
                     float(planner.sensor_range), lens, angles, dxs, dys,
                     float(sensor_cfg.range), bool(planner.rule_i), bool(planner.rule_ii),
                     bool(planner.rule_iii), bool(planner.literal_eq3),
                     g.ex1, g.ey1, g.ex2, g.ey2, g.cell_start, g.cell_items, float(x0),
                     float(y0), float(h), int(nx), int(ny), g.mark, occ, float(res))
    loop_time = time.perf_counter() - t0
    trajectory = list(zip(xs.tolist(), ys.tolist()))
    pos = trajectory[-1]
    extra: list[Event] = []
    message = ""
    if outcome == _REACHED:
        status = Status.REACHED
    elif outcome == _STEP_LIMIT:
        status = Status.STEP_LIMIT
        message = f"stopped after max_steps={setup.max_steps} steps"
    elif outcome == _GAVE_UP_NO_RULE_III:        # a heuristic stop: proves nothing
        status = Status.GAVE_UP
        message = "no valid direction left (rule III disabled)"
    elif outcome == _GAVE_UP_EXHAUSTED:          # the lattice search is exhausted: a verdict
        status = Status.UNREACHABLE
        message = ("rule III would step back past the start: every lattice direction "
                   "reachable from the start has been tried")
    else:
        status = Status.COLLISION
        message = (f"move from ({pos[0]:.6g}, {pos[1]:.6g}) to ({tx:.6g}, {ty:.6g}) touches "
                   "an obstacle")
        extra.append(Event("collision", (float(tx), float(ty)), steps, message))
    stats = {"open_moves": int(state[4]), "passable_moves": int(state[5]),
             "step_backs": int(state[6]), "dead_points": int(n_dead),
             "lattice_points_visited": int(n_used) + 1}
    return Result(
        scenario=setup.scenario, planner=planner.name, status=status, path_length=length,
        travel_time_s=sim_time, steps=steps, planning_time_s=loop_time,
        trajectory=trajectory, sensor=sensor_cfg, start=setup.start, goal=goal,
        step=setup.step, speed=setup.speed, max_steps=setup.max_steps, message=message,
        events=list(planner.events) + extra, planner_options=planner.options(), stats=stats,
        noise=None, believed_trajectory=None, times=ts.tolist())


_EMPTY = np.zeros(0)


class _NoEdges:
    ex1 = ey1 = ex2 = ey2 = _EMPTY
    cell_start = np.zeros(2, dtype=np.int64)
    cell_items = np.zeros(0, dtype=np.int64)
    mark = np.zeros(1, dtype=np.int64)


_EMPTY_EDGES = _NoEdges()
_NO_OCC = np.zeros((1, 1), dtype=np.bool_)
