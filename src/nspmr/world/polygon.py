"""Worlds: the geometry a robot moves in, behind two queries.

A world answers exactly two questions, and nothing else in the package looks
at obstacles directly:

* :meth:`World.ray_distances` -- the free distance along each of a set of
  rays, up to a maximum range (what a range sensor reads);
* :meth:`World.collides` -- whether the straight move from A to B touches an
  obstacle.  Touching an edge or a corner counts as a collision.

Both queries start from a point in free space: the simulator guarantees it,
because the start is validated and every move it applies was free.  (A move
that begins inside an obstacle and never meets an edge is not reported.)

Both take the simulated time ``t`` so that worlds with moving obstacles can
sit behind the same interface; the static :class:`PolygonWorld` ignores it.

:class:`PolygonWorld` stores every obstacle edge (and the four walls of the
optional bounds) in a uniform grid of buckets.  A query walks only the cells
its ray crosses, so its cost depends on the local clutter and the ray length,
not on how many obstacles the world holds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from nspmr import kernels
from nspmr.core.observation import Point
from nspmr.world.compiled import CompiledWorld

_k = kernels.Lazy("rays")     # nspmr.kernels.rays: numba is a slow import


def _load_kernels():
    """Load the compiled walk now (a world's construction: not a run's first query)."""
    return kernels.load("rays")


Polygon = Sequence[Point]
Bounds = tuple[Point, Point]


class World(Protocol):
    """What the simulator and the sensors need from a world."""

    def ray_distances(self, origin: Point, dx: np.ndarray, dy: np.ndarray,
                      max_range: float, t: float = 0.0) -> np.ndarray:
        """Free distance along each unit direction (dx[i], dy[i]), capped at max_range."""
        ...

    def collides(self, a: Point, b: Point, t: float = 0.0, t_end: float | None = None) -> bool:
        """True when the closed segment a-b, travelled from time t to t_end, touches an obstacle."""
        ...


def polygon_edges(polygons: Sequence[Polygon], bounds: Bounds | None = None) -> np.ndarray:
    """All edges of the polygons (implicitly closed) and of the bounds, as an (E, 4) array."""
    rows: list[tuple[float, float, float, float]] = []
    for poly in polygons:
        n = len(poly)
        for i in range(n):
            (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
            rows.append((float(x1), float(y1), float(x2), float(y2)))
    if bounds is not None:
        (x0, y0), (x1, y1) = bounds
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        for i in range(4):
            (ax, ay), (bx, by) = corners[i], corners[(i + 1) % 4]
            rows.append((float(ax), float(ay), float(bx), float(by)))
    if not rows:
        return np.zeros((0, 4))
    return np.asarray(rows, dtype=np.float64)


class EdgeGrid:
    """Uniform grid of edge buckets (CSR layout) for the compiled ray walk."""

    def __init__(self, edges: np.ndarray, cell_size: float | None = None) -> None:
        edges = np.asarray(edges, dtype=np.float64).reshape(-1, 4)
        if len(edges) == 0:
            # a single empty cell keeps the kernels branch-free
            edges = np.zeros((0, 4))
            self.x0, self.y0, self.h, self.nx, self.ny = 0.0, 0.0, 1.0, 1, 1
            self.cell_start = np.zeros(2, dtype=np.int64)
            self.cell_items = np.zeros(0, dtype=np.int64)
            self._set_edges(edges)
            return
        xs = np.concatenate([edges[:, 0], edges[:, 2]])
        ys = np.concatenate([edges[:, 1], edges[:, 3]])
        xmin, xmax, ymin, ymax = xs.min(), xs.max(), ys.min(), ys.max()
        w = max(xmax - xmin, 1e-9)
        hgt = max(ymax - ymin, 1e-9)
        if cell_size is None:
            # about two cells per edge, but never cells much smaller than the
            # typical edge (long edges would then fill many buckets)
            lengths = np.hypot(edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1])
            by_count = math.sqrt(w * hgt / (2.0 * len(edges)))
            cell_size = max(by_count, 0.5 * float(np.median(lengths)), 1e-6)
            cell_size = max(cell_size, max(w, hgt) / 2048.0)
        pad = 1e-6 * max(w, hgt, 1.0)
        self.h = float(cell_size)
        self.x0 = float(xmin - pad)
        self.y0 = float(ymin - pad)
        self.nx = max(1, int(math.ceil((w + 2 * pad) / self.h)))
        self.ny = max(1, int(math.ceil((hgt + 2 * pad) / self.h)))
        self._bucket(edges)
        self._set_edges(edges)

    def _set_edges(self, edges: np.ndarray) -> None:
        self.edges = edges
        self.ex1 = np.ascontiguousarray(edges[:, 0])
        self.ey1 = np.ascontiguousarray(edges[:, 1])
        self.ex2 = np.ascontiguousarray(edges[:, 2])
        self.ey2 = np.ascontiguousarray(edges[:, 3])
        # last slot holds the running stamp used to de-duplicate edges per query
        self.mark = np.zeros(len(edges) + 1, dtype=np.int64)

    def _bucket(self, edges: np.ndarray) -> None:
        """Put each edge into every cell whose (slightly grown) box it meets."""
        h, x0, y0, nx, ny = self.h, self.x0, self.y0, self.nx, self.ny
        grow = 1e-9 * h
        cells: list[np.ndarray] = []
        owners: list[np.ndarray] = []
        for e, (ax, ay, bx, by) in enumerate(edges):
            i0 = int(math.floor((min(ax, bx) - x0) / h - 1e-9))
            i1 = int(math.floor((max(ax, bx) - x0) / h + 1e-9))
            j0 = int(math.floor((min(ay, by) - y0) / h - 1e-9))
            j1 = int(math.floor((max(ay, by) - y0) / h + 1e-9))
            i0, j0 = max(i0, 0), max(j0, 0)
            i1, j1 = min(i1, nx - 1), min(j1, ny - 1)
            gi, gj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
            ii, jj = gi.ravel(), gj.ravel()
            if len(ii) > 1:
                keep = _segment_meets_boxes(ax, ay, bx, by,
                                            x0 + ii * h - grow, y0 + jj * h - grow,
                                            x0 + (ii + 1) * h + grow, y0 + (jj + 1) * h + grow)
                ii, jj = ii[keep], jj[keep]
            cells.append(jj * nx + ii)
            owners.append(np.full(len(ii), e, dtype=np.int64))
        cell_ids = np.concatenate(cells).astype(np.int64)
        edge_ids = np.concatenate(owners)
        order = np.argsort(cell_ids, kind="stable")
        cell_ids, edge_ids = cell_ids[order], edge_ids[order]
        counts = np.bincount(cell_ids, minlength=nx * ny)
        self.cell_start = np.zeros(nx * ny + 1, dtype=np.int64)
        np.cumsum(counts, out=self.cell_start[1:])
        self.cell_items = edge_ids


def _segment_meets_boxes(ax, ay, bx, by, bx0, by0, bx1, by1) -> np.ndarray:
    """Vectorised segment-vs-axis-aligned-box test (separating axes)."""
    # the segment's bounding box always overlaps these boxes by construction;
    # remaining axis: the segment's normal
    nxv, nyv = -(by - ay), (bx - ax)
    c = nxv * ax + nyv * ay
    p = [nxv * bx0 + nyv * by0, nxv * bx1 + nyv * by0,
         nxv * bx0 + nyv * by1, nxv * bx1 + nyv * by1]
    lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
    hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
    slack = 1e-9 * (abs(nxv) + abs(nyv)) * (abs(bx1 - bx0) + 1.0)
    return (lo <= c + slack) & (hi >= c - slack)


class PolygonWorld(CompiledWorld):
    """Static simple polygons plus optional rectangular bounds that act as walls."""

    KERNELS = "rays"

    def __init__(self, obstacles: Sequence[Polygon], bounds: Bounds | None = None,
                 cell_size: float | None = None) -> None:
        self.obstacles = [tuple((float(x), float(y)) for x, y in poly) for poly in obstacles]
        self.bounds = bounds
        self.grid = EdgeGrid(polygon_edges(self.obstacles, bounds), cell_size)
        _load_kernels()

    def ray_distances(self, origin: Point, dx: np.ndarray, dy: np.ndarray,
                      max_range: float, t: float = 0.0) -> np.ndarray:
        g = self.grid
        out = np.empty(len(dx))
        _k.cast_rays(float(origin[0]), float(origin[1]), dx, dy, float(max_range),
                           g.ex1, g.ey1, g.ex2, g.ey2, g.cell_start, g.cell_items,
                           g.x0, g.y0, g.h, g.nx, g.ny, g.mark, out)
        return out

    def collides(self, a: Point, b: Point, t: float = 0.0, t_end: float | None = None) -> bool:
        g = self.grid
        return bool(_k.segment_hits(float(a[0]), float(a[1]), float(b[0]), float(b[1]),
                                          g.ex1, g.ey1, g.ex2, g.ey2, g.cell_start,
                                          g.cell_items, g.x0, g.y0, g.h, g.nx, g.ny, g.mark))
