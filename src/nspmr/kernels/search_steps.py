"""The per-step work around the compiled search core, compiled (numba).

Twins of the readable planners' methods, on the arrays of :mod:`nspmr.kernels.search`
(see its docstring for the layout and the node encoding):

* ``dstar-lite`` (and ``field-dstar``, its subclass): :func:`scan` (``DStarLite.scan``),
  :func:`learn` (``change_costs`` and the search; Field D*'s corners of a cut edge too),
  :func:`choose` (``DStarLite.choose``), :func:`remap` (the region grows with the box);
* ``field-dstar``'s path extraction: :mod:`nspmr.kernels.search_field`;
* ``nspmr-m``: :func:`~nspmr.kernels.search_lattice.lattice_setup` (``Search.__init__``), :func:`~nspmr.kernels.search_lattice.lattice_change`
  (``Search.change``) and :func:`~nspmr.kernels.search_lattice.best_step` (``NSPMRM.best_step`` over
  ``Search.successors``).

The same floating-point operations in the same order as the readable methods, with
CPython's ``math.hypot`` (:func:`~nspmr.kernels.nspmr.py_hypot`) where they use it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .nspmr import py_hypot
from .search import compute_shortest_path, move_start, update_edge, update_state
from .search_field import settle
from .search_graph import (
    BI0,
    BI1,
    BJ0,
    BJ1,
    BLOCKED,
    CI0,
    CI1,
    CJ0,
    CJ1,
    CUT,
    DI,
    DIR,
    DJ,
    ECUT,
    FIELD,
    FLAGS,
    GCUT,
    GECUT,
    GOALW,
    HLEN,
    INF,
    K1,
    K2,
    KIND,
    LAST,
    NBLOCKED,
    OPEN,
    OSEQ,
    RH,
    RHS,
    RI0,
    RJ0,
    RW,
    SCR,
    START,
    VHITS,
    VISITED,
    G,
    add,
    dn,
    dstar_cost,
    gi_of,
    goal_of,
)

_NUDGE = 1e-6
_VERTEX_TOL = 1e-6
_EPS = 1e-9
_TWO_PI = 2.0 * math.pi


# ------------------------------------------------------------------ dstar-lite

@njit(cache=True)
def scan(sc, gra, ranges, max_range, cosa, sina, ox, oy, size):
    """``DStarLite.scan``: the (i, j) of the cells newly shown blocked, sorted, unique."""
    n = ranges.shape[0]
    keys = np.empty(n, dtype=np.int64)
    m = 0
    for r_i in range(n):
        if not ranges[r_i] < max_range:
            continue
        r = ranges[r_i] / size
        c = cosa[r_i]
        s = sina[r_i]
        fx = ox + r * c
        fy = oy + r * s
        if abs(fx - np.rint(fx)) < _VERTEX_TOL and abs(fy - np.rint(fy)) < _VERTEX_TOL:
            sc[VHITS] += 1
            continue
        ci = np.int64(math.floor(fx + _NUDGE * c))
        cj = np.int64(math.floor(fy + _NUDGE * s))
        keys[m] = (ci + (1 << 30)) * (1 << 31) + (cj + (1 << 30))
        m += 1
    for e in range(1, m):                         # insertion sort: a few dozen keys
        x = keys[e]
        q = e - 1
        while q >= 0 and keys[q] > x:
            keys[q + 1] = keys[q]
            q -= 1
        keys[q + 1] = x
    out = np.empty((m, 2), dtype=np.int64)
    k = 0
    last = -1
    rw, rh, ri0, rj0 = sc[RW], sc[RH], sc[RI0], sc[RJ0]
    for e in range(m):
        if keys[e] == last:
            continue
        last = keys[e]
        i = keys[e] // (1 << 31) - (1 << 30)
        j = keys[e] % (1 << 31) - (1 << 30)
        if ri0 <= i < ri0 + rw and rj0 <= j < rj0 + rh:
            if gra[FLAGS, (i - ri0) * rh + j - rj0] & (BLOCKED | VISITED):
                continue                          # known blocked, or the robot stood there
        out[k, 0] = i
        out[k, 1] = j
        k += 1
    return out[:k]


@njit(cache=True)
def remap(sc, cel, gra, hp, ri0, rj0, rw, rh):
    """The same state on a larger region [ri0, ri0 + rw) x [rj0, rj0 + rh)."""
    n_old = sc[RW] * sc[RH]
    n = rw * rh
    cel2 = np.empty((cel.shape[0], n + 1), dtype=np.int64)
    gra2 = np.zeros((gra.shape[0], n + 1), dtype=np.int64)
    for v in range(n):
        cel2[G, v] = INF
        cel2[RHS, v] = INF
        cel2[K1, v] = 0
        cel2[K2, v] = 0
        cel2[OSEQ, v] = -1
        gra2[OPEN, v] = 0xFF
        gra2[GOALW, v] = -1
    for f in range(cel.shape[0]):
        cel2[f, n] = cel[f, n_old]
    for f in range(gra.shape[0]):
        gra2[f, n] = gra[f, n_old]
    di = sc[RI0] - ri0
    dj = sc[RJ0] - rj0
    orh = sc[RH]
    for u in range(n_old):
        v = (u // orh + di) * rh + u % orh + dj
        for f in range(cel.shape[0]):
            cel2[f, v] = cel[f, u]
        for f in range(gra.shape[0]):
            gra2[f, v] = gra[f, u]
    for e in range(sc[HLEN]):
        u = hp[3, e]
        hp[3, e] = n if u == n_old else (u // orh + di) * rh + u % orh + dj
    for s in (START, LAST):
        u = sc[s]
        sc[s] = n if u == n_old else (u // orh + di) * rh + u % orh + dj
    sc[RI0], sc[RJ0], sc[RW], sc[RH] = ri0, rj0, rw, rh
    return cel2, gra2


@njit(cache=True)
def _mark(sc, gra, u, v, goal):
    """Mark the directed edge (u, v) as recorded; False if it already was."""
    if v == goal:
        w, bit = u, 8
    elif u == goal:
        w, bit = v, 9
    else:
        ui, uj = gi_of(sc, u)
        vi, vj = gi_of(sc, v)
        w, bit = u, DIR[(vi - ui + 1) * 3 + (vj - uj + 1)]
    if gra[SCR, w] >> bit & 1:
        return False
    gra[SCR, w] |= 1 << bit
    return True


@njit(cache=True)
def _consider(sc, gra, u, v, goal, eu, ev, ec, n):
    if _mark(sc, gra, u, v, goal):
        _mark(sc, gra, v, u, goal)
        eu[n], ev[n], ec[n] = u, v, dstar_cost(sc, gra, u, v)
        eu[n + 1], ev[n + 1], ec[n + 1] = v, u, dstar_cost(sc, gra, v, u)
        return n + 2
    return n


@njit(cache=True)
def _close(sc, gra, b):
    gra[OPEN, b] = 0
    for k in range(8):
        n = b + dn(sc, k)
        back = (k + 4) % 8
        m = gra[OPEN, n] & ~(1 << back)
        if k % 2 == 0:
            m &= ~(1 << (back + 1) % 8) & ~(1 << (back + 7) % 8)
        gra[OPEN, n] = m


@njit(cache=True)
def _entering(sc, gra, cel, old, near, goal, eu, ev, ec, n):
    """The entering cells' edges that can lower an rhs (``change_costs``), recorded."""
    for j in range(near[1], near[3] + 1):
        if old[1] <= j <= old[3]:
            a0, a1, b0, b1 = near[0], old[0] - 1, old[2] + 1, near[2]   # the two side strips
        else:
            a0, a1, b0, b1 = near[0], near[2], 1, 0                       # the whole row
        for part in range(2):
            lo, hi = (a0, a1) if part == 0 else (b0, b1)
            for i in range(lo, hi + 1):
                c = (i - sc[RI0]) * sc[RH] + j - sc[RJ0]
                for k in range(8):
                    t = c + dn(sc, k)
                    ti, tj = i + DI[k], j + DJ[k]
                    if cel[G, t] != INF and old[0] <= ti <= old[2] and old[1] <= tj <= old[3]:
                        if _mark(sc, gra, c, t, goal):
                            eu[n], ev[n], ec[n] = c, t, INF
                            n += 1
    return n


@njit(cache=True)
def _boxes(sc, cells, edges):
    """``change_costs``'s boxes: (old: the box now, core: the core grown by the cells and
    the edges' cells, new: that core widened by one, near: old widened by one, within new,
    whether the box grew)."""
    nc = cells.shape[0]
    ne = edges.shape[0]
    old = np.empty(4, dtype=np.int64)
    core = np.empty(4, dtype=np.int64)
    new = np.empty(4, dtype=np.int64)
    near = np.empty(4, dtype=np.int64)
    for q in range(4):
        old[q] = sc[BI0 + q]
        core[q] = sc[CI0 + q]
    for e in range(nc + 2 * ne):
        u = cells[e] if e < nc else edges[(e - nc) // 2, (e - nc) % 2]
        i, j = gi_of(sc, u)
        core[0], core[1] = min(core[0], i), min(core[1], j)
        core[2], core[3] = max(core[2], i), max(core[3], j)
    new[0], new[1], new[2], new[3] = core[0] - 1, core[1] - 1, core[2] + 1, core[3] + 1
    near[0], near[1] = max(new[0], old[0] - 1), max(new[1], old[1] - 1)
    near[2], near[3] = min(new[2], old[2] + 1), min(new[3], old[3] + 1)
    grew = nc + ne > 0 and not (new[0] == old[0] and new[1] == old[1] and new[2] == old[2]
                                and new[3] == old[3])
    return old, core, new, near, grew


@njit(cache=True)
def _record(sc, cel, gra, cells, edges, goal_edge, goal, old, near, grew):
    """Every directed edge whose cost may change, with its old cost c_old: (eu, ev, ec, n),
    the edges (eu[e], ev[e]) of cost ec[e] for e < n, in ``change_costs``'s order."""
    nc = cells.shape[0]
    ne = edges.shape[0]
    cap = 30 * nc + 2 * ne + 4
    if grew:
        cap += 8 * (2 * (near[2] - near[0] + near[3] - near[1]) + 8)
    eu = np.empty(cap, dtype=np.int64)
    ev = np.empty(cap, dtype=np.int64)
    ec = np.empty(cap, dtype=np.int64)
    n = 0
    for e in range(nc):
        b = cells[e]
        for k in range(8):
            n = _consider(sc, gra, b, b + dn(sc, k), goal, eu, ev, ec, n)
        if gra[GOALW, b] >= 0:
            n = _consider(sc, gra, b, goal, goal, eu, ev, ec, n)
        ea, na, wa, sa = b + dn(sc, 0), b + dn(sc, 2), b + dn(sc, 4), b + dn(sc, 6)
        n = _consider(sc, gra, ea, na, goal, eu, ev, ec, n)
        n = _consider(sc, gra, na, wa, goal, eu, ev, ec, n)
        n = _consider(sc, gra, wa, sa, goal, eu, ev, ec, n)
        n = _consider(sc, gra, sa, ea, goal, eu, ev, ec, n)
    for e in range(ne):
        n = _consider(sc, gra, edges[e, 0], edges[e, 1], goal, eu, ev, ec, n)
    if goal_edge >= 0:
        n = _consider(sc, gra, goal_edge, goal, goal, eu, ev, ec, n)
    if nc + ne > 0 and grew:
        n = _entering(sc, gra, cel, old, near, goal, eu, ev, ec, n)
    return eu, ev, ec, n


@njit(cache=True)
def _apply(sc, gra, cells, edges, goal_edge, eu, ev, n):
    """The new knowledge into the graph: the scratch marks of the recorded edges go, the
    cells are blocked and closed, the edges and the goal edge cut."""
    nc = cells.shape[0]
    ne = edges.shape[0]
    for e in range(n):
        u, v = eu[e], ev[e]
        gra[SCR, u] = 0
        gra[SCR, v] = 0
    for e in range(nc):
        b = cells[e]
        if not gra[FLAGS, b] & BLOCKED:
            sc[NBLOCKED] += 1
        gra[FLAGS, b] |= BLOCKED
    for e in range(nc):
        _close(sc, gra, cells[e])
    for e in range(ne):
        u, v = edges[e, 0], edges[e, 1]
        ui, uj = gi_of(sc, u)
        vi, vj = gi_of(sc, v)
        gra[CUT, u] |= 1 << DIR[(vi - ui + 1) * 3 + (vj - uj + 1)]
        gra[CUT, v] |= 1 << DIR[(ui - vi + 1) * 3 + (uj - vj + 1)]
        sc[ECUT] += 1
    if goal_edge >= 0:
        gra[FLAGS, goal_edge] |= GCUT
        sc[GECUT] += 1


@njit(cache=True)
def _cut_squares(sc, cel, gra, gc, fp, hp, edges, mt, mc):
    """Field D*'s ``learn``: the other corners of the squares beside each cut edge."""
    for e in range(edges.shape[0]):
        u, v = edges[e, 0], edges[e, 1]
        ui, uj = gi_of(sc, u)
        vi, vj = gi_of(sc, v)
        for ci in range(min(ui, vi) - 1, max(ui, vi) + 2):
            for cj in range(min(uj, vj) - 1, max(uj, vj) + 2):
                s = (ci - sc[RI0]) * sc[RH] + cj - sc[RJ0]
                if s != u and s != v:
                    hp = update_state(sc, cel, gra, gc, fp, hp, s, mt, mc)
    return hp


@njit(cache=True)
def learn(sc, cel, gra, gc, fp, hp, cells, edges, goal_edge):
    """``learn``: change_costs (Fig. 4's scan of changed edge costs) and the search.

    ``cells`` (local indices, sorted), ``edges`` (pairs of local indices), ``goal_edge``
    (a local index or -1).  The region must already hold the new box, widened by 2.
    """
    goal = goal_of(sc)
    move_start(sc, gc, fp)
    old, core, new, near, grew = _boxes(sc, cells, edges)
    eu, ev, ec, n = _record(sc, cel, gra, cells, edges, goal_edge, goal, old, near, grew)
    if cells.shape[0] + edges.shape[0] > 0:
        sc[CI0], sc[CJ0], sc[CI1], sc[CJ1] = core[0], core[1], core[2], core[3]
        sc[BI0], sc[BJ0], sc[BI1], sc[BJ1] = new[0], new[1], new[2], new[3]
    _apply(sc, gra, cells, edges, goal_edge, eu, ev, n)
    mt = np.empty(16, dtype=np.int64)
    mc = np.empty(16, dtype=np.int64)
    for e in range(n):
        u, v, c_old = eu[e], ev[e], ec[e]
        if c_old == INF and cel[G, v] == INF:
            continue
        hp = update_edge(sc, cel, gra, gc, fp, hp, u, v, c_old, dstar_cost(sc, gra, u, v), mt, mc)
    if sc[KIND] == FIELD:                       # KIND: Field D*'s squares beside a cut edge
        hp = _cut_squares(sc, cel, gra, gc, fp, hp, edges, mt, mc)
    return compute_shortest_path(sc, cel, gra, gc, fp, hp)


@njit(cache=True)
def choose(sc, cel, gra, fp):
    """``DStarLite.choose``: the direction of argmin c(s_start, s') + g(s'); -1 if none."""
    here = sc[START]
    gx, gy = fp[0], fp[1]
    best, best_value, best_d = -1, INF, math.inf
    hi, hj = gi_of(sc, here)
    for k in range(8):
        t = here + dn(sc, k)
        value = add(dstar_cost(sc, gra, here, t), cel[G, t])
        if value == INF:
            continue
        d = py_hypot(hi + DI[k] - gx, hj + DJ[k] - gy)
        if value < best_value or (value == best_value and d < best_d - _EPS):
            best, best_value, best_d = k, value, d
    return best


# ------------------------------------------------------------------ one call per step

@njit(cache=True)
def fit(sc, cel, gra, hp, pi, pj):
    """Grow the region when the box grown by the points (pi, pj) would come within 2 of its
    edge: (cel, gra), remapped onto a region with a margin of a quarter of the box."""
    if pi.shape[0] == 0:
        return cel, gra
    i0, j0, i1, j1 = sc[CI0], sc[CJ0], sc[CI1], sc[CJ1]
    for e in range(pi.shape[0]):
        i0, i1 = min(i0, pi[e]), max(i1, pi[e])
        j0, j1 = min(j0, pj[e]), max(j1, pj[e])
    i0, j0, i1, j1 = i0 - 1, j0 - 1, i1 + 1, j1 + 1
    ri0, rj0, rw, rh = sc[RI0], sc[RJ0], sc[RW], sc[RH]
    if ri0 + 2 <= i0 and rj0 + 2 <= j0 and i1 <= ri0 + rw - 3 and j1 <= rj0 + rh - 3:
        return cel, gra
    i0, j0 = min(i0, ri0 + 2), min(j0, rj0 + 2)
    i1, j1 = max(i1, ri0 + rw - 3), max(j1, rj0 + rh - 3)
    m = max(8, (i1 - i0) // 4, (j1 - j0) // 4)
    return remap(sc, cel, gra, hp, i0 - m, j0 - m, i1 - i0 + 1 + 2 * m, j1 - j0 + 1 + 2 * m)


@njit(cache=True)
def learn_ij(sc, cel, gra, gc, fp, hp, cij, eij, goal_edge):
    """:func:`learn` from the planner's (i, j): cells ``cij`` (n, 2), edges ``eij``
    (m, 4: ui, uj, vi, vj), ``goal_edge`` (the robot's node's goal edge is cut)."""
    nc, ne = cij.shape[0], eij.shape[0]
    pi = np.empty(nc + 2 * ne, dtype=np.int64)
    pj = np.empty(nc + 2 * ne, dtype=np.int64)
    for e in range(nc):
        pi[e], pj[e] = cij[e, 0], cij[e, 1]
    for e in range(ne):
        pi[nc + e], pj[nc + e] = eij[e, 0], eij[e, 1]
        pi[nc + ne + e], pj[nc + ne + e] = eij[e, 2], eij[e, 3]
    cel, gra = fit(sc, cel, gra, hp, pi, pj)
    ri0, rj0, rh = sc[RI0], sc[RJ0], sc[RH]
    cells = np.empty(nc, dtype=np.int64)
    for e in range(nc):
        cells[e] = (pi[e] - ri0) * rh + pj[e] - rj0
    edges = np.empty((ne, 2), dtype=np.int64)
    for e in range(ne):
        edges[e, 0] = (pi[nc + e] - ri0) * rh + pj[nc + e] - rj0
        edges[e, 1] = (pi[nc + ne + e] - ri0) * rh + pj[nc + ne + e] - rj0
    hp = learn(sc, cel, gra, gc, fp, hp, cells, edges, sc[START] if goal_edge else -1)
    return cel, gra, hp


@njit(cache=True)
def sense(sc, cel, gra, gc, fp, hp, hi, hj, ranges, max_range, cosa, sina, ox, oy, size,
          first):
    """``DStarLite.sense`` after the last-move test, and the start of ``act``: s_start =
    cell (hi, hj), the scan, the changed costs and the search (the first search when
    ``first``); Field D*'s ``settle([])``.  Returns (cel, gra, hp, rhs(s_start) is
    infinite, dstar-lite's choice of direction)."""
    u = (hi - sc[RI0]) * sc[RH] + hj - sc[RJ0]
    sc[START] = u
    gra[FLAGS, u] |= VISITED
    cij = scan(sc, gra, ranges, max_range, cosa, sina, ox, oy, size)
    ge = gra[GOALW, u] >= 0 and not gra[FLAGS, u] & GCUT
    if cij.shape[0] > 0 or ge:
        cel, gra, hp = learn_ij(sc, cel, gra, gc, fp, hp, cij, np.empty((0, 4), np.int64),
                                ge)
    elif first:
        hp = compute_shortest_path(sc, cel, gra, gc, fp, hp)
    u = sc[START]
    if sc[KIND] == FIELD:
        hp = settle(sc, cel, gra, gc, fp, hp, np.empty(0, dtype=np.int64), u)
        return cel, gra, hp, cel[RHS, u] == INF, -1
    k = -1 if cel[RHS, u] == INF else choose(sc, cel, gra, fp)
    return cel, gra, hp, cel[RHS, u] == INF, k
