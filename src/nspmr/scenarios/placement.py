"""Where a scenario's robot may stand: start and goal in free space, clear of its body.

:func:`validate_placement` runs on every scenario a file, a generator or the
API makes (and again when :meth:`~nspmr.scenarios.spec.Scenario.with_overrides`
changes the radius).  A round robot must be at least its radius from every
obstacle, the map's blocked cells and the bounds, and outside the grown
obstacles it moves among (:mod:`nspmr.world.configspace`), which add a small
safety margin; the message says which.
"""

from __future__ import annotations

from typing import Any, Protocol

from nspmr.core.errors import ScenarioError
from nspmr.core.observation import Point
from nspmr.scenarios.fields import point
from nspmr.world.dynamic import MovingObstacle
from nspmr.world.grid import GridMap


class _Body(Protocol):
    @property
    def radius(self) -> float: ...


class Placed(Protocol):
    """What the check reads of a scenario (a :class:`~nspmr.scenarios.spec.Scenario`)."""

    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def start(self) -> Point: ...
    @property
    def goal(self) -> Point: ...
    @property
    def obstacles(self) -> tuple[tuple[Point, ...], ...]: ...
    @property
    def bounds(self) -> tuple[Point, Point] | None: ...
    @property
    def grid(self) -> GridMap | None: ...
    @property
    def dynamic_obstacles(self) -> tuple[MovingObstacle, ...]: ...
    @property
    def robot(self) -> _Body: ...


def validate_placement(scen: Placed) -> None:
    """Check that start and goal lie in free space, strictly inside the bounds.

    Parameters
    ----------
    scen : Placed
        Its start and goal (checked as points first: the API may hand in a NaN),
        obstacles, grid, bounds, moving obstacles at t = 0 (for the start) and
        robot radius.

    Raises
    ------
    ScenarioError
        Naming ``start`` or ``goal`` (or ``robot.radius`` when the body does not
        fit between the bounds) and what it lies in or is too close to.
    """
    import shapely

    src = scen.source or scen.name
    for key, p in (("start", scen.start), ("goal", scen.goal)):
        p = point(p, src, key)          # a point given to the API (e.g. a NaN) is checked here
        if scen.grid is not None and not scen.grid.is_free(p):
            raise ScenarioError(src, key, f"{list(p)} is in or on a blocked cell of the map")
        if scen.bounds is not None:
            (x0, y0), (x1, y1) = scen.bounds
            if not (x0 < p[0] < x1 and y0 < p[1] < y1):
                raise ScenarioError(src, key, f"{list(p)} is not strictly inside the bounds")
        pt = shapely.Point(p)
        for i, poly in enumerate(scen.obstacles):
            if shapely.Polygon(poly).covers(pt):
                raise ScenarioError(src, key, f"{list(p)} lies on or inside obstacles[{i}]")
        if key == "start":
            for i, m in enumerate(scen.dynamic_obstacles):
                if shapely.Polygon(m.polygon).covers(pt):
                    raise ScenarioError(src, key, f"{list(p)} lies inside dynamic_obstacles[{i}] "
                                        "at t = 0")
    if scen.robot.radius > 0:
        _validate_body(scen, src)


def _validate_body(scen: Placed, src: str) -> None:
    """A round robot's start and goal: at least its radius from every obstacle, and
    outside the grown obstacles it moves among (which add a small safety margin)."""
    import shapely

    from nspmr.world import configspace as cs

    r = scen.robot.radius
    if scen.bounds is not None and scen.grid is None and cs.shrink_bounds(scen.bounds, r) is None:
        raise ScenarioError(src, "robot.radius", f"{r:g} m: the robot does not fit between "
                            "the bounds")
    grown_grid = cs.inflate_grid(scen.grid, r) if scen.grid is not None else None
    grown = cs.grow_polygons(scen.obstacles, r)
    near: list[tuple[str, Any]] = []
    if scen.grid is not None:
        near.append(("a blocked cell of the map", scen.grid))
    near += [(f"obstacles[{i}]", shapely.Polygon(poly)) for i, poly in enumerate(scen.obstacles)]
    if scen.bounds is not None:
        (x0, y0), (x1, y1) = scen.bounds
        near.append(("the bounds", shapely.box(x0, y0, x1, y1).exterior))
    keys = [("start", scen.start), ("goal", scen.goal)]
    for key, p in keys:
        pt = shapely.Point(p)
        for what, geom in near:
            d = _grid_distance(geom, p) if isinstance(geom, GridMap) else geom.distance(pt)
            if d < r:
                raise ScenarioError(src, key, f"{list(p)} is {d:.4g} m from {what}: closer than "
                                    f"the robot's radius {r:g} m")
        if key == "start":
            for i, m in enumerate(scen.dynamic_obstacles):
                d = shapely.Polygon(m.polygon).distance(pt)
                if d < r:
                    raise ScenarioError(src, key, f"{list(p)} is {d:.4g} m from "
                                        f"dynamic_obstacles[{i}] at t = 0: closer than the "
                                        f"robot's radius {r:g} m")
        movers = scen.dynamic_obstacles if key == "start" else ()
        if (grown_grid is not None and not grown_grid.is_free(p)) or grown.covers(pt) or any(
                shapely.Polygon(m.grown(r).polygon).covers(pt) for m in movers):
            margin = (f"the grid's inflation blocks every cell closer than {r:g} m to a "
                      "blocked cell") if scen.grid is not None else \
                (f"obstacles grow by {cs.grow_distance(r):.4g} m, so that their chords "
                 "clear the circle")
            raise ScenarioError(src, key, f"{list(p)} is at least the robot's radius {r:g} m "
                                f"from every obstacle but inside the grown ones ({margin}): "
                                "move it a little further out")


def _grid_distance(grid: GridMap, p: Point) -> float:
    """Exact distance from a point to the nearest blocked cell's square (or the border)."""
    import numpy as np

    x, y = p
    x0, y0 = grid.origin
    res = grid.resolution
    rows, cols = grid.blocked.shape
    (bx0, by0), (bx1, by1) = grid.bounds()
    best = min(x - bx0, bx1 - x, y - by0, by1 - y)        # the border is a wall
    jj, ii = np.nonzero(grid.blocked)
    if len(ii):
        dx = np.maximum(0.0, np.maximum(x0 + ii * res - x, x - (x0 + (ii + 1) * res)))
        dy = np.maximum(0.0, np.maximum(y0 + jj * res - y, y - (y0 + (jj + 1) * res)))
        best = min(best, float(np.min(np.hypot(dx, dy))))
    return max(best, 0.0)

