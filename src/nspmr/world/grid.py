"""Occupancy-grid worlds behind the same two queries as :class:`~nspmr.world.polygon.PolygonWorld`.

A :class:`GridWorld` is a boolean array of blocked cells with a resolution
(metres per cell) and the world position of its lower-left corner.  Row 0 of
the array is the *bottom* row (y grows upwards, as in ROS map_server maps);
loaders of top-down formats flip their rows.  Everything outside the grid is
blocked, so the grid's border is a wall.

The ray cast walks the cells (:mod:`nspmr.kernels.grid`); no cell is ever
turned into a polygon, and a query's cost depends on the ray's length in
cells, not on the size of the map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nspmr import kernels
from nspmr.core.observation import Point
from nspmr.world.compiled import CompiledWorld

_gk = kernels.Lazy("grid")     # nspmr.kernels.grid: numba is a slow import


def _load_kernels():
    """Load the compiled walk now (a world's construction: not a run's first query)."""
    return kernels.load("grid")


@dataclass(frozen=True, eq=False)
class GridMap:
    """The data of an occupancy grid: what a scenario stores and a loader returns."""

    blocked: np.ndarray          # (rows, cols) bool, row 0 at the bottom
    resolution: float = 1.0      # metres per cell
    origin: Point = (0.0, 0.0)   # world position of the lower-left corner of cell (0, 0)
    name: str = ""
    #: a ROS map's origin yaw (radians): the world is rotated by -yaw so that the
    #: grid stays axis-aligned (:mod:`nspmr.world.ros_map`); 0 for every other map
    yaw: float = 0.0
    #: a ROS map's unknown cells (row 0 at the bottom), whichever way they were read;
    #: plots frame a map on its known free cells.  None: every cell is known
    unknown: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    def bounds(self) -> tuple[Point, Point]:
        rows, cols = self.blocked.shape
        x0, y0 = self.origin
        return (x0, y0), (x0 + cols * self.resolution, y0 + rows * self.resolution)

    def cell_of(self, p: Point) -> tuple[int, int]:
        """(col, row-from-bottom) of the cell containing a world point."""
        return (int(np.floor((p[0] - self.origin[0]) / self.resolution)),
                int(np.floor((p[1] - self.origin[1]) / self.resolution)))

    def centre(self, col: int, row: int) -> Point:
        """World position of the centre of cell (col, row-from-bottom)."""
        return (self.origin[0] + (col + 0.5) * self.resolution,
                self.origin[1] + (row + 0.5) * self.resolution)

    def is_free(self, p: Point) -> bool:
        """Whether a world point lies strictly inside a free cell's area, touching no blocked cell."""
        x = (p[0] - self.origin[0]) / self.resolution
        y = (p[1] - self.origin[1]) / self.resolution
        occ = np.ascontiguousarray(self.blocked, dtype=np.bool_)
        return not _load_kernels()._point_touches(occ, x, y, occ.shape[1], occ.shape[0])


class GridWorld(CompiledWorld):
    """An occupancy grid answering the world's two queries."""

    KERNELS = "grid"

    def __init__(self, grid: GridMap) -> None:
        self.map = grid
        self.occ = np.ascontiguousarray(grid.blocked, dtype=np.bool_)
        self.ny, self.nx = self.occ.shape
        self.res = float(grid.resolution)
        self.x0, self.y0 = float(grid.origin[0]), float(grid.origin[1])
        self.bounds = grid.bounds()
        _load_kernels()

    def ray_distances(self, origin: Point, dx: np.ndarray, dy: np.ndarray,
                      max_range: float, t: float = 0.0) -> np.ndarray:
        out = np.empty(len(dx))
        _gk.grid_cast_rays((origin[0] - self.x0) / self.res, (origin[1] - self.y0) / self.res,
                          dx, dy, max_range / self.res, self.occ, self.nx, self.ny, out)
        out *= self.res
        return out

    def collides(self, a: Point, b: Point, t: float = 0.0, t_end: float | None = None) -> bool:
        r = self.res
        return bool(_gk.grid_segment_hits((a[0] - self.x0) / r, (a[1] - self.y0) / r,
                                         (b[0] - self.x0) / r, (b[1] - self.y0) / r,
                                         self.occ, self.nx, self.ny))
