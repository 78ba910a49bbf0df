"""Compiled twins of the grid optimum's line of sight, graph build and search.

Line of sight is the readable text itself (:mod:`nspmr.kernels.sight`), compiled.  The
graph build and A* are line-for-line twins of the readable functions of the same name in
:mod:`nspmr.evaluation.grid_optimum` (the reference, selected with ``NSPMR_REFERENCE=1``);
``tests/evaluation/test_grid_optimum.py`` demands identical results.  Only the containers
differ: the build grows its edge arrays by doubling, and A* keeps its own binary heap of
(f, node) keys, which pops in the same order as :mod:`heapq` because the keys are distinct.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from . import sight

# the readable functions themselves, compiled where a kernel calls them
blocked_at = register_jitable(inline="always")(sight.blocked_at)
vertex_ok = register_jitable(sight.vertex_ok)
supporting = register_jitable(inline="always")(sight.supporting)
line_of_sight = njit(cache=True)(sight.line_of_sight)


@njit(cache=True)
def build_rows(occ, pts, quad, lo, hi):
    n = pts.shape[0]
    cap = 1024
    out_a = np.empty(cap, dtype=np.int64)
    out_b = np.empty(cap, dtype=np.int64)
    m = 0
    for a in range(lo, hi):
        ax = pts[a, 0]
        ay = pts[a, 1]
        for b in range(a + 1, n):
            bx = pts[b, 0]
            by = pts[b, 1]
            dx = bx - ax
            dy = by - ay
            if not (supporting(dx, dy, quad[a, 0], quad[a, 1])
                    and supporting(dx, dy, quad[b, 0], quad[b, 1])):
                continue
            if line_of_sight(occ, ax, ay, bx, by):
                if m == cap:
                    cap *= 2
                    na = np.empty(cap, dtype=np.int64)
                    nb = np.empty(cap, dtype=np.int64)
                    na[:m] = out_a[:m]
                    nb[:m] = out_b[:m]
                    out_a = na
                    out_b = nb
                out_a[m] = a
                out_b[m] = b
                m += 1
    return out_a[:m].copy(), out_b[:m].copy()


@njit(cache=True)
def visible_corners(occ, pts, quad, px, py):
    n = pts.shape[0]
    found = np.empty(n, dtype=np.int64)
    m = 0
    for k in range(n):
        if supporting(pts[k, 0] - px, pts[k, 1] - py, quad[k, 0], quad[k, 1]) \
                and line_of_sight(occ, px, py, pts[k, 0], pts[k, 1]):
            found[m] = k
            m += 1
    return found[:m].copy()


@njit(cache=True, inline="always")
def _less(fa, na, fb, nb):
    return fa < fb or (fa == fb and na < nb)


@njit(cache=True)
def _push(hf, hn, size, f, v):
    i = size
    hf[i] = f
    hn[i] = v
    while i > 0:
        p = (i - 1) // 2
        if _less(hf[i], hn[i], hf[p], hn[p]):
            hf[i], hf[p] = hf[p], hf[i]
            hn[i], hn[p] = hn[p], hn[i]
            i = p
        else:
            break
    return size + 1


@njit(cache=True)
def _pop(hf, hn, size):
    v = hn[0]
    size -= 1
    hf[0] = hf[size]
    hn[0] = hn[size]
    i = 0
    while True:
        lft = 2 * i + 1
        rgt = lft + 1
        s = i
        if lft < size and _less(hf[lft], hn[lft], hf[s], hn[s]):
            s = lft
        if rgt < size and _less(hf[rgt], hn[rgt], hf[s], hn[s]):
            s = rgt
        if s == i:
            break
        hf[i], hf[s] = hf[s], hf[i]
        hn[i], hn[s] = hn[s], hn[i]
        i = s
    return v, size


@njit(cache=True)
def astar(pts, indptr, nbrs, start_nbrs, goal_seen, sx, sy, gx, gy):
    n = pts.shape[0]
    xs = np.empty(n + 2)
    ys = np.empty(n + 2)
    xs[:n] = pts[:, 0]
    ys[:n] = pts[:, 1]
    xs[n], ys[n], xs[n + 1], ys[n + 1] = sx, sy, gx, gy
    dist = np.full(n + 2, np.inf)
    parent = np.full(n + 2, -1, dtype=np.int64)
    done = np.zeros(n + 2, dtype=np.bool_)
    goal = n + 1
    cap = len(nbrs) + len(start_nbrs) + n + 4        # one push per relaxation at most
    hf = np.empty(cap)
    hn = np.empty(cap, dtype=np.int64)
    dist[n] = 0.0
    size = _push(hf, hn, 0, math.hypot(gx - sx, gy - sy), n)
    while size > 0:
        u, size = _pop(hf, hn, size)
        if done[u]:
            continue
        done[u] = True
        if u == goal:
            break
        if u == n:
            lo, hi = 0, len(start_nbrs)
        else:
            lo, hi = indptr[u], indptr[u + 1]
        extra = 1 if (u < n and goal_seen[u]) else 0
        for k in range(lo, hi + extra):
            if k == hi:
                v = goal
            elif u == n:
                v = start_nbrs[k]
            else:
                v = nbrs[k]
            if done[v]:
                continue
            nd = dist[u] + math.hypot(xs[v] - xs[u], ys[v] - ys[u])
            if nd < dist[v]:
                dist[v] = nd
                parent[v] = u
                size = _push(hf, hn, size, nd + math.hypot(gx - xs[v], gy - ys[v]), v)
    return dist[goal], parent
