"""A compiled A* over the compiled core's graph: the floor ``benchmarks/search_core.py``
measures the incremental searches against (numba).

One search from scratch, backwards from the goal vertex to s_start like D* Lite's, over the
same arrays (:mod:`nspmr.kernels.search`): the same successors (``succ``: dstar-lite's
cells, or nspmr-m's lattice with its penalties), the same integer costs and the same
heuristic h(s_start, s), with a binary heap of (f, tie) and lazy deletion.  Not used by
any planner.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .search_graph import INF, START, add, goal_of, h, succ


@njit(cache=True)
def astar(sc, gra, gc, fp):
    """(expansions, the cost from s_start to the goal) of A* on the state's graph."""
    goal = goal_of(sc)
    start = sc[START]
    g = np.full(goal + 1, INF, dtype=np.int64)
    closed = np.zeros(goal + 1, dtype=np.bool_)
    cap = 1024
    hf = np.empty(cap, dtype=np.int64)
    hv = np.empty(cap, dtype=np.int64)
    hn = 0
    bt = np.empty(16, dtype=np.int64)
    bc = np.empty(16, dtype=np.int64)
    g[goal] = 0
    hf[0], hv[0], hn = h(sc, gc, fp, start, goal), goal, 1
    expanded = 0
    while hn > 0:
        v = hv[0]
        hn -= 1                                     # pop the root
        f, w = hf[hn], hv[hn]
        i = 0
        while 2 * i + 1 < hn:
            c = 2 * i + 1
            if c + 1 < hn and hf[c + 1] < hf[c]:
                c += 1
            if hf[c] < f:
                hf[i], hv[i] = hf[c], hv[c]
                i = c
            else:
                break
        hf[i], hv[i] = f, w
        if closed[v]:
            continue
        closed[v] = True
        expanded += 1
        if v == start:
            break
        n = succ(sc, gra, gc, v, bt, bc)
        for e in range(n):
            t = bt[e]
            ng = add(g[v], bc[e])
            if ng < g[t]:
                g[t] = ng
                if hn == cap:
                    cap *= 2
                    hf2 = np.empty(cap, dtype=np.int64)
                    hv2 = np.empty(cap, dtype=np.int64)
                    for q in range(hn):
                        hf2[q], hv2[q] = hf[q], hv[q]
                    hf, hv = hf2, hv2
                f = ng + h(sc, gc, fp, start, t)
                i = hn
                hn += 1
                while i > 0 and hf[(i - 1) >> 1] > f:
                    hf[i], hv[i] = hf[(i - 1) >> 1], hv[(i - 1) >> 1]
                    i = (i - 1) >> 1
                hf[i], hv[i] = f, t
    return expanded, g[start]
