"""The compiled twin of the incremental search core (:mod:`nspmr.planners.search.core`), numba.

The readable core is the reference: this module computes exactly what it computes, for the
three planners that use it (``dstar-lite``, ``field-dstar``, ``nspmr-m``), on flat arrays
instead of dicts.  ``tests/planners/test_search_twin.py`` runs both forms on the same
worlds and demands identical trajectories, statuses and statistics.

One node encoding for all three graphs.  A node is an index into a *region*, a rectangle of
cells (or lattice points) [ri0, ri0 + rw) x [rj0, rj0 + rh) given in the planner's own
integer coordinates: ``idx = (i - ri0) * rh + (j - rj0)``; the goal vertex is
``idx = rw * rh`` (the last slot of every array).  Indices order like (i, j) tuples, as the
planners' own ids do, so every sorted list is in the reference's order.  ``dstar-lite`` and
``field-dstar`` grow their region (:func:`~nspmr.kernels.search_steps.remap`) when the search box outgrows it;
``nspmr-m``'s region is its search box with its frame.

The state is four arrays, passed to every kernel:

* ``sc`` (int64): the scalars, at the slots named below (k_m, s_start, s_last, the heap's
  tie counter and length, the counts, the search box, the region);
* ``cel`` (int64 [5, n + 1]): per node g, rhs, the key it holds in U and its insertion
  number in U (-1: not in U);
* ``gra`` (int64 [6, n + 1]): per node the graph (open or blocked directions, cut
  directions, flags, the goal edge's cost, the suspect penalty, a scratch mask);
* ``hp`` (int64 [4, cap]): U as a binary heap of (k1, k2, tie, node) with lazy deletion.

Identical means the same expansions in the same order, so U is the reference's heap, not a
heap with decrease-key: an entry whose key is not its node's current key is stale and
skipped at the top; ties between equal keys go to the older entry (the tie counter); the
heap is rebuilt, with fresh ties in the order the nodes entered U (Python's dict order),
once it holds more than 4 |U| + 1024 entries.  An entry older than a node's removal whose
key equals the node's new key counts as live, as in the reference.  Infinity is
``INF`` = 2**62 and every sum saturates at it (:func:`add`).  The heuristics that take a
square root use :func:`~nspmr.kernels.nspmr.py_hypot` (CPython's ``math.hypot``, bit for bit).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .search_graph import (
    BLOCKED,
    EXPANDED,
    FIELD,
    FLAGS,
    GCUT,
    GOALW,
    HLEN,
    INF,
    K1,
    K2,
    KEYUPD,
    KIND,
    KM,
    LAST,
    NOPEN,
    NSLOTS,
    OSEQ,
    PAIRS,
    PAIRS_WITH,
    REPLANS,
    RH,
    RHS,
    RI0,
    RJ0,
    SEQ,
    START,
    TIE,
    G,
    add,
    compute_cost,
    dn,
    goal_of,
    h,
    open_mask,
    succ,
)

# ------------------------------------------------------------------ U: the lazy heap

@njit(cache=True)
def _before(hp, a, k1, k2, tie):
    """Whether entry a sorts before the key (k1, k2, tie)."""
    return hp[0, a] < k1 or (hp[0, a] == k1 and (hp[1, a] < k2 or (hp[1, a] == k2
                                                                     and hp[2, a] < tie)))


@njit(cache=True)
def heap_push(hp, sc, k1, k2, v):
    n = sc[HLEN]
    if n == hp.shape[1]:
        bigger = np.empty((4, 2 * n + 64), dtype=np.int64)
        for f in range(4):
            for e in range(n):
                bigger[f, e] = hp[f, e]
        hp = bigger
    tie = sc[TIE]
    sc[TIE] = tie + 1
    i = n
    while i > 0:
        p = (i - 1) >> 1
        if _before(hp, p, k1, k2, tie):
            break
        hp[0, i], hp[1, i], hp[2, i], hp[3, i] = hp[0, p], hp[1, p], hp[2, p], hp[3, p]
        i = p
    hp[0, i], hp[1, i], hp[2, i], hp[3, i] = k1, k2, tie, v
    sc[HLEN] = n + 1
    return hp


@njit(cache=True)
def heap_pop(hp, sc):
    n = sc[HLEN] - 1
    sc[HLEN] = n
    if n == 0:
        return
    k1, k2, tie, v = hp[0, n], hp[1, n], hp[2, n], hp[3, n]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and _before(hp, c + 1, hp[0, c], hp[1, c], hp[2, c]):
            c += 1
        if _before(hp, c, k1, k2, tie):
            hp[0, i], hp[1, i], hp[2, i], hp[3, i] = hp[0, c], hp[1, c], hp[2, c], hp[3, c]
            i = c
        else:
            break
    hp[0, i], hp[1, i], hp[2, i], hp[3, i] = k1, k2, tie, v


@njit(cache=True)
def heap_rebuild(hp, sc, cel):
    """Drop the stale entries: the live nodes again, with fresh ties in U's insertion order."""
    n = sc[HLEN]
    # the live entries, ordered by their node's insertion number (a heap of (OSEQ, 0, e))
    order = np.empty((4, n), dtype=np.int64)
    osc = np.zeros(NSLOTS, dtype=np.int64)
    for e in range(n):
        v = hp[3, e]
        if cel[OSEQ, v] >= 0 and cel[K1, v] == hp[0, e] and cel[K2, v] == hp[1, e]:
            order = heap_push(order, osc, cel[OSEQ, v], 0, v)
    sc[HLEN] = 0
    last = -1
    while osc[HLEN] > 0:
        seq, v = order[0, 0], order[3, 0]
        heap_pop(order, osc)
        if seq == last:
            continue                        # an older entry of the same node
        last = seq
        hp = heap_push(hp, sc, cel[K1, v], cel[K2, v], v)
    return hp


@njit(cache=True)
def u_insert(sc, cel, hp, s, k1, k2):
    """U.Insert(s, key) or U.Update(s, key)."""
    if cel[OSEQ, s] < 0:
        cel[OSEQ, s] = sc[SEQ]
        sc[SEQ] += 1
        sc[NOPEN] += 1
    cel[K1, s] = k1
    cel[K2, s] = k2
    hp = heap_push(hp, sc, k1, k2, s)
    if sc[HLEN] > 4 * sc[NOPEN] + 1024:
        hp = heap_rebuild(hp, sc, cel)
    return hp


@njit(cache=True)
def u_remove(sc, cel, s):
    cel[OSEQ, s] = -1
    sc[NOPEN] -= 1


@njit(cache=True)
def u_top(sc, cel, hp):
    """(U.Top(), U.TopKey()); (-1, INF, INF) when U is empty."""
    while sc[HLEN] > 0:
        k1, k2, v = hp[0, 0], hp[1, 0], hp[3, 0]
        if cel[OSEQ, v] >= 0 and cel[K1, v] == k1 and cel[K2, v] == k2:
            return v, k1, k2
        heap_pop(hp, sc)
    return -1, INF, INF


@njit(cache=True)
def calculate_key(sc, cel, gc, fp, s):
    """[min(g(s), rhs(s)) + h(s_start, s) + k_m; min(g(s), rhs(s))]."""
    m = min(cel[G, s], cel[RHS, s])
    return m + h(sc, gc, fp, sc[START], s) + sc[KM], m


@njit(cache=True)
def update_vertex(sc, cel, gc, fp, hp, u):
    if cel[G, u] != cel[RHS, u]:
        k1, k2 = calculate_key(sc, cel, gc, fp, u)
        if not (cel[OSEQ, u] >= 0 and cel[K1, u] == k1 and cel[K2, u] == k2):
            hp = u_insert(sc, cel, hp, u, k1, k2)
    elif cel[OSEQ, u] >= 0:
        u_remove(sc, cel, u)
    return hp


# ------------------------------------------------------------------ the core's steps

@njit(cache=True)
def min_successor(sc, cel, gra, gc, s, bt, bc):
    """rhs(s) from scratch."""
    if sc[KIND] == FIELD:
        best = INF
        mask = open_mask(sc, gra, s)
        for p in range(8):
            v, _ = compute_cost(sc, cel, gra, s, PAIRS[p, 0], PAIRS[p, 1], mask)
            if v < best:
                best = v
        w = gra[GOALW, s]
        if w >= 0 and not gra[FLAGS, s] & (BLOCKED | GCUT) and w < best:
            best = w
        return best
    n = succ(sc, gra, gc, s, bt, bc)
    best = INF
    for e in range(n):
        v = add(bc[e], cel[G, bt[e]])
        if v < best:
            best = v
    return best


@njit(cache=True)
def relax_predecessors(sc, cel, gra, gc, fp, hp, u, bt, bc):
    """g(u) fell to rhs(u): lower the rhs of its predecessors."""
    goal = goal_of(sc)
    if sc[KIND] == FIELD and u != goal:
        for k in range(8):
            s = u + dn(sc, (k + 4) % 8)
            best = cel[RHS, s]
            new = best
            mask = open_mask(sc, gra, s)
            for q in range(2):
                p = PAIRS_WITH[k, q]
                v, _ = compute_cost(sc, cel, gra, s, PAIRS[p, 0], PAIRS[p, 1], mask)
                if v < new:
                    new = v
            if new < best:
                cel[RHS, s] = new
                hp = update_vertex(sc, cel, gc, fp, hp, s)
        return hp
    n = succ(sc, gra, gc, u, bt, bc)
    g_u = cel[G, u]
    for e in range(n):
        s = bt[e]
        if s != goal:
            via = add(bc[e], g_u)
            if via < cel[RHS, s]:
                cel[RHS, s] = via
                hp = update_vertex(sc, cel, gc, fp, hp, s)
    return hp


@njit(cache=True)
def repair_predecessors(sc, cel, gra, gc, fp, hp, u, g_old, bt, bc, mt, mc):
    """g(u) went up from g_old: recompute the rhs of the predecessors that leant on it."""
    goal = goal_of(sc)
    if sc[KIND] == FIELD:
        if u == goal:
            n = gc.shape[1]
        else:
            n = 8
        for e in range(n):
            if u == goal:
                s = (gc[0, e] - sc[RI0]) * sc[RH] + gc[1, e] - sc[RJ0]
            else:
                s = u + dn(sc, e)
            if cel[RHS, s] != INF:
                cel[RHS, s] = min_successor(sc, cel, gra, gc, s, mt, mc)
                hp = update_vertex(sc, cel, gc, fp, hp, s)
        return hp
    n = succ(sc, gra, gc, u, bt, bc)
    for e in range(n):
        s = bt[e]
        rhs_s = cel[RHS, s]
        if s != goal and rhs_s != INF and rhs_s == add(bc[e], g_old):
            cel[RHS, s] = min_successor(sc, cel, gra, gc, s, mt, mc)
            hp = update_vertex(sc, cel, gc, fp, hp, s)
    return hp


@njit(cache=True)
def compute_shortest_path(sc, cel, gra, gc, fp, hp):
    """Expand the vertex with the smallest key until s_start is consistent and its key is
    not above U's top key (Fig. 4)."""
    sc[REPLANS] += 1
    start = sc[START]
    bt = np.empty(16, dtype=np.int64)
    bc = np.empty(16, dtype=np.int64)
    mt = np.empty(16, dtype=np.int64)
    mc = np.empty(16, dtype=np.int64)
    while True:
        u, o1, o2 = u_top(sc, cel, hp)
        s1, s2 = calculate_key(sc, cel, gc, fp, start)
        if not (o1 < s1 or (o1 == s1 and o2 < s2) or cel[RHS, start] > cel[G, start]):
            break
        if u < 0:
            break
        n1, n2 = calculate_key(sc, cel, gc, fp, u)
        if o1 < n1 or (o1 == n1 and o2 < n2):
            hp = u_insert(sc, cel, hp, u, n1, n2)
            sc[KEYUPD] += 1
        elif cel[G, u] > cel[RHS, u]:
            cel[G, u] = cel[RHS, u]
            u_remove(sc, cel, u)
            sc[EXPANDED] += 1
            hp = relax_predecessors(sc, cel, gra, gc, fp, hp, u, bt, bc)
        else:
            g_old = cel[G, u]
            cel[G, u] = INF
            sc[EXPANDED] += 1
            hp = repair_predecessors(sc, cel, gra, gc, fp, hp, u, g_old, bt, bc, mt, mc)
            hp = update_vertex(sc, cel, gc, fp, hp, u)
    return hp


@njit(cache=True)
def move_start(sc, gc, fp):
    """k_m += h(s_last, s_start); s_last = s_start."""
    sc[KM] += h(sc, gc, fp, sc[LAST], sc[START])
    sc[LAST] = sc[START]


@njit(cache=True)
def update_state(sc, cel, gra, gc, fp, hp, u, mt, mc):
    """field-dstar's UpdateState(u): rhs(u) from scratch."""
    if u == goal_of(sc):
        return hp
    r = min_successor(sc, cel, gra, gc, u, mt, mc)
    if r != cel[RHS, u]:
        cel[RHS, u] = r
        hp = update_vertex(sc, cel, gc, fp, hp, u)
    return hp


@njit(cache=True)
def update_edge(sc, cel, gra, gc, fp, hp, u, v, c_old, c_new, mt, mc):
    """The directed edge (u, v) changed its cost from c_old to c_new: update rhs(u)."""
    if sc[KIND] == FIELD:
        if c_new != c_old:
            hp = update_state(sc, cel, gra, gc, fp, hp, u, mt, mc)
        return hp
    if c_new == c_old or u == goal_of(sc):
        return hp
    rhs_u = cel[RHS, u]
    if c_old > c_new:
        via = add(c_new, cel[G, v])
        if via < rhs_u:
            cel[RHS, u] = via
            hp = update_vertex(sc, cel, gc, fp, hp, u)
    elif rhs_u != INF and rhs_u == add(c_old, cel[G, v]):
        cel[RHS, u] = min_successor(sc, cel, gra, gc, u, mt, mc)
        hp = update_vertex(sc, cel, gc, fp, hp, u)
    return hp


@njit(cache=True)
def initialize(sc, cel, gc, fp, hp):
    """U = empty; k_m = 0; rhs(s_goal) = 0; s_goal into U (g and rhs already INF)."""
    goal = goal_of(sc)
    sc[LAST] = sc[START]
    sc[KM] = 0
    sc[HLEN] = 0
    sc[NOPEN] = 0
    cel[RHS, goal] = 0
    return u_insert(sc, cel, hp, goal, h(sc, gc, fp, sc[START], goal), 0)
