"""The any-angle optimum on an occupancy grid: the exact Euclidean shortest path.

What it computes
----------------
A grid world answers "does a move collide" by asking whether the segment
*touches* a blocked cell's closed square (:mod:`nspmr.kernels.grid`;
everything outside the map is blocked).  So a robot (a point, or a disc over
the inflated cells of :func:`nspmr.world.configspace.inflate_grid`) moves in
the open set ``F`` = the plane minus the closed blocked squares, and every
path the simulator lets it take lies in ``F``.  The optimum reported here is
``inf`` of the length of the paths in ``F`` from the start to the goal: no run
can be shorter.  It is not attained (a shortest path touches corners), but
paths come arbitrarily close to it.  Two squares meeting at one corner leave
no gap there (the corner point is in both), so the optimum never goes
through such a *pinch*, as no robot can.

Method: a visibility graph over the convex corners (Lozano-Perez & Wesley
1979), with exact line of sight on the cells (:func:`line_of_sight`).
Chosen over Anya (Harabor & Grastien 2016, exact and online) because it is
short, easy to check, and its per-map part (the corner graph) is shared by
every start and goal of a map: a benchmark asks hundreds of rows per map.

Proof sketch.  For ``e > 0`` let ``F_e`` be the plane minus the open squares
``(i - e, i + 1 + e) x (j - e, j + 1 + e)`` of the blocked cells: a closed
polygonal domain inside ``F`` (diagonal pinches close in it).  A compact
path in ``F`` keeps some distance from the blocked squares, so it lies in
``F_e`` for small ``e``; hence ``d_F = lim d_{F_e}`` as ``e -> 0``.  In the
polygonal domain ``F_e`` a shortest path is a polyline bending only at convex
vertices of the obstacles (Lozano-Perez & Wesley), which are the grid
vertices with exactly one blocked cell of the four round them (pushed out by
``e``); with two (a straight wall), three (a concave corner) or a diagonal pair
(a pinch, which ``F_e`` closes) no shortest path bends there.  As
``e -> 0`` a segment between such points stays in ``F_e`` exactly when, in the
limit, (a) it crosses the interior of no blocked cell, (b) where it runs
along a grid line, a cell on one side of it is free, and (c) at each grid
vertex inside it, the cells on one side of it are free (on the left or on
the right: a diagonal segment through a pinch, or a segment along a line
that switches sides at a vertex, is blocked).  These are the rules of
:func:`line_of_sight`.  Every segment of a shortest path through a corner is
on a supporting line of that corner's blocked cell (it would otherwise cut
the corner or bend away from it), so only such edges are kept
(:func:`supporting`).  Dijkstra (here A* with the Euclidean heuristic,
which is consistent) over the graph gives ``d_F``.  ``tests/evaluation``
checks it against an independent shapely visibility graph over the ``e``-grown
squares on random grids, and that it lies between the straight-line and the
octile distance.

Cost: the corner graph of a map is built once and cached per grid
(:func:`corner_graph`, keyed by a digest of the blocked cells, so an
inflated grid has its own); a query then tests the start and the goal
against every corner and runs A*.  Line of sight, the build and A* are written
once, in :mod:`nspmr.kernels.sight`, and run compiled (:mod:`nspmr.kernels.visibility`)
unless ``NSPMR_REFERENCE=1`` selects the same text as readable Python.  The build
stops at a wall-clock budget; a map with more corners than
:data:`MAX_CORNERS` is not tried (:class:`TooLarge`).
"""

from __future__ import annotations

import hashlib
import math
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from nspmr.core.observation import Point
from nspmr.kernels.sight import (  # noqa: F401  (the readable functions, named here)
    astar,
    blocked_at,
    build_rows,
    line_of_sight,
    supporting,
    visible_corners,
)
from nspmr.world.grid import GridMap

#: the most convex corners of a grid whose corner graph is built (the build is
#: quadratic in them); a larger map's optimum is reported as not computed
MAX_CORNERS = 20_000

#: the corner graphs kept in memory (one per grid and radius)
CACHE_SIZE = 8

#: corners handled per call of the build kernel between two looks at the clock
_BLOCK = 64


class TooLarge(Exception):
    """The grid's optimum is beyond the budget; ``str()`` says why."""


# -- the readable rest: corners and points (numpy) ----------------------------------------------

def corners_of(occ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The convex corners: grid vertices with exactly one blocked cell of four.

    Returns the vertices (n, 2) as float (x, y) and the quadrant (n, 2) of the
    blocked cell as -1 / +1 signs, in row-major vertex order.
    """
    ny, nx = occ.shape
    pad = np.ones((ny + 2, nx + 2), dtype=np.uint8)
    pad[1:-1, 1:-1] = occ
    # vertex (x, y) has cells (x-1, y-1), (x, y-1), (x-1, y), (x, y): pad offsets +1
    ll, lr, ul, ur = pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:]
    count = ll + lr + ul + ur
    ys, xs = np.nonzero(count == 1)
    qx = np.where(lr[ys, xs] | ur[ys, xs], 1, -1)
    qy = np.where(ul[ys, xs] | ur[ys, xs], 1, -1)
    pts = np.stack([xs, ys], axis=1).astype(np.float64)
    return pts, np.stack([qx, qy], axis=1).astype(np.int64)


def point_free(occ: np.ndarray, px: float, py: float, eps: float = 1e-9) -> bool:
    """Whether a point (cell units) touches no blocked cell, as the simulator asks."""
    return not any(blocked_at(occ, int(math.floor(px + ox)), int(math.floor(py + oy)))
                   for ox in (-eps, eps) for oy in (-eps, eps))


# -- the driver: compiled or readable, the per-map cache, the budget --------------------------

def _kernels():
    """The compiled twins, or None when ``NSPMR_REFERENCE=1`` asks for the readable code."""
    from nspmr import kernels
    return kernels.load("visibility") if kernels.wanted() else None


@dataclass(frozen=True)
class CornerGraph:
    """The convex corners of a grid and their visibility graph (cell units, CSR)."""

    pts: np.ndarray        # (n, 2) float corner positions
    quad: np.ndarray       # (n, 2) int quadrant of each corner's blocked cell
    indptr: np.ndarray     # (n + 1,) neighbours of u: nbrs[indptr[u]:indptr[u + 1]]
    nbrs: np.ndarray
    build_s: float         # the wall-clock seconds the build took

    @property
    def edges(self) -> int:
        return len(self.nbrs) // 2


_CACHE: OrderedDict = OrderedDict()


def grid_key(occ: np.ndarray) -> tuple:
    """The cache key of a grid's blocked cells: shape and a digest of the bytes."""
    return occ.shape, hashlib.blake2b(np.packbits(occ).tobytes(), digest_size=16).hexdigest()


def corner_graph(occ: np.ndarray, deadline: float | None = None) -> CornerGraph:
    """The corner graph of ``occ`` (bool, row 0 at the bottom), from the cache or built.

    Raises
    ------
    TooLarge
        When the grid has more than :data:`MAX_CORNERS` convex corners, or the
        build passes ``deadline`` (a ``time.perf_counter()`` value).
    """
    occ = np.ascontiguousarray(occ, dtype=np.bool_)
    key = (grid_key(occ), _kernels() is None)
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    t0 = time.perf_counter()
    pts, quad = corners_of(occ)
    n = len(pts)
    if n > MAX_CORNERS:
        raise TooLarge(f"the grid has {n:,} convex corners, more than the {MAX_CORNERS:,} "
                       f"the exact optimum handles")
    k = _kernels()
    rows = k.build_rows if k is not None else build_rows
    parts_a, parts_b = [], []
    for lo in range(0, n, _BLOCK):
        if deadline is not None and time.perf_counter() > deadline:
            raise TooLarge(f"building the visibility graph of {n:,} corners passed the "
                           f"optimum's time budget ({lo:,} of {n:,} corners done)")
        a, b = rows(occ, pts, quad, lo, min(n, lo + _BLOCK))
        parts_a.append(a)
        parts_b.append(b)
    a = np.concatenate(parts_a) if parts_a else np.zeros(0, dtype=np.int64)
    b = np.concatenate(parts_b) if parts_b else np.zeros(0, dtype=np.int64)
    src, dst = np.concatenate([a, b]), np.concatenate([b, a])
    order = np.lexsort((dst, src))
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    graph = CornerGraph(pts, quad, indptr, np.ascontiguousarray(dst[order]),
                        time.perf_counter() - t0)
    _CACHE[key] = graph
    while len(_CACHE) > CACHE_SIZE:
        _CACHE.popitem(last=False)
    return graph


def any_angle_path(grid: GridMap, start: Point, goal: Point,
                   deadline: float | None = None) -> tuple[float, tuple[Point, ...]]:
    """The any-angle optimum of a point from ``start`` to ``goal`` among the blocked cells.

    Parameters
    ----------
    grid : GridMap
        The cells (already inflated for a robot with a radius).
    start, goal : Point
        World positions.
    deadline : float, optional
        A ``time.perf_counter()`` value the per-map build must finish by.

    Returns
    -------
    (length, points)
        The length in metres (``inf`` when the goal cannot be reached, or the
        start or goal touches a blocked cell) and the waypoints.

    Raises
    ------
    TooLarge
        From :func:`corner_graph`.
    """
    occ = np.ascontiguousarray(grid.blocked, dtype=np.bool_)
    res = float(grid.resolution)
    ox, oy = float(grid.origin[0]), float(grid.origin[1])
    sx, sy = (start[0] - ox) / res, (start[1] - oy) / res
    gx, gy = (goal[0] - ox) / res, (goal[1] - oy) / res
    if not (point_free(occ, sx, sy) and point_free(occ, gx, gy)):
        return math.inf, ()
    k = _kernels()
    los = k.line_of_sight if k is not None else line_of_sight
    if los(occ, sx, sy, gx, gy):
        return math.dist(start, goal), ((start[0], start[1]), (goal[0], goal[1]))
    g = corner_graph(occ, deadline)
    seen = k.visible_corners if k is not None else visible_corners
    start_nbrs = seen(occ, g.pts, g.quad, sx, sy)
    goal_seen = np.zeros(len(g.pts), dtype=np.bool_)
    goal_seen[seen(occ, g.pts, g.quad, gx, gy)] = True
    search = k.astar if k is not None else astar
    length, parent = search(g.pts, g.indptr, g.nbrs, start_nbrs, goal_seen, sx, sy, gx, gy)
    if not math.isfinite(length):
        return math.inf, ()
    n = len(g.pts)
    chain = [n + 1]
    while chain[-1] != n:
        chain.append(int(parent[chain[-1]]))
    pts = [(start[0], start[1])] + [(ox + float(g.pts[u, 0]) * res,
                                     oy + float(g.pts[u, 1]) * res)
                                    for u in reversed(chain[1:-1])] + [(goal[0], goal[1])]
    return float(length) * res, tuple(pts)
