"""Exact line of sight on an occupancy grid's cells: one text, run readable and compiled.

The any-angle grid optimum (:mod:`nspmr.evaluation.grid_optimum`, where the rules a-c
are derived) asks whether a segment between grid points is the limit of collision-free
moves.  These functions are plain Python that numba can compile: the readable optimum
(``NSPMR_REFERENCE=1``) calls them as they are, and :mod:`nspmr.kernels.visibility`
compiles the very same lines (``register_jitable``, ``njit``), so that the two forms
cannot drift apart.  This module imports no numba.
"""

from __future__ import annotations

import math

import numpy as np


def blocked_at(occ: np.ndarray, i: int, j: int) -> bool:
    """Whether cell (i, j) is blocked; everything outside the grid is."""
    ny, nx = occ.shape
    return i < 0 or j < 0 or i >= nx or j >= ny or bool(occ[j, i])


def vertex_ok(occ, x: int, y: int, sx: int, sy: int) -> bool:
    """Rule (c): at grid vertex (x, y), passed in direction signs (sx, sy), the cells on
    one side of the segment are free."""
    ll, lr = blocked_at(occ, x - 1, y - 1), blocked_at(occ, x, y - 1)
    ul, ur = blocked_at(occ, x - 1, y), blocked_at(occ, x, y)
    if sy == 0:                                  # along the horizontal line y
        return (not ul and not ur) or (not ll and not lr)
    if sx == 0:                                  # along the vertical line x
        return (not ll and not ul) or (not lr and not ur)
    if sx == sy:                                 # up-right or down-left: sides UL, LR
        return not ul or not lr
    return not ll or not ur                      # up-left or down-right: sides LL, UR


def line_of_sight(occ: np.ndarray, ax: float, ay: float, bx: float, by: float) -> bool:
    """Whether the segment a-b (cell units) is the limit of collision-free moves.

    The segment is cut where it crosses grid lines; each open piece must lie in a
    free cell (or, along a grid line, beside one), and each grid vertex inside
    the segment must leave a side free (rules a-c of :mod:`nspmr.evaluation.grid_optimum`).  The
    end points themselves are not tested (a corner touches its own cell).
    Crossings are ordered by exact products, so that a segment through grid
    vertices (corner to corner, centre to centre) finds them exactly.
    """
    ax, ay, bx, by = float(ax), float(ay), float(bx), float(by)
    dx, dy = bx - ax, by - ay
    sx = int(dx > 0) - int(dx < 0)
    sy = int(dy > 0) - int(dy < 0)
    if sx == 0 and sy == 0:
        return True
    on_x = sx == 0 and ax == math.floor(ax)      # along the vertical grid line x = ax
    on_y = sy == 0 and ay == math.floor(ay)
    ci = int(math.floor(ax)) if sx >= 0 else int(math.ceil(ax)) - 1
    cj = int(math.floor(ay)) if sy >= 0 else int(math.ceil(ay)) - 1
    adx, ady = abs(dx), abs(dy)
    while True:
        # the open piece now being walked lies in cell (ci, cj), or along a line beside it
        if on_x:
            if blocked_at(occ, ci - 1, cj) and blocked_at(occ, ci, cj):
                return False
        elif on_y:
            if blocked_at(occ, ci, cj - 1) and blocked_at(occ, ci, cj):
                return False
        elif blocked_at(occ, ci, cj):
            return False
        nxl = ci + 1 if sx > 0 else ci           # the next vertical line ahead
        nyl = cj + 1 if sy > 0 else cj
        hit_x = sx != 0 and (nxl - bx) * sx < 0  # crossed strictly before b
        hit_y = sy != 0 and (nyl - by) * sy < 0
        if not hit_x and not hit_y:
            return True
        if hit_x and hit_y:
            kx = (nxl - ax) * sx * ady           # t at the line, times |dx| |dy|
            ky = (nyl - ay) * sy * adx
            hit_x, hit_y = kx <= ky, ky <= kx
        if hit_x and hit_y:                      # through the vertex (nxl, nyl)
            if not vertex_ok(occ, nxl, nyl, sx, sy):
                return False
            ci += sx
            cj += sy
        elif hit_x:
            if on_y and not vertex_ok(occ, nxl, int(ay), sx, 0):
                return False
            ci += sx
        else:
            if on_x and not vertex_ok(occ, int(ax), nyl, 0, sy):
                return False
            cj += sy


def supporting(dx: float, dy: float, qx: int, qy: int) -> bool:
    """Whether the line of direction (dx, dy) through a corner supports its blocked cell,
    which lies in quadrant (qx, qy) of the corner (signs of the cell's side)."""
    return dx * dy * qx * qy <= 0
