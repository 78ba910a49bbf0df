"""The graphs of the compiled search core: the array layout, the heuristics and the
successors of dstar-lite's and field-dstar's cells and nspmr-m's lattice (numba).

The layout (the scalar slots of ``sc``, the rows of ``cel`` and ``gra``), the node
encoding and the conventions (``INF``, saturating sums) are described in
:mod:`nspmr.kernels.search`, the core that uses them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from .cells import box_mask
from .nspmr import py_hypot

# the readable planners' own function, compiled where a kernel calls it
register_jitable(box_mask)

INF = 1 << 62
AXIS = 1_000_000
DIAG = 1_414_214
DI = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
DJ = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
COST = np.array([AXIS, DIAG, AXIS, DIAG, AXIS, DIAG, AXIS, DIAG], dtype=np.int64)
#: DIR[(di + 1) * 3 + (dj + 1)]: the direction of a unit offset
DIR = np.array([5, 4, 3, 6, -1, 2, 7, 0, 1], dtype=np.int64)

# the graphs
DSTAR, FIELD, LATTICE = 0, 1, 2
# sc: the scalar slots
(KM, START, LAST, TIE, HLEN, NOPEN, SEQ, REPLANS, EXPANDED, KEYUPD,
 BI0, BJ0, BI1, BJ1, CI0, CJ0, CI1, CJ1, RI0, RJ0, RW, RH, KIND,
 NBLOCKED, NVISITED, VHITS, ECUT, GECUT, SIDE, NSLOTS) = range(30)
# cel rows
G, RHS, K1, K2, OSEQ = range(5)
# gra rows: OPEN is dstar's open directions (default 0xFF) or the lattice's blocked ones;
# GOALW the goal edge's cost (-1: none); PEN the lattice's suspect penalty; SCR scratch
OPEN, CUT, FLAGS, GOALW, PEN, SCR = range(6)
BLOCKED, VISITED, GCUT = 1, 2, 4
#: field-dstar's 8 pairs (axis, diagonal) of consecutive neighbours, and for a neighbour
#: in direction k the pairs that hold it (rows of PAIRS_WITH index PAIRS)
PAIRS = np.array([[0, 1], [0, 7], [2, 3], [2, 1], [4, 5], [4, 3], [6, 7], [6, 5]],
                 dtype=np.int64)
PAIRS_WITH = np.array([[0, 1], [0, 3], [2, 3], [2, 5], [4, 5], [4, 7], [6, 7], [1, 6]],
                      dtype=np.int64)


@njit(cache=True)
def add(a, b):
    """a + b, saturating at INF (both non-negative)."""
    return INF if a >= INF or b >= INF else a + b


@njit(cache=True)
def goal_of(sc):
    return sc[RW] * sc[RH]


@njit(cache=True)
def gi_of(sc, u):
    """The planner's (i, j) of node u (not the goal)."""
    rh = sc[RH]
    return sc[RI0] + u // rh, sc[RJ0] + u % rh


@njit(cache=True)
def dn(sc, k):
    """The index offset of direction k."""
    return DI[k] * sc[RH] + DJ[k]


# ------------------------------------------------------------------ the heuristics

@njit(cache=True)
def h_cells(sc, fp, ai, aj, bi, bj):
    dx = abs(ai - bi)
    dy = abs(aj - bj)
    if sc[KIND] == FIELD:
        return np.int64(math.floor(fp[2] * py_hypot(float(ai - bi), float(aj - bj))))
    if dx < dy:
        dx, dy = dy, dx
    return AXIS * (dx - dy) + DIAG * dy


@njit(cache=True)
def h(sc, gc, fp, a, b):
    """h(a, b) of the planner's graph (see each planner's ``h``)."""
    goal = goal_of(sc)
    if a == goal:
        a, b = b, a
    if b == goal:
        if a == goal:
            return 0
        ai, aj = gi_of(sc, a)
        if sc[KIND] == LATTICE:
            return np.int64(math.floor(AXIS * py_hypot(ai - fp[0], aj - fp[1])))
        best = INF
        for c in range(gc.shape[1]):
            v = h_cells(sc, fp, ai, aj, gc[0, c], gc[1, c]) + gc[2, c]
            if v < best:
                best = v
        return best
    ai, aj = gi_of(sc, a)
    bi, bj = gi_of(sc, b)
    return h_cells(sc, fp, ai, aj, bi, bj)


# ------------------------------------------------------------------ the grid graphs

@njit(cache=True)
def in_box(sc, i, j):
    return sc[BI0] <= i <= sc[BI1] and sc[BJ0] <= j <= sc[BJ1]


@njit(cache=True)
def open_mask(sc, gra, u):
    """dstar-lite's bit mask of the directions k with c(u, u + DN[k]) finite."""
    i, j = gi_of(sc, u)
    return box_mask(gra[OPEN, u], i, j, sc[BI0], sc[BJ0], sc[BI1], sc[BJ1]) & ~gra[CUT, u]


@njit(cache=True)
def lattice_cost(sc, gra, a, k):
    """nspmr-m's ``_edge_cost``: the edge from a along k, with its suspect penalties."""
    if gra[OPEN, a] >> k & 1:
        return INF
    b = a + dn(sc, k)
    c = COST[k] + gra[PEN, a] + gra[PEN, b]
    if k & 1 and sc[SIDE]:
        c += gra[PEN, a + dn(sc, k - 1)] + gra[PEN, a + dn(sc, (k + 1) & 7)]
    return c


@njit(cache=True)
def succ(sc, gra, gc, u, out_t, out_c):
    """Succ(u) of dstar-lite's or nspmr-m's graph into out_t, out_c; returns the count."""
    goal = goal_of(sc)
    n = 0
    if sc[KIND] == LATTICE:
        if u == goal:
            for c in range(gc.shape[1]):
                s = gc[0, c]
                w = gra[GOALW, s]
                if w < INF:
                    out_t[n] = s
                    out_c[n] = w + gra[PEN, s]
                    n += 1
            return n
        pu = gra[PEN, u]
        m = gra[OPEN, u]
        for k in range(8):
            if not m >> k & 1:
                t = u + dn(sc, k)
                if t < 0 or t >= goal:
                    continue                      # (never: the frame is never entered)
                c = COST[k] + pu + gra[PEN, t]
                if k & 1 and sc[SIDE]:
                    c += gra[PEN, u + dn(sc, k - 1)] + gra[PEN, u + dn(sc, (k + 1) & 7)]
                out_t[n] = t
                out_c[n] = c
                n += 1
        w = gra[GOALW, u]
        if w >= 0 and w < INF:
            out_t[n] = goal
            out_c[n] = w + pu
            n += 1
        return n
    if u == goal:
        for c in range(gc.shape[1]):
            s = (gc[0, c] - sc[RI0]) * sc[RH] + gc[1, c] - sc[RJ0]
            if not gra[FLAGS, s] & (BLOCKED | GCUT):
                out_t[n] = s
                out_c[n] = gc[2, c]
                n += 1
        return n
    m = open_mask(sc, gra, u)
    for k in range(8):
        if m >> k & 1:
            out_t[n] = u + dn(sc, k)
            out_c[n] = COST[k]
            n += 1
    if gra[GOALW, u] >= 0 and not gra[FLAGS, u] & (BLOCKED | GCUT):
        out_t[n] = goal
        out_c[n] = gra[GOALW, u]
        n += 1
    return n


@njit(cache=True)
def dstar_cost(sc, gra, u, v):
    """dstar-lite's ``cost(u, v)`` for neighbours u and v."""
    goal = goal_of(sc)
    if v == goal:
        if gra[FLAGS, u] & (BLOCKED | GCUT):
            return INF
        return gra[GOALW, u]
    if u == goal:
        return dstar_cost(sc, gra, v, u)
    ui, uj = gi_of(sc, u)
    vi, vj = gi_of(sc, v)
    if not (in_box(sc, ui, uj) and in_box(sc, vi, vj)):
        return INF
    if gra[FLAGS, u] & BLOCKED or gra[FLAGS, v] & BLOCKED:
        return INF
    k = DIR[(vi - ui + 1) * 3 + (vj - uj + 1)]
    if k & 1 and (gra[FLAGS, u + dn(sc, k - 1)] & BLOCKED
                   or gra[FLAGS, u + dn(sc, (k + 1) % 8)] & BLOCKED):
        return INF                          # no corner cutting
    if gra[CUT, u] >> k & 1:
        return INF
    return COST[k]


# ------------------------------------------------------------------ Field D*'s ComputeCost

@njit(cache=True)
def square_free(sc, gra, s, s1, s2):
    a = min(min(s, s1), min(s2, s2 - s1 + s))
    lo_i, lo_j = gi_of(sc, a)
    if not (sc[BI0] <= lo_i and lo_i + 1 <= sc[BI1] and sc[BJ0] <= lo_j and lo_j + 1 <= sc[BJ1]):
        return False
    b = a + dn(sc, 0)
    c = a + dn(sc, 2)
    d = a + dn(sc, 1)
    if (gra[FLAGS, a] | gra[FLAGS, b] | gra[FLAGS, c] | gra[FLAGS, d]) & BLOCKED:
        return False
    return not (gra[CUT, a] & 0b0111 or gra[CUT, b] & 0b1100 or gra[CUT, c] & 1)


@njit(cache=True)
def compute_cost(sc, cel, gra, s, ka, kd, mask):
    """field-dstar's ComputeCost(s, s_a, s_b): (cost, y)."""
    s1 = s + dn(sc, ka)
    s2 = s + dn(sc, kd)
    g1 = cel[G, s1]
    g2 = cel[G, s2]
    best = add(AXIS, g1) if mask >> ka & 1 else INF
    where = 0.0
    if g2 == INF:
        return best, where
    diagonal = DIAG + g2 if mask >> kd & 1 else INF
    if diagonal < best:
        best, where = diagonal, 1.0
    if g1 > g2 and square_free(sc, gra, s, s1, s2):
        f = (g1 - g2) / AXIS
        if f < 1.0:
            y = min(f / math.sqrt(1.0 - f * f), 1.0)
            vs = np.int64(np.rint(AXIS * math.sqrt(1.0 + y * y) + (g1 - g2) * (1.0 - y) + g2))
            if vs < best:
                best, where = vs, y
    return best, where
