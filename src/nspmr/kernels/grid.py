"""Compiled ray walk over an occupancy grid (Amanatides & Woo 1987).

The grid is in cell units: cell (i, j) is the closed square [i, i+1] x [j, j+1],
``occ[j, i]`` is True when it is blocked, and everything outside the grid is
blocked.  A ray *touches* a cell when it meets its closed square: a ray
through a grid vertex touches all the cells round that vertex, and a ray
along a grid line touches the cells on both sides of it.  Touching a blocked
cell counts as hitting it, as an edge or a corner does in the polygon world.

The walk itself visits the cells whose interiors the ray crosses.  Touching
contacts are found by walking two more rays, offset by 1e-9 cells to either
side: each cell the middle ray only touches is crossed by one of them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_EPS = 1e-9


@njit(cache=True, inline="always")
def _blocked(occ, i, j, nx, ny):
    if i < 0 or j < 0 or i >= nx or j >= ny:
        return True
    return occ[j, i]


@njit(cache=True)
def _point_touches(occ, px, py, nx, ny):
    """True when the point (cell units) lies in or on a blocked cell."""
    for ox in (-_EPS, _EPS):
        for oy in (-_EPS, _EPS):
            if _blocked(occ, int(math.floor(px + ox)), int(math.floor(py + oy)), nx, ny):
                return True
    return False


@njit(cache=True, inline="always")
def _axis_walk(p, d, i):
    """One axis of the walk from cell i at coordinate p: (the step, t at the next cell face,
    t per cell)."""
    if d > 0.0:
        return 1, (i + 1.0 - p) / d, 1.0 / d
    if d < 0.0:
        return -1, (i - p) / d, -1.0 / d
    return 0, math.inf, math.inf


@njit(cache=True)
def _walk(px, py, dx, dy, tmax, occ, nx, ny):
    """Entry parameter of the first blocked cell whose interior the ray crosses, or inf."""
    i = int(math.floor(px))
    j = int(math.floor(py))
    if _blocked(occ, i, j, nx, ny):
        return 0.0
    sx, tmx, tdx = _axis_walk(px, dx, i)
    sy, tmy, tdy = _axis_walk(py, dy, j)
    while True:
        if tmx <= tmy:
            t = tmx
            i += sx
            tmx += tdx
        else:
            t = tmy
            j += sy
            tmy += tdy
        if t > tmax:
            return math.inf
        if _blocked(occ, i, j, nx, ny):
            return t


@njit(cache=True)
def grid_first_hit(px, py, dx, dy, tmax, occ, nx, ny):
    """Parameter t (cell units) where the unit ray first touches a blocked cell, or inf."""
    if _point_touches(occ, px, py, nx, ny):
        return 0.0
    best = _walk(px, py, dx, dy, tmax, occ, nx, ny)
    nxp, nyp = -dy * _EPS, dx * _EPS
    t = _walk(px + nxp, py + nyp, dx, dy, tmax, occ, nx, ny)
    if t < best:
        best = t
    t = _walk(px - nxp, py - nyp, dx, dy, tmax, occ, nx, ny)
    if t < best:
        best = t
    return best


@njit(cache=True)
def grid_cast_rays(px, py, dxs, dys, tmax, occ, nx, ny, out):
    for k in range(dxs.shape[0]):
        out[k] = min(grid_first_hit(px, py, dxs[k], dys[k], tmax, occ, nx, ny), tmax)


@njit(cache=True)
def grid_segment_hits(ax, ay, bx, by, occ, nx, ny):
    lx = bx - ax
    ly = by - ay
    length = math.sqrt(lx * lx + ly * ly)
    if length == 0.0:
        return _point_touches(occ, ax, ay, nx, ny)
    t = grid_first_hit(ax, ay, lx / length, ly / length, length + _EPS, occ, nx, ny)
    return t <= length + _EPS


def warm_up() -> None:
    occ = np.zeros((2, 2), dtype=np.bool_)
    occ[1, 1] = True
    out = np.zeros(1)
    grid_cast_rays(0.5, 0.5, np.array([1.0]), np.array([0.0]), 3.0, occ, 2, 2, out)
    grid_segment_hits(0.5, 0.5, 1.5, 0.5, occ, 2, 2)
