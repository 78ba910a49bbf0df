"""nspmr-m's guard, compiled (numba).

The twin of :meth:`nspmr.planners.nspmr_m.moving.Movers.tight_moves` (with
``new_faces`` and ``near_face``, which it calls): the same arithmetic in the same
order, ``math.hypot`` as CPython computes it (:func:`nspmr.kernels.nspmr.py_hypot`),
so that the mask and the faces are bit for bit the readable form's.  A face is a row
(n_x, n_y, c) of a float array: the line n . x = c in world coordinates.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .nspmr import py_hypot


@njit(cache=True)
def guard(ranges, max_range, px, py, pitch, gd, before, angles, lens):
    """The guard's mask of tight moves, this scan's faces and those of them that are new.

    Parameters
    ----------
    ranges : float64[8]
        The 8 lattice readings (world units).
    max_range : float
        The sensor's range: a reading below it met an obstacle.
    px, py : float
        The robot's position.
    pitch, gd : float
        The lattice pitch and the guard (in pitches).
    before : float64[m, 3]
        The faces of the last scan.
    angles, lens : float64[8]
        The lattice directions and their lengths (lattice units).

    Returns
    -------
    (int, float64[:, 3], float64[:, 3])
        The bit mask of tight moves, this scan's faces, the new or moved ones.
    """
    xs = np.empty(8)
    ys = np.empty(8)
    hit = np.zeros(8, np.bool_)
    for j in range(8):
        r = ranges[j]
        if r < max_range:
            ang = angles[j]
            xs[j] = px + r * math.cos(ang)
            ys[j] = py + r * math.sin(ang)
            hit[j] = True
    now = np.empty((8, 3))
    new = np.empty((8, 3))
    nn = 0
    nw = 0
    tol = 0.05 * pitch
    for j in range(8):
        j2 = (j + 1) % 8
        if not (hit[j] and hit[j2]):
            continue
        ex = xs[j2] - xs[j]
        ey = ys[j2] - ys[j]
        norm = py_hypot(ex, ey)
        if norm < 1e-12 or norm > 1.1 * min(ranges[j], ranges[j2]):
            continue
        nx = -ey / norm
        ny = ex / norm
        c = nx * xs[j] + ny * ys[j]
        now[nn, 0] = nx
        now[nn, 1] = ny
        now[nn, 2] = c
        nn += 1
        same = False
        for q in range(before.shape[0]):
            if nx * before[q, 0] + ny * before[q, 1] > 0.999 and abs(c - before[q, 2]) < tol:
                same = True
                break
        if not same:
            new[nw, 0] = nx
            new[nw, 1] = ny
            new[nw, 2] = c
            nw += 1
    tight = 0
    if nw:
        g = gd * pitch
        for k in range(8):
            qx = px + lens[k] * pitch * math.cos(angles[k])
            qy = py + lens[k] * pitch * math.sin(angles[k])
            for f in range(nw):
                nx = new[f, 0]
                ny = new[f, 1]
                c = new[f, 2]
                d0 = c - (nx * px + ny * py)
                d = c - (nx * qx + ny * qy)
                if (d > 0) == (d0 > 0) and abs(d) < g and abs(d) <= abs(d0) + 1e-9:
                    tight |= 1 << k
                    break
    return tight, now[:nn].copy(), new[:nw].copy()
