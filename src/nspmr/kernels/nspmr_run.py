"""The whole simulator loop of the faithful NSPMR, compiled: sense, decide, check, move.

The twin of :func:`nspmr.sim.simulator.run` with :class:`~nspmr.planners.nspmr.NSPMR`
on a static polygon or grid world without noise: the ring and the goal ray are
cast by :mod:`.rays` or :mod:`.grid`, the decision is :mod:`.nspmr`'s, and each
move is checked by the same collision kernel (``tests/sim/test_nspmr_twin.py``
demands the readable loop's result, bit for bit).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from numba import njit, types
from numba.typed import Dict

from nspmr.kernels import grid as gk
from nspmr.kernels import nspmr as twin
from nspmr.kernels import rays as pk
from nspmr.kernels.nspmr import py_hypot

POLYGON, GRID = 0, 1
# loop outcomes
REACHED, STEP_LIMIT, GAVE_UP_NO_RULE_III, GAVE_UP_EXHAUSTED, COLLISION, RUNNING = range(6)
#: steps per call of run_loop (about 50 ms at NSPMR's compiled speed)
BUDGET = 4096

@njit(cache=True)
def _grow(a, n):
    if n < a.shape[0]:
        return a
    b = np.empty(2 * a.shape[0])
    for k in range(n):              # a loop, not b[:n] = a[:n]: see kernels.nspmr.act
        b[k] = a[k]
    return b


@njit(cache=True)
def new_run(sx, sy, max_steps, n):
    """The loop's state before the first step: path buffers, scratch, the twin's memory."""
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
    used = Dict.empty(key_type=types.int64, value_type=types.int64)
    dead = Dict.empty(key_type=types.int64, value_type=types.int64)
    return xs, ys, ts, out, state, trail, used, dead


@njit(cache=True)
def run_loop(kind, sx, sy, gx, gy, tol, max_steps, speed, pitch, sensor_range, lens, angles,
             dxs, dys, reach, rule_i, rule_ii, rule_iii, literal_eq3,
             ex1, ey1, ex2, ey2, cell_start, cell_items, x0, y0, h, nx, ny, mark, occ, res,
             xs, ys, ts, out, state, trail, used, dead, px, py, length, t, steps, budget):
    """At most ``budget`` steps of the run from the state given; ``RUNNING`` if it goes on.

    The caller calls again with the state returned until the outcome is not
    ``RUNNING``: returning to Python every ``budget`` steps lets signals
    (Ctrl-C) through, and the steps are the same as in one call.
    """
    n = dxs.shape[0] - 1                       # the last slot is the goal ray
    stop_at = steps + budget
    outcome = STEP_LIMIT
    tx, ty = px, py
    while True:
        if py_hypot(gx - px, gy - py) <= tol:
            outcome = REACHED
            break
        if steps >= max_steps:
            break
        if steps >= stop_at:                   # back to Python, to let signals through
            outcome = RUNNING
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
            outcome = GAVE_UP_NO_RULE_III
            break
        if what == twin.GIVE_UP_EXHAUSTED:
            outcome = GAVE_UP_EXHAUSTED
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
            outcome = COLLISION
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
    return outcome, steps, length, t, xs, ys, ts, tx, ty, trail, px, py


def _flush_stale_cache() -> None:
    """Drop the loop's on-disk compilation when a module it calls into is newer.

    numba keys a cached function on its own source file only, so an edit of
    the twin or of a world kernel would otherwise leave a stale loop behind.
    """
    # numba's private cache object (no public interface exists); Any, as numba has no types
    cache: Any = getattr(run_loop, "_cache", None)
    try:
        index = cache._cache_file._index_path
        if not os.path.exists(index):
            return
        newest = max((os.path.getmtime(f) for m in (twin, pk, gk) if (f := m.__file__)),
                     default=0.0)
        if newest > os.path.getmtime(index):
            cache.flush()
    except (AttributeError, OSError):   # another numba: keep its own cache logic
        pass


_flush_stale_cache()
