"""The configuration space of a round robot: obstacles grown by its radius.

A disc robot of radius R at point p is clear of an obstacle exactly when p is
at least R from it, so a world whose obstacles are grown by R (their Minkowski
sum with the disc) lets every planner, written for a point robot, keep the
whole body clear without knowing it has one -- what nav2's ``robot_radius``
and its inflation layer do for ROS users.  Collision checks, sensing and the
reference optimum all work in the grown world.

* Polygons (static and moving) are grown with shapely's round buffer.  A
  buffer draws each arc as chords whose vertices lie *on* the circle, so the
  chords cut inside it; growing by ``R / cos(pi / (4 q))`` (``q`` chords per
  quarter circle) puts every chord outside the circle of radius R: a point
  outside the grown polygon is at least R from the original.
* Bounds (walls) shrink by R on every side.
* An occupancy grid is inflated conservatively: a free cell becomes blocked
  when its square comes closer than R to a blocked cell's square (the gap
  between two squares ``di, dj`` cells apart is ``hypot(max(|di| - 1, 0),
  max(|dj| - 1, 0))`` cells).  So every point of a cell left free, edges and
  corners included, is at least R from every blocked square.  Cells outside
  the map count as blocked, as they do in :class:`~nspmr.world.grid.GridWorld`.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from nspmr.world.grid import GridMap

#: chords per quarter circle of the round buffers
QUAD_SEGS = 8
#: the growth factor that puts every chord of a round buffer outside the true circle
CHORD_FACTOR = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))


def grow_distance(radius: float) -> float:
    """The buffer distance that grows a polygon by at least ``radius`` everywhere."""
    return radius * CHORD_FACTOR


def grow_polygon(poly, radius: float) -> tuple[tuple[float, float], ...]:
    """One simple polygon grown by ``radius`` (holes a growth closes off are filled)."""
    grown = shapely.Polygon(poly).buffer(grow_distance(radius), quad_segs=QUAD_SEGS)
    return tuple((float(x), float(y)) for x, y in list(grown.exterior.coords)[:-1])


def grow_polygons(polygons, radius: float):
    """The union of the polygons grown by ``radius``, as a shapely geometry."""
    if not polygons:
        return shapely.Polygon()
    return shapely.union_all([shapely.Polygon(p).buffer(grow_distance(radius),
                                                        quad_segs=QUAD_SEGS)
                              for p in polygons])


def rings(geometry) -> list[tuple[tuple[float, float], ...]]:
    """Every ring (exteriors and holes) of a polygonal geometry, unclosed: the edges a
    :class:`~nspmr.world.polygon.PolygonWorld` needs."""
    out = []
    for part in getattr(geometry, "geoms", [geometry]):
        if part.is_empty:
            continue
        for ring in [part.exterior, *part.interiors]:
            out.append(tuple((float(x), float(y)) for x, y in list(ring.coords)[:-1]))
    return out


def shrink_bounds(bounds, radius: float):
    """Rectangular bounds pulled in by ``radius`` (None when they vanish)."""
    (x0, y0), (x1, y1) = bounds
    lo = (x0 + radius, y0 + radius)
    hi = (x1 - radius, y1 - radius)
    if not (lo[0] < hi[0] and lo[1] < hi[1]):
        return None
    return lo, hi


def inflation_offsets(radius: float, resolution: float) -> list[tuple[int, int]]:
    """Cell offsets (di, dj) whose squares come closer than ``radius`` to cell (0, 0)'s."""
    k = int(math.ceil(radius / resolution)) + 1
    out = []
    for di in range(-k, k + 1):
        for dj in range(-k, k + 1):
            gap = math.hypot(max(abs(di) - 1, 0), max(abs(dj) - 1, 0)) * resolution
            if gap < radius:
                out.append((di, dj))
    return out


def inflate_grid(grid: GridMap, radius: float) -> GridMap:
    """The grid with every cell within ``radius`` of a blocked cell (or the border) blocked."""
    offsets = inflation_offsets(radius, grid.resolution)
    k = max(max(abs(di), abs(dj)) for di, dj in offsets)
    rows, cols = grid.blocked.shape
    padded = np.ones((rows + 2 * k, cols + 2 * k), dtype=bool)   # outside the map is blocked
    padded[k:k + rows, k:k + cols] = grid.blocked
    out = np.zeros((rows, cols), dtype=bool)
    for di, dj in offsets:
        out |= padded[k + dj:k + dj + rows, k + di:k + di + cols]
    return GridMap(out, grid.resolution, grid.origin, grid.name)


__all__ = ["CHORD_FACTOR", "QUAD_SEGS", "grow_distance", "grow_polygon", "grow_polygons",
           "inflate_grid", "inflation_offsets", "rings", "shrink_bounds"]
