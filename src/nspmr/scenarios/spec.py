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

This module holds the :class:`Scenario` type and the top level of the format;
:mod:`.fields` reads each key and :mod:`.placement` checks where the robot
stands.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from typing import Any

from nspmr.core import checks
from nspmr.core.errors import ScenarioError
from nspmr.core.limits import (
    MAX_COORDINATE,
    MAX_RAYS,
    MAX_SENSOR_RANGE,
    MAX_SPEED,
    MAX_YAML_BYTES,
    MIN_SPEED,
)
from nspmr.core.observation import Point
from nspmr.scenarios import fields
from nspmr.scenarios.fields import point as check_point
from nspmr.scenarios.placement import validate_placement
from nspmr.sim.noise import Noise, parse_noise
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
        s, src = self, self.source or self.name
        if step is not None:
            step = fields.length(step, src, "step", MAX_COORDINATE)
            fields.check_step(step, s.extent(), src, "step")
            s = replace(s, robot=replace(s.robot, step=step))
        if sensor_range is not None:
            s = replace(s, sensor_range=fields.length(sensor_range, src, "sensor range",
                                                      MAX_SENSOR_RANGE))
        if radius is not None:
            radius = fields.radius(radius, src, "radius")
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
            d["dynamic_obstacles"] = [fields.mover_dict(m) for m in self.dynamic_obstacles]
        if self.noise.active:
            d["noise"] = self.noise.to_dict()
        d["robot"] = self.robot.to_dict()
        d["sensor"] = {"range": self.sensor_range}
        if self.sensor_rays is not None:
            d["sensor"]["rays"] = self.sensor_rays
        return d


def read_scenario(path: str | os.PathLike) -> Scenario:
    """A scenario from a YAML file: :func:`parse_scenario` of its text, named by its path.

    Parameters
    ----------
    path : str or os.PathLike
        The file (at most ``MAX_YAML_BYTES``), read by :func:`nspmr.core.checks.read_text`.

    Returns
    -------
    Scenario
        What :func:`parse_scenario` makes of the text; relative map paths are
        taken from the file's folder.

    Raises
    ------
    ScenarioError
        The file cannot be read (missing, not a regular file, too large, not
        UTF-8), or :func:`parse_scenario` refuses its text.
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
        The scenario :func:`scenario_from_dict` checks and builds.

    Raises
    ------
    ScenarioError
        The text is not YAML, or it does not describe a valid scenario; the
        message names the key.
    """
    return scenario_from_dict(checks.load_yaml(text, source), source)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """A scenario from the mapping of a scenario file, every key checked.

    Parameters
    ----------
    data : Any
        The mapping (what the YAML loads to); anything else is refused.
    source : str
        What to call it in messages; a relative map path is taken from its folder.

    Returns
    -------
    Scenario
        The checked scenario, its start and goal placed (:func:`validate_placement`).

    Raises
    ------
    ScenarioError
        The first key at fault, named with ``source``.
    """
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
    start = fields.point(data["start"], source, "start")
    goal = fields.point(data["goal"], source, "goal")
    bounds = fields.bounds(data["bounds"], source) if data.get("bounds") is not None else None
    grid = map_spec = None
    obstacles: tuple = ()
    if "map" in data:
        grid, map_spec = fields.grid_map(data["map"], source)
        if bounds is not None:
            raise ScenarioError(source, "bounds", "a map's bounds are its border; leave them out")
        bounds = grid.bounds()
    else:
        obstacles = fields.obstacles(data["obstacles"], source)
    robot = _robot(data["robot"], source) if data.get("robot") is not None else Robot()
    sensor_range, sensor_rays = 1.0, None
    if data.get("sensor") is not None:
        sensor_range, sensor_rays = _sensor(data["sensor"], source, sensor_range)
    movers = fields.movers(data.get("dynamic_obstacles") or [], source, bounds, robot.speed)
    noise = parse_noise(data["noise"], source) if data.get("noise") is not None else Noise()
    scen = Scenario(name=name, start=start, goal=goal, obstacles=obstacles, bounds=bounds,
                    robot=robot, sensor_range=sensor_range, sensor_rays=sensor_rays,
                    source=source, grid=grid, map_spec=map_spec, dynamic_obstacles=movers,
                    noise=noise)
    fields.check_step(robot.step, scen.extent(), source, "robot.step")
    validate_placement(scen)
    return scen


def _robot(v: Any, source: str) -> Robot:
    """The ``robot`` key: step, speed and radius, each defaulting to :class:`Robot`'s."""
    r = fields.mapping(v, source, "robot", ("step", "speed", "radius"))
    default = Robot()
    return Robot(step=fields.length(r.get("step", default.step), source, "robot.step",
                                    MAX_COORDINATE),
                 speed=checks.number(r.get("speed", default.speed), source, "robot.speed",
                                     lo=MIN_SPEED, hi=MAX_SPEED, unit=" m/s"),
                 radius=fields.radius(r.get("radius", 0.0), source, "robot.radius"))


def _sensor(v: Any, source: str, default_range: float) -> tuple[float, int | None]:
    """The ``sensor`` key: (range, rays); rays None means each planner's own ring."""
    s = fields.mapping(v, source, "sensor", ("rays", "range"))
    rays = s.get("rays")
    if rays is not None:
        rays = checks.integer(rays, source, "sensor.rays", lo=1, hi=MAX_RAYS)
    return fields.length(s.get("range", default_range), source, "sensor.range",
                         MAX_SENSOR_RANGE), rays
