"""nspmr-m's graph for the compiled search core, compiled (numba).

Twins of :class:`nspmr.planners.nspmr_m.search.Search` (``__init__`` and ``change``) and of
``NSPMRM.best_step`` over ``Search.successors``, on the arrays of
:mod:`nspmr.kernels.search`.  The region is the search box with its frame of one node
(``ri0, rj0`` = the frame's origin, ``rh`` = H, ``rw`` = W); ``gra[OPEN]`` holds the
blocked directions of each node, ``gra[PEN]`` its suspect penalty, ``gra[GOALW]`` its goal
link's cost (-1: none, INF: cut), ``gc[0]`` the link nodes in the reference's dict order.
A memory node is ``i * 2**20 + j`` (:mod:`nspmr.planners.nspmr_m.memory`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .nspmr import py_hypot, py_round9
from .search import compute_shortest_path, initialize, move_start, update_edge
from .search_graph import (
    DI,
    DJ,
    GOALW,
    INF,
    OPEN,
    PEN,
    RH,
    RI0,
    RJ0,
    RW,
    SIDE,
    G,
    add,
    dn,
    goal_of,
    lattice_cost,
)

_M = 1 << 20
_HALF = _M // 2
_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def local(sc, n):
    """``Search.local``: the node of memory node n, or -1 outside the box."""
    i = (n + _HALF) // _M
    j = n - i * _M
    li = i - sc[RI0]
    lj = j - sc[RJ0]
    if 1 <= li <= sc[RW] - 2 and 1 <= lj <= sc[RH] - 2:
        return li * sc[RH] + lj
    return -1


@njit(cache=True)
def _mdn(k):
    return DI[k] * _M + DJ[k]


@njit(cache=True)
def _frame_edge(sc, a, k):
    w, hh = sc[RW], sc[RH]
    li, lj = a // hh, a % hh
    ni, nj = li + DI[k], lj + DJ[k]
    return (ni <= 0 or nj <= 0 or ni >= w - 1 or nj >= hh - 1 or
            li <= 0 or lj <= 0 or li >= w - 1 or lj >= hh - 1)


@njit(cache=True)
def lattice_setup(sc, cel, gra, gc, fp, hp, blocked, suspects, penalty):
    """``Search.__init__`` after the box: the frame, the memory's blocked edges and suspect
    points, then the first search.  The links are already in ``gra[GOALW]`` and ``gc``."""
    w, hh = sc[RW], sc[RH]
    for li in range(1, w - 1):
        for lj in range(1, hh - 1):
            if li == 1 or lj == 1 or li == w - 2 or lj == hh - 2:
                m = 0
                for k in range(8):
                    ni, nj = li + DI[k], lj + DJ[k]
                    if ni <= 0 or nj <= 0 or ni >= w - 1 or nj >= hh - 1:
                        m |= 1 << k
                gra[OPEN, li * hh + lj] |= m
    for e in range(blocked.shape[0]):
        n, k = blocked[e] >> 2, blocked[e] & 3
        a, b = local(sc, n), local(sc, n + _mdn(k))
        if a >= 0 and b >= 0:
            gra[OPEN, a] |= 1 << k
            gra[OPEN, b] |= 1 << (k + 4)
    for e in range(suspects.shape[0]):
        a = local(sc, suspects[e])
        if a >= 0:
            gra[PEN, a] = penalty
    hp = initialize(sc, cel, gc, fp, hp)
    return compute_shortest_path(sc, cel, gra, gc, fp, hp)


@njit(cache=True)
def _edge_to(sc, gra, a, k, c_old, cu, cv, co, cn, n):
    c_new = lattice_cost(sc, gra, a, k)
    if c_new != c_old:
        b = a + dn(sc, k)
        cu[n], cv[n], co[n], cn[n] = a, b, c_old, c_new
        cu[n + 1], cv[n + 1], co[n + 1], cn[n + 1] = b, a, c_old, c_new
        return n + 2
    return n


@njit(cache=True)
def lattice_change(sc, cel, gra, gc, fp, hp, edges, links, sus_nodes, sus_now, freed,
                   penalty):
    """``Search.change``: Fig. 4's loop over the changed edge costs (not the search)."""
    goal = goal_of(sc)
    move_start(sc, gc, fp)
    cap = 2 * edges.shape[0] + 2 * freed.shape[0] + links.shape[0] + 26 * sus_nodes.shape[0]
    cu = np.empty(cap + 4, dtype=np.int64)
    cv = np.empty(cap + 4, dtype=np.int64)
    co = np.empty(cap + 4, dtype=np.int64)
    cn = np.empty(cap + 4, dtype=np.int64)
    n = 0
    for e in range(edges.shape[0]):                  # cost up to infinity
        m, k = edges[e] >> 2, edges[e] & 3
        a, b = local(sc, m), local(sc, m + _mdn(k))
        if a < 0 or b < 0 or gra[OPEN, a] >> k & 1:
            continue
        c_old = lattice_cost(sc, gra, a, k)
        gra[OPEN, a] |= 1 << k
        gra[OPEN, b] |= 1 << (k + 4)
        n = _edge_to(sc, gra, a, k, c_old, cu, cv, co, cn, n)
    for e in range(freed.shape[0]):                  # cost down from infinity
        m, k = freed[e] >> 2, freed[e] & 3
        a, b = local(sc, m), local(sc, m + _mdn(k))
        if a < 0 or b < 0 or not gra[OPEN, a] >> k & 1 or _frame_edge(sc, a, k):
            continue
        gra[OPEN, a] &= ~(1 << k)
        gra[OPEN, b] &= ~(1 << (k + 4))
        n = _edge_to(sc, gra, a, k, INF, cu, cv, co, cn, n)
    for e in range(links.shape[0]):                  # a goal link is cut
        a = local(sc, links[e])
        if a < 0 or gra[GOALW, a] < 0 or gra[GOALW, a] == INF:
            continue
        c_old = gra[GOALW, a] + gra[PEN, a]
        gra[GOALW, a] = INF
        cu[n], cv[n], co[n], cn[n] = a, goal, c_old, INF
        n += 1
    ok = np.empty(12, dtype=np.int64)
    ov = np.empty(12, dtype=np.int64)
    oc = np.empty(12, dtype=np.int64)
    for e in range(sus_nodes.shape[0]):              # the costs at a point go up, or down
        u = local(sc, sus_nodes[e])
        new_pen = penalty if sus_now[e] else 0
        if u < 0 or gra[PEN, u] == new_pen:
            continue
        no = 0
        for k in range(8):
            ov[no], ok[no], oc[no] = u, k, lattice_cost(sc, gra, u, k)
            no += 1
        if sc[SIDE]:                                 # the diagonals beside u
            for a in (0, 2, 4, 6):
                v = u + dn(sc, a)
                if 0 <= v < goal:
                    ov[no], ok[no], oc[no] = v, (a + 3) & 7, lattice_cost(sc, gra, v, (a + 3) & 7)
                    no += 1
        c_goal = gra[GOALW, u]
        has_goal = c_goal >= 0 and c_goal != INF
        old_goal = c_goal + gra[PEN, u] if has_goal else 0
        gra[PEN, u] = new_pen
        for q in range(no):
            if oc[q] < INF:
                n = _edge_to(sc, gra, ov[q], ok[q], oc[q], cu, cv, co, cn, n)
        if has_goal:
            cu[n], cv[n], co[n], cn[n] = u, goal, old_goal, c_goal + new_pen
            n += 1
    mt = np.empty(16, dtype=np.int64)
    mc = np.empty(16, dtype=np.int64)
    for e in range(n):
        hp = update_edge(sc, cel, gra, gc, fp, hp, cu[e], cv[e], co[e], cn[e], mt, mc)
    return hp


@njit(cache=True)
def best_step(sc, cel, gra, fp, s, theta_d, by_distance, restricted, exclude):
    """``NSPMRM.best_step``: (found, k, t, cost) of argmin c + g over ``successors(s)``,
    ties by distance to the goal (then k) or by bearing; ``restricted``: only the lattice
    moves whose bit is clear in ``exclude``."""
    goal = goal_of(sc)
    found = False
    bk, bt, bcost = 0, 0, INF
    b1, b2 = 0.0, 0
    for q in range(9):
        if q == 0:
            w = gra[GOALW, s]
            if w < 0 or w >= INF:
                continue
            k, t, cost = -1, goal, w + gra[PEN, s]
        else:
            k = q - 1
            if gra[OPEN, s] >> k & 1:
                continue
            t = s + dn(sc, k)
            cost = add(lattice_cost(sc, gra, s, k), cel[G, t])
        if cost == INF or (restricted and (k < 0 or exclude >> k & 1)):
            continue
        if k < 0:
            key1, key2 = 0.0, 0
        elif by_distance:
            ti = sc[RI0] + t // sc[RH]
            tj = sc[RJ0] + t % sc[RH]
            key1, key2 = py_round9(py_hypot(ti - fp[0], tj - fp[1])), k
        else:
            diff = (k * math.pi / 4 - theta_d) % _TWO_PI
            key1 = py_round9(min(diff, _TWO_PI - diff))
            key2 = 0 if diff <= math.pi + 1e-9 else 1
        if not found or cost < bcost or (cost == bcost and (key1 < b1 or (key1 == b1
                                                                         and key2 < b2))):
            found, bk, bt, bcost, b1, b2 = True, k, t, cost, key1, key2
    return found, bk, bt, bcost


@njit(cache=True)
def off_lattice_points(ranges, cosv, sinv, every, max_range, pitch, i, j):
    """``NSPMRM.off_lattice_hits`` without the memory: the lattice cell (a memory node) of
    each off-lattice ray's obstacle point, in ray order (``cosv``, ``sinv``: Python's
    ``math.cos`` and ``math.sin`` of the ray angles)."""
    out = np.empty(ranges.shape[0], dtype=np.int64)
    m = 0
    for idx in range(ranges.shape[0]):
        r = ranges[idx]
        if idx % every == 0 or r >= max_range:
            continue
        c = cosv[idx]
        sn = sinv[idx]
        x = i + r / pitch * c
        y = j + r / pitch * sn
        if abs(x - math.floor(x) - 0.5) < 1e-6 and abs(y - math.floor(y) - 0.5) < 1e-6:
            continue                                  # on a cell vertex: any of 3 cells
        x = x + 1e-6 * c
        y = y + 1e-6 * sn
        out[m] = np.int64(np.rint(x)) * _M + np.int64(np.rint(y))
        m += 1
    return out[:m]
