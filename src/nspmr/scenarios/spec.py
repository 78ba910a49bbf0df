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
key at fault.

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

import yaml

from nspmr.world import maps
from nspmr.world.dynamic import DynamicWorld, MovingObstacle
from nspmr.core.errors import ScenarioError
from nspmr.sim.noise import Noise, parse_noise
from nspmr.world.grid import GridMap, GridWorld
from nspmr.core.observation import Point
from nspmr.world.polygon import PolygonWorld

TOP_KEYS = ("name", "start", "goal", "bounds", "obstacles", "map", "dynamic_obstacles", "robot",
            "sensor", "noise")
__all__ = ["Scenario", "Robot", "ScenarioError", "parse_scenario", "read_scenario",
           "scenario_from_dict", "validate_placement"]


@dataclass(frozen=True)
class Robot:
    step: float = 0.2     # delta, the robot's length; NSPMR's lattice pitch is delta/2
    speed: float = 10.0   # m/s, Table 2
    radius: float = 0.0   # m: a round body (nav2's robot_radius); 0 is a point robot

    def to_dict(self) -> dict:
        d = {"step": self.step, "speed": self.speed}
        if self.radius > 0:
            d["radius"] = self.radius
        return d


@dataclass(frozen=True)
class Scenario:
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
        """The world the robot's centre moves in: the obstacles grown by its radius."""
        r = self.robot.radius
        if r > 0:
            return self._grown_world(r)
        static = GridWorld(self.grid) if self.grid is not None else \
            PolygonWorld(self.obstacles, self.bounds)
        if self.dynamic_obstacles:
            return DynamicWorld(static, list(self.dynamic_obstacles))
        return static

    def _grown_world(self, r: float) -> PolygonWorld | GridWorld | DynamicWorld:
        from nspmr.world import configspace as cs

        src = self.source or self.name
        if self.grid is not None:
            static = GridWorld(cs.inflate_grid(self.grid, r))
        else:
            bounds = None
            if self.bounds is not None:
                bounds = cs.shrink_bounds(self.bounds, r)
                if bounds is None:
                    raise ScenarioError(src, "robot.radius", f"{r:g} m: the robot does not "
                                        "fit between the bounds")
            static = PolygonWorld(cs.rings(cs.grow_polygons(self.obstacles, r)), bounds)
        if self.dynamic_obstacles:
            return DynamicWorld(static, [m.grown(r) for m in self.dynamic_obstacles])
        return static

    def with_overrides(self, *, step: float | None = None,
                       sensor_range: float | None = None,
                       radius: float | None = None) -> "Scenario":
        s = self
        if step is not None:
            _positive(step, s.source or s.name, "step")
            s = replace(s, robot=replace(s.robot, step=float(step)))
        if sensor_range is not None:
            _positive(sensor_range, s.source or s.name, "sensor range")
            s = replace(s, sensor_range=float(sensor_range))
        if radius is not None and float(radius) != s.robot.radius:
            _nonnegative(radius, s.source or s.name, "radius")
            s = replace(s, robot=replace(s.robot, radius=float(radius)))
            validate_placement(s)
        return s

    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the bounds, or of everything in the scene."""
        if self.bounds is not None:
            (x0, y0), (x1, y1) = self.bounds
            return x0, y0, x1, y1
        xs = [self.start[0], self.goal[0]] + [p[0] for poly in self.obstacles for p in poly]
        ys = [self.start[1], self.goal[1]] + [p[1] for poly in self.obstacles for p in poly]
        return min(xs), min(ys), max(xs), max(ys)

    def to_dict(self) -> dict:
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
    """A scenario from a YAML file."""
    text = os.fspath(path)
    if not os.path.exists(text):
        raise ScenarioError(text, None, "no such file")
    if os.path.isdir(text):
        raise ScenarioError(text, None, "is a directory, not a scenario file")
    try:
        with open(text, encoding="utf-8") as f:
            raw = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(text, None, f"cannot read: {e}") from None
    return parse_scenario(raw, source=text)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ScenarioError(source, None, f"malformed YAML{where}: {problem}") from None
    return scenario_from_dict(data, source)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    if not isinstance(data, dict):
        raise ScenarioError(source, None, "expected a mapping with keys start, goal, obstacles")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise ScenarioError(source, str(unknown[0]),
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
        robot = Robot(step=_positive(r.get("step", robot.step), source, "robot.step"),
                      speed=_positive(r.get("speed", robot.speed), source, "robot.speed"),
                      radius=_nonnegative(r.get("radius", 0.0), source, "robot.radius"))
    sensor_range, sensor_rays = 1.0, None
    if data.get("sensor") is not None:
        s = _mapping(data["sensor"], source, "sensor", ("rays", "range"))
        sensor_rays = s.get("rays")
        if sensor_rays is not None and (not isinstance(sensor_rays, int)
                                        or isinstance(sensor_rays, bool) or sensor_rays < 1):
            raise ScenarioError(source, "sensor.rays",
                                f"must be a positive integer, got {sensor_rays!r}")
        sensor_range = _positive(s.get("range", sensor_range), source, "sensor.range")
    movers = _movers(data.get("dynamic_obstacles") or [], source, bounds)
    noise = parse_noise(data["noise"], source) if data.get("noise") is not None else Noise()
    scen = Scenario(name=name, start=start, goal=goal, obstacles=obstacles, bounds=bounds,
                    robot=robot, sensor_range=sensor_range, sensor_rays=sensor_rays,
                    source=source, grid=grid, map_spec=map_spec, dynamic_obstacles=movers,
                    noise=noise)
    validate_placement(scen)
    return scen


def validate_placement(scen: Scenario) -> None:
    """Start and goal must lie in free space, strictly inside the bounds."""
    import shapely

    src = scen.source or scen.name
    for key, p in (("start", scen.start), ("goal", scen.goal)):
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
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(source, key, f"expected a number, got {v!r}")
    f = float(v)
    if not math.isfinite(f):
        raise ScenarioError(source, key, f"must be finite, got {v!r}")
    return f


def _positive(v: Any, source: str, key: str) -> float:
    f = _number(v, source, key)
    if f <= 0:
        raise ScenarioError(source, key, f"must be positive, got {v!r}")
    return f


def _nonnegative(v: Any, source: str, key: str) -> float:
    f = _number(v, source, key)
    if f < 0:
        raise ScenarioError(source, key, f"must be zero or positive, got {v!r}")
    return f


def _point(v: Any, source: str, key: str) -> Point:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ScenarioError(source, key, f"expected a point [x, y], got {v!r}")
    return (_number(v[0], source, key), _number(v[1], source, key))


def _mapping(v: Any, source: str, key: str, allowed: tuple[str, ...]) -> dict:
    if not isinstance(v, dict):
        raise ScenarioError(source, key, "expected a mapping")
    for k in v:
        if k not in allowed:
            raise ScenarioError(source, f"{key}.{k}",
                                "unknown key (allowed: " + ", ".join(allowed) + ")")
    return v


def _map(v: Any, source: str) -> tuple[GridMap, dict]:
    """The ``map`` key: a MovingAI .map, a ROS map_server YAML, or an image with a resolution."""
    spec = {"file": v} if isinstance(v, str) else v
    if not isinstance(spec, dict) or not isinstance(spec.get("file"), str):
        raise ScenarioError(source, "map", "expected a file name, or {file: ..., resolution: ...}")
    for k in spec:
        if k not in ("file", "resolution", "origin"):
            raise ScenarioError(source, f"map.{k}", "unknown key (allowed: file, resolution, origin)")
    path = spec["file"]
    if not os.path.isabs(path) and source and os.path.exists(source):
        path = os.path.join(os.path.dirname(os.path.abspath(source)), path)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".map":
        grid = maps.load_movingai_map(path)
    elif ext in (".yaml", ".yml"):
        grid = maps.load_ros_map(path)
    elif ext in (".png", ".pgm"):
        if "resolution" not in spec:
            raise ScenarioError(source, "map.resolution", "an image map needs a resolution")
        origin = _point(spec.get("origin", [0, 0]), source, "map.origin")
        grid = maps.load_image_map(path, _positive(spec["resolution"], source, "map.resolution"),
                                   origin)
    else:
        raise ScenarioError(source, "map", f"unknown map type {ext or '(none)'} "
                            "(.map, .yaml, .png or .pgm)")
    return grid, dict(spec)


MOVER_KEYS = ("polygon", "velocity", "bounce", "period", "waypoints", "speed")


def _movers(v: Any, source: str, bounds) -> tuple[MovingObstacle, ...]:
    if not isinstance(v, (list, tuple)):
        raise ScenarioError(source, "dynamic_obstacles", "expected a list of moving obstacles")
    out = []
    for i, m in enumerate(v):
        key = f"dynamic_obstacles[{i}]"
        m = _mapping(m, source, key, MOVER_KEYS)
        if "polygon" not in m:
            raise ScenarioError(source, f"{key}.polygon", "missing required key")
        poly = _obstacles([m["polygon"]], source)[0]
        has_v, has_w = "velocity" in m, "waypoints" in m
        if not has_v and not has_w:
            raise ScenarioError(source, key, "no motion: give velocity (with bounce or period) "
                                "or waypoints with speed")
        if has_v and has_w:
            raise ScenarioError(source, key, "give either velocity or waypoints, not both")
        if has_v:
            vel = _point(m["velocity"], source, f"{key}.velocity")
            if vel == (0.0, 0.0):
                raise ScenarioError(source, f"{key}.velocity", "no motion: the velocity is zero")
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
            pts = tuple(_point(p, source, f"{key}.waypoints[{j}]") for j, p in enumerate(wps))
            if "speed" not in m:
                raise ScenarioError(source, f"{key}.speed", "waypoints need a speed")
            speed = _number(m["speed"], source, f"{key}.speed")
            if speed <= 0:
                raise ScenarioError(source, f"{key}.speed", f"must be positive, got {speed!r}")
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


def _obstacles(v: Any, source: str) -> tuple[tuple[Point, ...], ...]:
    import shapely
    from shapely.validation import explain_validity

    if not isinstance(v, (list, tuple)):
        raise ScenarioError(source, "obstacles", "expected a list of polygons")
    out = []
    for i, poly in enumerate(v):
        key = f"obstacles[{i}]"
        if not isinstance(poly, (list, tuple)):
            raise ScenarioError(source, key, "expected a list of [x, y] vertices")
        pts = [_point(p, source, f"{key}[{j}]") for j, p in enumerate(poly)]
        if len(pts) > 1 and pts[0] == pts[-1]:
            pts = pts[:-1]  # an explicitly closed ring
        if len(pts) < 3:
            raise ScenarioError(source, key, f"a polygon needs at least 3 vertices, got {len(pts)}")
        shape = shapely.Polygon(pts)
        if not shape.is_valid:
            raise ScenarioError(source, key, "not a simple polygon: " + explain_validity(shape))
        if shape.area <= 0:
            raise ScenarioError(source, key, "polygon has zero area")
        out.append(tuple(pts))
    return tuple(out)
