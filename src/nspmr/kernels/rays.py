"""Compiled geometry kernels behind the world's two queries.

Both queries reduce to one primitive: the distance along a ray to the first
obstacle edge, walking a uniform grid of edge buckets cell by cell
(Amanatides & Woo 1987, "A fast voxel traversal algorithm for ray tracing").
A move A->B collides exactly when the first hit along the ray from A towards
B lies at or before B, so sensing and collision checking can never disagree.

Edges are closed: a ray that grazes a vertex or runs along an edge hits it.

The kernels are compiled with numba because the per-step loop is the hot path
of every sweep; ``benchmarks/kernels.py`` measures them against a vectorised
numpy version of the same query.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Slack on the edge parameter: a ray passing within ~1e-12 (relative) of a
# vertex counts as touching it.  This errs on the side of reporting a hit.
_S_EPS = 1e-12
_PAR_EPS = 1e-15


@njit(cache=True, inline="always")
def _ray_edge(ox, oy, dx, dy, ax, ay, bx, by):
    """Distance t >= 0 along the unit ray (o, d) to the closed edge ab, or inf."""
    ex = bx - ax
    ey = by - ay
    wx = ax - ox
    wy = ay - oy
    denom = dx * ey - dy * ex
    scale = abs(dx * ey) + abs(dy * ex)
    if abs(denom) > _PAR_EPS * (scale + 1.0):
        t = (wx * ey - wy * ex) / denom
        s = (wx * dy - wy * dx) / denom
        if t >= 0.0 and s >= -_S_EPS and s <= 1.0 + _S_EPS:
            return t
        return math.inf
    # parallel: a hit only when collinear
    cross = wx * dy - wy * dx
    elen = abs(ex) + abs(ey)
    if abs(cross) > 1e-12 * (elen + abs(wx) + abs(wy) + 1.0):
        return math.inf
    ta = wx * dx + wy * dy
    tb = (bx - ox) * dx + (by - oy) * dy
    lo = min(ta, tb)
    hi = max(ta, tb)
    if hi < 0.0:
        return math.inf
    return max(lo, 0.0)


@njit(cache=True, inline="always")
def _clip(o, d, lo, hi, t0, t1):
    """The parameter interval [t0, t1] of the ray o + t d (one axis) within [lo, hi].

    Empty (t0 > t1) when the ray runs parallel to the slab outside it.
    """
    if d != 0.0:
        ta = (lo - o) / d
        tb = (hi - o) / d
        if ta > tb:
            ta, tb = tb, ta
        return max(t0, ta), min(t1, tb)
    if o < lo or o > hi:
        return math.inf, -math.inf
    return t0, t1


@njit(cache=True, inline="always")
def _axis_walk(p, d, c, g0, h, t0):
    """One axis of the walk from cell c, entered at t0 at coordinate p: (the step, t at the
    next cell face, t per cell)."""
    if d > 0.0:
        return 1, t0 + ((g0 + (c + 1) * h) - p) / d, h / d
    if d < 0.0:
        return -1, t0 + ((g0 + c * h) - p) / d, -h / d
    return 0, math.inf, math.inf


@njit(cache=True)
def _first_hit(ox, oy, dx, dy, tmax, ex1, ey1, ex2, ey2, cell_start, cell_items,
               gx0, gy0, h, nx, ny, stamp, mark):
    """Distance to the first edge along a unit ray, or inf if none within tmax.

    ``mark``/``stamp`` de-duplicate edges that live in several cells.
    """
    best = math.inf
    # clip the ray to the grid box [gx0, gx0 + nx h] x [gy0, gy0 + ny h]
    t0, t1 = _clip(ox, dx, gx0, gx0 + nx * h, 0.0, tmax)
    t0, t1 = _clip(oy, dy, gy0, gy0 + ny * h, t0, t1)
    if t0 > t1:
        return best
    px = ox + t0 * dx
    py = oy + t0 * dy
    cx = min(max(int(math.floor((px - gx0) / h)), 0), nx - 1)
    cy = min(max(int(math.floor((py - gy0) / h)), 0), ny - 1)
    stepx, tmx, tdx = _axis_walk(px, dx, cx, gx0, h, t0)
    stepy, tmy, tdy = _axis_walk(py, dy, cy, gy0, h, t0)
    while True:
        c = cy * nx + cx
        for k in range(cell_start[c], cell_start[c + 1]):
            e = cell_items[k]
            if mark[e] == stamp:
                continue
            mark[e] = stamp
            t = _ray_edge(ox, oy, dx, dy, ex1[e], ey1[e], ex2[e], ey2[e])
            if t < best:
                best = t
        t_exit = min(tmx, tmy)
        # every edge met further on lies beyond t_exit; small slack for rounding
        if best <= t_exit + 1e-12 or t_exit > t1:
            break
        if tmx < tmy:
            cx += stepx
            tmx += tdx
            if cx < 0 or cx >= nx:
                break
        else:
            cy += stepy
            tmy += tdy
            if cy < 0 or cy >= ny:
                break
    if best > tmax:
        return math.inf
    return best


@njit(cache=True)
def cast_rays(ox, oy, dxs, dys, tmax, ex1, ey1, ex2, ey2, cell_start, cell_items,
              gx0, gy0, h, nx, ny, mark, out):
    """Fill ``out[i]`` with the free distance along ray i, capped at tmax.

    When the whole disk the rays can reach lies inside one cell (the common
    case: cells are about the size of an edge, rays are short), every walk
    would test that cell's edges and stop, so the rays test them directly:
    the same edges, the same arithmetic, the same readings, without each
    ray's clipping and stepping set-up.
    """
    n = dxs.shape[0]
    cx = int(math.floor((ox - gx0) / h))
    cy = int(math.floor((oy - gy0) / h))
    if 0 <= cx < nx and 0 <= cy < ny:
        margin = tmax * (1.0 + 1e-9) + 1e-9 * h
        x_lo = gx0 + cx * h
        y_lo = gy0 + cy * h
        if (ox - x_lo > margin and (x_lo + h) - ox > margin and oy - y_lo > margin
                and (y_lo + h) - oy > margin):
            c = cy * nx + cx
            for i in range(n):
                best = math.inf
                for k in range(cell_start[c], cell_start[c + 1]):
                    e = cell_items[k]
                    t = _ray_edge(ox, oy, dxs[i], dys[i], ex1[e], ey1[e], ex2[e], ey2[e])
                    if t < best:
                        best = t
                out[i] = min(best, tmax)
            return
    stamp = mark[-1]
    for i in range(dxs.shape[0]):
        stamp += 1
        t = _first_hit(ox, oy, dxs[i], dys[i], tmax, ex1, ey1, ex2, ey2,
                       cell_start, cell_items, gx0, gy0, h, nx, ny, stamp, mark)
        out[i] = min(t, tmax)
    mark[-1] = stamp


@njit(cache=True)
def segment_hits(ax, ay, bx, by, ex1, ey1, ex2, ey2, cell_start, cell_items,
                 gx0, gy0, h, nx, ny, mark):
    """True when the closed segment ab touches any edge."""
    lx = bx - ax
    ly = by - ay
    length = math.sqrt(lx * lx + ly * ly)
    if length == 0.0:
        return False
    stamp = mark[-1] + 1
    mark[-1] = stamp
    t = _first_hit(ax, ay, lx / length, ly / length, length, ex1, ey1, ex2, ey2,
                   cell_start, cell_items, gx0, gy0, h, nx, ny, stamp, mark)
    return t <= length


@njit(cache=True)
def brute_cast(ox, oy, dxs, dys, tmax, edges, out):
    """Like :func:`cast_rays` but against every edge of ``edges`` (E, 4): for a few movers."""
    for i in range(dxs.shape[0]):
        best = tmax
        for e in range(edges.shape[0]):
            t = _ray_edge(ox, oy, dxs[i], dys[i], edges[e, 0], edges[e, 1], edges[e, 2],
                          edges[e, 3])
            if t < best:
                best = t
        out[i] = best


@njit(cache=True)
def brute_segment_hits(ax, ay, bx, by, edges):
    lx = bx - ax
    ly = by - ay
    length = math.sqrt(lx * lx + ly * ly)
    if length == 0.0:
        # a point: on an edge?
        for e in range(edges.shape[0]):
            if _ray_edge(ax, ay, 1.0, 0.0, edges[e, 0], edges[e, 1], edges[e, 2],
                         edges[e, 3]) == 0.0:
                return True
        return False
    dx, dy = lx / length, ly / length
    for e in range(edges.shape[0]):
        if _ray_edge(ax, ay, dx, dy, edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]) <= length:
            return True
    return False


def warm_up() -> None:
    """Compile the kernels once (they are cached on disk afterwards)."""
    e = np.array([0.0, 1.0])
    cs = np.array([0, 1], dtype=np.int64)
    ci = np.array([0], dtype=np.int64)
    mark = np.zeros(3, dtype=np.int64)
    out = np.zeros(1)
    cast_rays(-1.0, 0.5, np.array([1.0]), np.array([0.0]), 5.0, e[:1], e[:1],
              e[:1], e[1:], cs, ci, -2.0, -2.0, 4.0, 1, 1, mark, out)
    segment_hits(-1.0, 0.5, 1.0, 0.5, e[:1], e[:1], e[:1], e[1:], cs, ci,
                 -2.0, -2.0, 4.0, 1, 1, mark)
    edges = np.array([[0.0, 0.0, 0.0, 1.0]])
    brute_cast(-1.0, 0.5, np.array([1.0]), np.array([0.0]), 5.0, edges, out)
    brute_segment_hits(-1.0, 0.5, 1.0, 0.5, edges)
