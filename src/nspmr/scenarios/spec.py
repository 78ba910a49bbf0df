"""Scenarios: start, goal, obstacles, bounds, robot and sensor, from YAML or built in.

The file format (units in metres)::

    name: u-trap              # optional
    start: [0, 0]
    goal: [14, 0]
    bounds: [[-6, -10], [20, 10]]   # optional [[xmin, ymin], [xmax, ymax]]; walls
    obstacles:                       # simple polygons, implicitly closed
      - [[4, -4], [9, -4], [9, 4], [4, 4]]
    # or, instead of obstacles: map: world.map (MovingAI), map: ros.yaml (map_server),
    # or map: {file: floor.png, resolution: 0.05, origin: [0, 0]}
    dynamic_obstacles:               # optional; each a polygon with one motion
      - {polygon: [[0, 5], [1, 5], [1, 6], [0, 6]], velocity: [0.5, 0], bounce: true}
      - {polygon: [...], velocity: [0, 1], period: 8}          # back and forth
      - {polygon: [...], waypoints: [[0, 0], [5, 0]], speed: 1}  # looping
    noise: {range_sigma: 0.02, dropout: 0.01, heading_sigma: 1, scale_sigma: 0.01, seed: 3}
    robot: {step: 0.2, speed: 10, radius: 0.105}   # optional; step = delta, the robot's
                                     # length; radius: a round body (default 0, a point)
    sensor: {rays: 8, range: 1.0}    # optional; rays defaults to each planner's own ring

Every problem is reported as a :class:`ScenarioError` naming the file and the
key at fault.  Every number is checked for its type, finiteness and range
against :mod:`nspmr.core.limits` (coordinates within +-1e6 m, at most 100,000
rays, a step of at least 1e-6 of the world's size, moving obstacles at most 100
times faster than the robot, ...); the YAML is read with aliases refused, at
most 32 levels deep, from a regular file of at most 4 MiB.

A robot with a ``radius`` moves in the configuration space: :meth:`Scenario.world`
grows every obstacle (and the map's blocked cells, and the moving obstacles) by
the radius and pulls the walls in (:mod:`nspmr.world.configspace`), so every
planner, unchanged, keeps its body clear; a start or goal closer than the
radius to an obstacle is refused.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import Any

from nspmr.core import checks
from nspmr.core.errors import ScenarioError
from nspmr.core.limits import (
    MAX_COORDINATE,
    MAX_MOVERS,
    MAX_RAYS,
    MAX_SENSOR_RANGE,
    MAX_SPEED,
    MAX_SPEED_RATIO,
    MAX_VERTICES,
    MAX_YAML_BYTES,
    MIN_LENGTH,
    MIN_SPEED,
    MIN_STEP_FRACTION,
)
from nspmr.core.observation import Point
from nspmr.sim.noise import Noise, parse_noise
from nspmr.world import maps
from nspmr.world.cache import world_for
from nspmr.world.dynamic import DynamicWorld, MovingObstacle
from nspmr.world.grid import GridMap, GridWorld
from nspmr.world.polygon import PolygonWorld

TOP_KEYS = ("name", "start", "goal", "bounds", "obstacles", "map", "dynamic_obstacles", "robot",
            "sensor", "noise")
__all__ = ["Scenario", "Robot", "ScenarioError", "check_point", "parse_scenario",
           "read_scenario", "scenario_from_dict", "validate_placement"]


@dataclass(frozen=True)
class Robot:
    """The robot: its length, speed and body.

    Parameters
    ----------
    step : float
        delta, the robot's length (m); NSPMR's lattice pitch is delta / 2.
    speed : float
        m/s (the paper's Table 2: 10), for the travel time.
    radius : float
        A round body (m), as nav2's ``robot_radius``; 0 is a point robot.
    """

    step: float = 0.2     # delta, the robot's length; NSPMR's lattice pitch is delta/2
    speed: float = 10.0   # m/s, Table 2
    radius: float = 0.0   # m: a round body (nav2's robot_radius); 0 is a point robot

    def to_dict(self) -> dict:
        """The robot as the ``robot:`` key of a scenario file.

        Returns
        -------
        dict
            ``step`` and ``speed``, and ``radius`` when it has a body.
        """
        d = {"step": self.step, "speed": self.speed}
        if self.radius > 0:
            d["radius"] = self.radius
        return d


@dataclass(frozen=True)
class Scenario:
    """A world, a start and a goal, the robot and its sensor: what a run needs.

    Made by :func:`nspmr.load_scenario` (or :func:`read_scenario`,
    :func:`parse_scenario`), which check it; ``docs/formats.md`` describes the
    file.

    Parameters
    ----------
    name : str
        Shown in results and reports.
    start, goal : (float, float)
        Metres.
    obstacles : tuple of polygons
        Each a tuple of (x, y) vertices, simple, in metres.
    bounds : ((float, float), (float, float)) or None
        The lower-left and upper-right corners of walls round the world; None: unbounded.
    robot : Robot
        The robot's length, speed and radius.
    sensor_range : float
        d, the range of every ray (m).
    sensor_rays : int or None
        The ring size; None: each planner's own default.
    source : str
        The file it came from, for messages.
    grid : GridMap or None
        An occupancy grid, instead of the polygons.
    map_spec : dict or None
        How the grid was loaded (for ``nspmr scenario --export``).
    dynamic_obstacles : tuple of MovingObstacle
        Obstacles that move with the simulated time.
    noise : Noise
        Sensor and odometry noise of its runs.
    """

    name: str
    start: Point
    goal: Point
    obstacles: tuple[tuple[Point, ...], ...] = ()
    bounds: tuple[Point, Point] | None = None
    robot: Robot = field(default_factory=Robot)
    sensor_range: float = 1.0            # d, the range of every ray (m)
    sensor_rays: int | None = None       # ring size; None: each planner's own default
    source: str = ""
    grid: GridMap | None = None          # an occupancy grid instead of (or besides) polygons
    map_spec: dict | None = None         # how the grid was loaded (for export)
    dynamic_obstacles: tuple[MovingObstacle, ...] = ()
    noise: Noise = field(default_factory=Noise)

    def world(self) -> PolygonWorld | GridWorld | DynamicWorld:
        """The world the robot's centre moves in: the obstacles grown by its radius.

        Built by :func:`nspmr.world.cache.world_for`, so equal geometry gives the
        same (cached) world.

        Returns
        -------
        PolygonWorld, GridWorld or DynamicWorld
            The world the simulator senses and checks moves in.

        Raises
        ------
        ScenarioError
            The robot's body does not fit between the bounds.
        """
        return world_for(self.obstacles, self.bounds, self.grid, self.dynamic_obstacles,
                         self.robot.radius, self.source or self.name)

    def with_overrides(self, *, step: float | None = None,
                       sensor_range: float | None = None,
                       radius: float | None = None) -> Scenario:
        """A copy with another robot length, sensor range or radius (None: unchanged).

        Parameters
        ----------
        step, sensor_range, radius : float, optional
            Metres, each checked as in a scenario file.

        Returns
        -------
        Scenario
            The copy (``self`` when nothing changes).

        Raises
        ------
        ScenarioError
            A value out of range, or a start or goal that the new body leaves
            too close to an obstacle.
        """
        s = self
        if step is not None:
            step = _length(step, s.source or s.name, "step", MAX_COORDINATE)
            _check_step(step, s.extent(), s.source or s.name, "step")
            s = replace(s, robot=replace(s.robot, step=step))
        if sensor_range is not None:
            s = replace(s, sensor_range=_length(sensor_range, s.source or s.name, "sensor range",
                                                MAX_SENSOR_RANGE))
        if radius is not None:
            radius = _radius(radius, s.source or s.name, "radius")
            if radius != s.robot.radius:
                s = replace(s, robot=replace(s.robot, radius=radius))
                validate_placement(s)
        return s

    def extent(self) -> tuple[float, float, float, float]:
        """The box the world spans.

        Returns
        -------
        (float, float, float, float)
            (xmin, ymin, xmax, ymax) of the bounds, or of the start, goal and obstacles.
        """
        if self.bounds is not None:
            (x0, y0), (x1, y1) = self.bounds
            return x0, y0, x1, y1
        xs = [self.start[0], self.goal[0]] + [p[0] for poly in self.obstacles for p in poly]
        ys = [self.start[1], self.goal[1]] + [p[1] for poly in self.obstacles for p in poly]
        return min(xs), min(ys), max(xs), max(ys)

    def to_dict(self) -> dict:
        """The scenario as the mapping of a scenario file (``nspmr scenario --export``).

        Returns
        -------
        dict
            Keys as ``docs/formats.md`` describes them; a grid as its ``map:`` entry.
        """
        d: dict[str, Any] = {"name": self.name, "start": list(self.start),
                             "goal": list(self.goal)}
        if self.bounds is not None:
            d["bounds"] = [list(self.bounds[0]), list(self.bounds[1])]
        if self.map_spec is not None:
            d["map"] = dict(self.map_spec)
        else:
            d["obstacles"] = [[list(p) for p in poly] for poly in self.obstacles]
        if self.dynamic_obstacles:
            d["dynamic_obstacles"] = [_mover_dict(m) for m in self.dynamic_obstacles]
        if self.noise.active:
            d["noise"] = self.noise.to_dict()
        d["robot"] = self.robot.to_dict()
        d["sensor"] = {"range": self.sensor_range}
        if self.sensor_rays is not None:
            d["sensor"]["rays"] = self.sensor_rays
        return d


def read_scenario(path: str | os.PathLike) -> Scenario:
    """A scenario from a YAML file.

    Parameters
    ----------
    path : str or os.PathLike
        The file (at most ``MAX_YAML_BYTES``).

    Returns
    -------
    Scenario
        The checked scenario.

    Raises
    ------
    ScenarioError
        The file cannot be read or does not describe a valid scenario; the
        message names the file and the key.
    """
    text = os.fspath(path)
    return parse_scenario(checks.read_text(text, MAX_YAML_BYTES, "scenario file"), source=text)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """A scenario from YAML text.

    Parameters
    ----------
    text : str
        The YAML (aliases are refused and nesting is bounded:
        :func:`nspmr.core.checks.load_yaml`).
    source : str
        What to call it in messages.

    Returns
    -------
    Scenario
        The checked scenario.

    Raises
    ------
    ScenarioError
        The text does not describe a valid scenario; the message names the key.
    """
    return scenario_from_dict(checks.load_yaml(text, source), source)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    if not isinstance(data, dict):
        raise ScenarioError(source, None, "expected a mapping with keys start, goal, obstacles")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise ScenarioError(source, checks.echo(unknown[0]),
                            "unknown key (allowed: " + ", ".join(TOP_KEYS) + ")")
    for key in ("start", "goal"):
        if key not in data:
            raise ScenarioError(source, key, "missing required key")
    if "obstacles" not in data and "map" not in data:
        raise ScenarioError(source, "obstacles", "missing required key (or give a map)")
    if "obstacles" in data and "map" in data:
        raise ScenarioError(source, "map", "give either obstacles or a map, not both")
    name = data.get("name", os.path.splitext(os.path.basename(source))[0] or "scenario")
    if not isinstance(name, str):
        raise ScenarioError(source, "name", "must be a string")
    start = _point(data["start"], source, "start")
    goal = _point(data["goal"], source, "goal")
    bounds = None
    if data.get("bounds") is not None:
        b = data["bounds"]
        if not isinstance(b, (list, tuple)) or len(b) != 2:
            raise ScenarioError(source, "bounds", "must be [[xmin, ymin], [xmax, ymax]]")
        lo = _point(b[0], source, "bounds[0]")
        hi = _point(b[1], source, "bounds[1]")
        if not (lo[0] < hi[0] and lo[1] < hi[1]):
            raise ScenarioError(source, "bounds", "needs xmin < xmax and ymin < ymax")
        bounds = (lo, hi)
    grid = map_spec = None
    obstacles: tuple = ()
    if "map" in data:
        grid, map_spec = _map(data["map"], source)
        if bounds is not None:
            raise ScenarioError(source, "bounds", "a map's bounds are its border; leave them out")
        bounds = grid.bounds()
    else:
        obstacles = _obstacles(data["obstacles"], source)
    robot = Robot()
    if data.get("robot") is not None:
        r = _mapping(data["robot"], source, "robot", ("step", "speed", "radius"))
        robot = Robot(step=_length(r.get("step", robot.step), source, "robot.step",
                                   MAX_COORDINATE),
                      speed=checks.number(r.get("speed", robot.speed), source, "robot.speed",
                                          lo=MIN_SPEED, hi=MAX_SPEED, unit=" m/s"),
                      radius=_radius(r.get("radius", 0.0), source, "robot.radius"))
    sensor_range, sensor_rays = 1.0, None
    if data.get("sensor") is not None:
        s = _mapping(data["sensor"], source, "sensor", ("rays", "range"))
        sensor_rays = s.get("rays")
        if sensor_rays is not None:
            sensor_rays = checks.integer(sensor_rays, source, "sensor.rays", lo=1, hi=MAX_RAYS)
        sensor_range = _length(s.get("range", sensor_range), source, "sensor.range",
                               MAX_SENSOR_RANGE)
    movers = _movers(data.get("dynamic_obstacles") or [], source, bounds, robot.speed)
    noise = parse_noise(data["noise"], source) if data.get("noise") is not None else Noise()
    scen = Scenario(name=name, start=start, goal=goal, obstacles=obstacles, bounds=bounds,
                    robot=robot, sensor_range=sensor_range, sensor_rays=sensor_rays,
                    source=source, grid=grid, map_spec=map_spec, dynamic_obstacles=movers,
                    noise=noise)
    _check_step(robot.step, scen.extent(), source, "robot.step")
    validate_placement(scen)
    return scen


def validate_placement(scen: Scenario) -> None:
    """Start and goal must lie in free space, strictly inside the bounds."""
    import shapely

    src = scen.source or scen.name
    for key, p in (("start", scen.start), ("goal", scen.goal)):
        p = _point(p, src, key)          # a point given to the API (e.g. a NaN) is checked here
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


def _validate_body(scen: Scenario, src: str) -> None:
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


def _number(v: Any, source: str, key: str) -> float:
    return checks.number(v, source, key)


def _positive(v: Any, source: str, key: str) -> float:
    return checks.number(v, source, key, lo=0.0, lo_open=True)


def _length(v: Any, source: str, key: str, hi: float) -> float:
    """A length in metres: a step, a range, a resolution (at least MIN_LENGTH)."""
    return checks.number(v, source, key, lo=MIN_LENGTH, hi=hi, unit=" m")


def _check_step(step: float, extent, source: str, key: str) -> None:
    """A step of at least MIN_STEP_FRACTION of the world's size (the larger side of its extent)."""
    x0, y0, x1, y1 = extent
    size = max(x1 - x0, y1 - y0)
    if step < MIN_STEP_FRACTION * size:
        raise ScenarioError(source, key, f"{step:g} m is below {MIN_STEP_FRACTION:g} of the "
                            f"world's size {size:g} m (at least {MIN_STEP_FRACTION * size:g} m)")


def check_point(v: Any, source: str, key: str) -> Point:
    """A point [x, y] of two finite numbers within +-MAX_COORDINATE, else ScenarioError."""
    return _point(v, source, key)


def _radius(v: Any, source: str, key: str) -> float:
    """A robot's radius in metres: zero (a point) or more, finite, at most MAX_COORDINATE."""
    return checks.number(v, source, key, lo=0.0, hi=MAX_COORDINATE, unit=" m")


def _point(v: Any, source: str, key: str) -> Point:
    if not (isinstance(v, (list, tuple)) or getattr(v, "shape", None) == (2,)):
        raise ScenarioError(source, key, f"expected a point [x, y], got {checks.echo(v)}")
    return checks.point(v, source, key)


def _mapping(v: Any, source: str, key: str, allowed: tuple[str, ...]) -> dict:
    if not isinstance(v, dict):
        raise ScenarioError(source, key, "expected a mapping")
    for k in v:
        if k not in allowed:
            raise ScenarioError(source, f"{key}.{checks.echo(k)}",
                                "unknown key (allowed: " + ", ".join(allowed) + ")")
    return v


def _map(v: Any, source: str) -> tuple[GridMap, dict]:
    """The ``map`` key: a MovingAI .map, a ROS map_server YAML, or an image with a resolution."""
    spec = {"file": v} if isinstance(v, str) else v
    if not isinstance(spec, dict) or not isinstance(spec.get("file"), str):
        raise ScenarioError(source, "map", "expected a file name, or {file: ..., resolution: ...}")
    for k in spec:
        if k not in ("file", "resolution", "origin", "unknown"):
            raise ScenarioError(source, f"map.{checks.echo(k)}",
                                "unknown key (allowed: file, resolution, origin, unknown)")
    path = spec["file"]
    if not os.path.isabs(path) and source and os.path.exists(source):
        path = os.path.join(os.path.dirname(os.path.abspath(source)), path)
    ext = os.path.splitext(path)[1].lower()
    if "unknown" in spec and ext not in (".yaml", ".yml"):
        raise ScenarioError(source, "map.unknown", "unknown cells are a ROS map's (a "
                            "map_server .yaml)")
    if spec.get("unknown", "free") not in maps.UNKNOWN:
        raise ScenarioError(source, "map.unknown", f"must be one of {', '.join(maps.UNKNOWN)}, "
                            f"got {checks.echo(spec['unknown'])}")
    if ext == ".map":
        grid = maps.load_movingai_map(path)
    elif ext in (".yaml", ".yml"):
        grid = maps.load_ros_map(path, spec.get("unknown"))
    elif ext in (".png", ".pgm"):
        if "resolution" not in spec:
            raise ScenarioError(source, "map.resolution", "an image map needs a resolution")
        origin = _point(spec.get("origin", [0, 0]), source, "map.origin")
        grid = maps.load_image_map(path, _length(spec["resolution"], source, "map.resolution",
                                                 MAX_COORDINATE), origin)
    else:
        raise ScenarioError(source, "map", f"unknown map type {ext or '(none)'} "
                            "(.map, .yaml, .png or .pgm)")
    return grid, dict(spec)


MOVER_KEYS = ("polygon", "velocity", "bounce", "period", "waypoints", "speed")


def _movers(v: Any, source: str, bounds, robot_speed: float) -> tuple[MovingObstacle, ...]:
    if not isinstance(v, (list, tuple)):
        raise ScenarioError(source, "dynamic_obstacles", "expected a list of moving obstacles")
    if len(v) > MAX_MOVERS:
        raise ScenarioError(source, "dynamic_obstacles", f"{len(v):,} moving obstacles is above "
                            f"the limit of {MAX_MOVERS:,}")

    def check_speed(speed: float, key: str) -> None:
        # the swept collision check's work grows with this ratio (see nspmr.core.limits)
        if speed > MAX_SPEED_RATIO * robot_speed:
            raise ScenarioError(source, key, f"{speed:g} m/s is more than {MAX_SPEED_RATIO:g} "
                                f"times the robot's speed (robot.speed: {robot_speed:g} m/s)")

    out = []
    for i, m in enumerate(v):
        key = f"dynamic_obstacles[{i}]"
        m = _mapping(m, source, key, MOVER_KEYS)
        if "polygon" not in m:
            raise ScenarioError(source, f"{key}.polygon", "missing required key")
        poly = _polygon(m["polygon"], source, f"{key}.polygon")
        has_v, has_w = "velocity" in m, "waypoints" in m
        if not has_v and not has_w:
            raise ScenarioError(source, key, "no motion: give velocity (with bounce or period) "
                                "or waypoints with speed")
        if has_v and has_w:
            raise ScenarioError(source, key, "give either velocity or waypoints, not both")
        if has_v:
            vel = _velocity(m["velocity"], source, f"{key}.velocity")
            if vel == (0.0, 0.0):
                raise ScenarioError(source, f"{key}.velocity", "no motion: the velocity is zero")
            check_speed(math.hypot(*vel), f"{key}.velocity")
            if "speed" in m:
                raise ScenarioError(source, f"{key}.speed", "speed goes with waypoints")
            bounce = m.get("bounce", False)
            if not isinstance(bounce, bool):
                raise ScenarioError(source, f"{key}.bounce", "must be true or false")
            if bounce and bounds is None:
                raise ScenarioError(source, f"{key}.bounce", "bouncing needs the scenario's bounds")
            period = _positive(m["period"], source, f"{key}.period") if "period" in m else None
            if bounce and period is not None:
                raise ScenarioError(source, key, "give either bounce or period, not both")
            out.append(MovingObstacle(poly, velocity=vel, bounce=bounce, period=period,
                                      bounds=bounds))
        else:
            wps = m["waypoints"]
            if not isinstance(wps, (list, tuple)) or len(wps) < 2:
                raise ScenarioError(source, f"{key}.waypoints", "needs at least two points")
            if len(wps) > MAX_VERTICES:
                raise ScenarioError(source, f"{key}.waypoints", f"{len(wps):,} points is above "
                                    f"the limit of {MAX_VERTICES:,}")
            pts = tuple(_point(p, source, f"{key}.waypoints[{j}]") for j, p in enumerate(wps))
            if len(set(pts)) < 2:
                raise ScenarioError(source, f"{key}.waypoints", "no motion: the waypoints are "
                                    f"all one point {list(pts[0])}")
            if "speed" not in m:
                raise ScenarioError(source, f"{key}.speed", "waypoints need a speed")
            speed = checks.number(m["speed"], source, f"{key}.speed", lo=0.0, lo_open=True,
                                  hi=MAX_SPEED, unit=" m/s")
            check_speed(speed, f"{key}.speed")
            for k in ("bounce", "period"):
                if k in m:
                    raise ScenarioError(source, f"{key}.{k}", f"{k} goes with velocity")
            out.append(MovingObstacle(poly, waypoints=pts, speed=speed))
    return tuple(out)


def _mover_dict(m: MovingObstacle) -> dict:
    d: dict[str, Any] = {"polygon": [list(p) for p in m.polygon]}
    if m.waypoints is not None:
        d["waypoints"] = [list(p) for p in m.waypoints]
        d["speed"] = m.speed
    else:
        d["velocity"] = list(m.velocity)
        if m.bounce:
            d["bounce"] = True
        if m.period is not None:
            d["period"] = m.period
    return d


def _velocity(v: Any, source: str, key: str) -> Point:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ScenarioError(source, key, f"expected [vx, vy], got {checks.echo(v)}")
    return (checks.number(v[0], source, key, lo=-MAX_SPEED, hi=MAX_SPEED, unit=" m/s"),
            checks.number(v[1], source, key, lo=-MAX_SPEED, hi=MAX_SPEED, unit=" m/s"))


def _obstacles(v: Any, source: str) -> tuple[tuple[Point, ...], ...]:
    if not isinstance(v, (list, tuple)):
        raise ScenarioError(source, "obstacles", "expected a list of polygons")
    total = sum(len(p) for p in v if isinstance(p, (list, tuple)))
    if total > MAX_VERTICES:
        raise ScenarioError(source, "obstacles", f"{total:,} vertices is above the limit of "
                            f"{MAX_VERTICES:,}")
    return tuple(_polygon(poly, source, f"obstacles[{i}]") for i, poly in enumerate(v))


def _polygon(poly: Any, source: str, key: str) -> tuple[Point, ...]:
    import shapely
    from shapely.validation import explain_validity

    if not isinstance(poly, (list, tuple)):
        raise ScenarioError(source, key, "expected a list of [x, y] vertices, got "
                            + checks.echo(poly))
    if len(poly) > MAX_VERTICES:
        raise ScenarioError(source, key, f"{len(poly):,} vertices is above the limit of "
                            f"{MAX_VERTICES:,}")
    pts = [_point(p, source, f"{key}[{j}]") for j, p in enumerate(poly)]
    if len(pts) > 1 and pts[0] == pts[-1]:
        pts = pts[:-1]  # an explicitly closed ring
    if len(pts) < 3:
        raise ScenarioError(source, key, f"a polygon needs at least 3 vertices, got {len(pts)}")
    shape = shapely.Polygon(pts)
    if not shape.is_valid:
        raise ScenarioError(source, key, "not a simple polygon: "
                            + checks.cut(explain_validity(shape)))
    if shape.area <= 0:
        raise ScenarioError(source, key, "polygon has zero area")
    return tuple(pts)
