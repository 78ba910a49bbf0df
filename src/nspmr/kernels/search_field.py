"""field-dstar's path extraction on the compiled search core (numba).

Twins of ``FieldDStar.settle``, ``node_target``, ``edge_target`` (``best_exit``,
``min_on_edge``: the golden-section search) and ``next_point``, on the arrays of
:mod:`nspmr.kernels.search`; the same floating-point operations in the same order, with
CPython's ``math.hypot`` (:func:`py_hypot`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .nspmr import py_hypot
from .search import compute_shortest_path, move_start
from .search_graph import (
    INF,
    PAIRS,
    RH,
    RHS,
    RI0,
    RJ0,
    START,
    G,
    compute_cost,
    dn,
    gi_of,
    open_mask,
    square_free,
)

_PHI = (math.sqrt(5.0) - 1.0) / 2.0
AXIS_F = 1_000_000.0


@njit(cache=True)
def settle(sc, cel, gra, gc, fp, hp, nodes, here):
    """``FieldDStar.settle``: make the g of every node a move is read from exact."""
    for e in range(nodes.shape[0]):
        n = nodes[e]
        if cel[G, n] != cel[RHS, n] and n != here:
            sc[START] = n
            move_start(sc, gc, fp)
            hp = compute_shortest_path(sc, cel, gra, gc, fp, hp)
    if sc[START] != here or cel[G, here] != cel[RHS, here]:
        sc[START] = here
        move_start(sc, gc, fp)
        hp = compute_shortest_path(sc, cel, gra, gc, fp, hp)
    return hp


@njit(cache=True)
def _edge_value(cel, a, b, t):
    ga = math.inf if cel[G, a] == INF else float(cel[G, a])
    gb = math.inf if cel[G, b] == INF else float(cel[G, b])
    if t <= 0.0:
        return ga
    if t >= 1.0:
        return gb
    if ga == math.inf or gb == math.inf:
        return math.inf
    return (1.0 - t) * ga + t * gb


@njit(cache=True)
def _f(cel, px, py, x0, y0, x1, y1, e0, e1, t):
    zx = x0 + t * (x1 - x0)
    zy = y0 + t * (y1 - y0)
    return AXIS_F * py_hypot(zx - px, zy - py) + _edge_value(cel, e0, e1, t)


@njit(cache=True)
def _min_on_edge(sc, cel, px, py, e0, e1):
    x0, y0 = gi_of(sc, e0)
    x1, y1 = gi_of(sc, e1)
    bv, bt = _f(cel, px, py, x0, y0, x1, y1, e0, e1, 0.0), 0.0
    v1 = _f(cel, px, py, x0, y0, x1, y1, e0, e1, 1.0)
    if v1 < bv:
        bv, bt = v1, 1.0
    if _edge_value(cel, e0, e1, 0.5) != math.inf:
        lo, hi = 0.0, 1.0
        for _ in range(40):
            m1, m2 = hi - _PHI * (hi - lo), lo + _PHI * (hi - lo)
            if _f(cel, px, py, x0, y0, x1, y1, e0, e1, m1) <= \
                    _f(cel, px, py, x0, y0, x1, y1, e0, e1, m2):
                hi = m2
            else:
                lo = m1
        tm = (lo + hi) / 2
        vm = _f(cel, px, py, x0, y0, x1, y1, e0, e1, tm)
        if vm < bv or (vm == bv and tm < bt):
            bv, bt = vm, tm
    return bv, x0 + bt * (x1 - x0), y0 + bt * (y1 - y0)


@njit(cache=True)
def _target(sc, cel, gra, here, px, py, at_node, used):
    """(found, x, y, how many used nodes): ``node_target`` or ``edge_target``."""
    if at_node:
        best, tx, ty, nu = INF, 0.0, 0.0, 0
        mask = open_mask(sc, gra, here)
        found = False
        for p in range(8):
            ka, kd = PAIRS[p, 0], PAIRS[p, 1]
            v, y = compute_cost(sc, cel, gra, here, ka, kd, mask)
            if v < best:
                a = here + dn(sc, ka)
                b = here + dn(sc, kd)
                ai, aj = gi_of(sc, a)
                bi, bj = gi_of(sc, b)
                best, tx, ty = v, ai + y * (bi - ai), aj + y * (bj - aj)
                used[0], used[1], nu, found = a, b, 2, True
        return found, tx, ty, nu
    # edge_of(p)
    fi, fj = math.floor(px + 1e-9), math.floor(py + 1e-9)
    if abs(px - np.rint(px)) < 1e-7:
        i = np.int64(np.rint(px))
        ai, aj, bi, bj = i, fj, i, fj + 1
    else:
        j = np.int64(np.rint(py))
        ai, aj, bi, bj = fi, j, fi + 1, j
    ri0, rj0, rh = sc[RI0], sc[RJ0], sc[RH]
    a = (ai - ri0) * rh + aj - rj0
    b = (bi - ri0) * rh + bj - rj0
    di, dj = bi - ai, bj - aj
    best_v, tx, ty, nu, found = math.inf, 0.0, 0.0, 0, False
    for side in (1, -1):
        ni, nj = -dj * side, di * side
        c = (ai + ni - ri0) * rh + aj + nj - rj0
        d = (bi + ni - ri0) * rh + bj + nj - rj0
        if not square_free(sc, gra, a, c, d):
            continue
        for q in range(4):
            if q == 0:
                e0, e1 = a, c
            elif q == 1:
                e0, e1 = c, d
            elif q == 2:
                e0, e1 = d, b
            else:
                e0, e1 = a, b
            v, zx, zy = _min_on_edge(sc, cel, px, py, e0, e1)
            if v < best_v:
                best_v, tx, ty, found = v, zx, zy, True
                used[0], used[1], nu = e0, e1, 2
    return found, tx, ty, nu


@njit(cache=True)
def next_point(sc, cel, gra, gc, fp, hp, here, px, py, at_node):
    """``FieldDStar.next_point``: (found, x, y, hp), the next point in cell units."""
    used = np.empty(2, dtype=np.int64)
    found, tx, ty = False, 0.0, 0.0
    for _ in range(4):
        found, tx, ty, nu = _target(sc, cel, gra, here, px, py, at_node, used)
        exact = True
        for e in range(nu):
            if cel[G, used[e]] != cel[RHS, used[e]]:
                exact = False
        if exact:
            break
        hp = settle(sc, cel, gra, gc, fp, hp, used[:nu], here)
    return found, tx, ty, hp
