"""The any-angle grid optimum's line of sight, corner graph and A*: one text, two forms.

:mod:`nspmr.evaluation.grid_optimum` (where the rules a-c of line of sight are derived)
asks whether a segment between grid points is the limit of collision-free moves, which
pairs of convex corners see each other, and the shortest path over them.  These
functions are plain Python that numba can compile: the readable optimum
(``NSPMR_REFERENCE=1``) calls them as they are, and :mod:`nspmr.kernels.visibility`
compiles the very same lines (``register_jitable``, ``njit``), so the two forms cannot
drift apart.  They are written in numba's subset: arrays grown by doubling, not lists,
and A*'s own binary heap of (f, node) keys, which pops in :mod:`heapq`'s order because
the keys are distinct.  This module imports no numba.
"""

from __future__ import annotations

import math

import numpy as np


def blocked_at(occ: np.ndarray, i: int, j: int) -> bool:
    """Whether cell (i, j) is blocked; everything outside the grid is."""
    ny, nx = occ.shape
    if i < 0 or j < 0 or i >= nx or j >= ny:
        return True
    return bool(occ[j, i])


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


def build_rows(occ, pts, quad, lo, hi):
    """The edges (a, b), a in [lo, hi) and a < b, of the corner graph: the supporting,
    mutually visible pairs, as two arrays (grown by doubling)."""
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


def visible_corners(occ, pts, quad, px, py):
    """The corners seen from point p on a line supporting the corner's cell."""
    n = pts.shape[0]
    found = np.empty(n, dtype=np.int64)
    m = 0
    for k in range(n):
        if supporting(pts[k, 0] - px, pts[k, 1] - py, quad[k, 0], quad[k, 1]) \
                and line_of_sight(occ, px, py, pts[k, 0], pts[k, 1]):
            found[m] = k
            m += 1
    return found[:m].copy()


def heap_less(fa, na, fb, nb):
    """Whether heap key (fa, na) sorts before (fb, nb)."""
    return fa < fb or (fa == fb and na < nb)


def heap_push(hf, hn, size, f, v):
    """Push (f, v) onto the heap of ``size`` entries in (hf, hn); the new size."""
    i = size
    hf[i] = f
    hn[i] = v
    while i > 0:
        p = (i - 1) // 2
        if heap_less(hf[i], hn[i], hf[p], hn[p]):
            hf[i], hf[p] = hf[p], hf[i]
            hn[i], hn[p] = hn[p], hn[i]
            i = p
        else:
            break
    return size + 1


def heap_pop(hf, hn, size):
    """Pop the smallest key's node: (the node, the new size)."""
    v = hn[0]
    size -= 1
    hf[0] = hf[size]
    hn[0] = hn[size]
    i = 0
    while True:
        lft = 2 * i + 1
        rgt = lft + 1
        s = i
        if lft < size and heap_less(hf[lft], hn[lft], hf[s], hn[s]):
            s = lft
        if rgt < size and heap_less(hf[rgt], hn[rgt], hf[s], hn[s]):
            s = rgt
        if s == i:
            break
        hf[i], hf[s] = hf[s], hf[i]
        hn[i], hn[s] = hn[s], hn[i]
        i = s
    return v, size


def astar(pts, indptr, nbrs, start_nbrs, goal_seen, sx, sy, gx, gy):
    """A* from the start (node n) to the goal (node n + 1) over the corner graph.

    ``nbrs[indptr[u]:indptr[u + 1]]`` are corner u's neighbours, ``start_nbrs`` the
    corners the start sees, ``goal_seen[u]`` whether corner u sees the goal.  Returns the
    length and the parent array (-1 where unset).  The heap holds (f, node) keys, which
    are distinct, so ties pop in node order.
    """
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
    size = heap_push(hf, hn, 0, math.hypot(gx - sx, gy - sy), n)
    while size > 0:
        u, size = heap_pop(hf, hn, size)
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
                size = heap_push(hf, hn, size, nd + math.hypot(gx - xs[v], gy - ys[v]), v)
    return dist[goal], parent
