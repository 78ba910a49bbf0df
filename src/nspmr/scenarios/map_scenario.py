"""A scenario on a map file: a MovingAI ``.map`` (with ``.scen`` rows), an image, a ROS map.

The loaders of :mod:`nspmr.world.maps` read the grid; this module places the
robot on it (start and goal, in metres or in MovingAI cells) and gives it a
body that suits the map: on a MovingAI map or an image the robot's length is
two cells and its sensors reach three; a ROS map is a real place in metres, so
there the robot is a TurtleBot3's (laser range 3.5 m, top speed 0.22 m/s).
:func:`nspmr.api.load_scenario` calls it for every map path.
"""

from __future__ import annotations

import logging
import os

from nspmr.core.observation import Point
from nspmr.scenarios.spec import Robot, Scenario, ScenarioError, check_point, validate_placement
from nspmr.world import maps
from nspmr.world.grid import GridMap

log = logging.getLogger("nspmr.api")

MAP_EXTENSIONS = (".map", ".png", ".pgm")

#: the sensor range on a ROS map: a TurtleBot3's LDS-01 laser, 0.12 to 3.5 m (ROBOTIS,
#: TurtleBot3 e-Manual, Specifications; docs/maps.md)
ROS_SENSOR_RANGE = 3.5
#: the speed on a ROS map: a TurtleBot3 Burger's maximum translational velocity (same source)
ROS_SPEED = 0.22


def _is_ros_map(path: str) -> bool:
    if not path.lower().endswith((".yaml", ".yml")) or not os.path.isfile(path):
        return False
    try:
        with open(path, encoding="utf-8") as f:
            head = f.read(4096)
    except (OSError, UnicodeDecodeError):
        return False
    return any(line.split(":")[0].strip() == "image" for line in head.splitlines())


def load_map_scenario(path: str, *, start: Point | None = None, goal: Point | None = None,
                      scen: str | None = None, row: int | None = None,
                      resolution: float | None = None, unknown: str | None = None) -> Scenario:
    """A scenario on a map file; see :func:`nspmr.api.load_scenario`.

    The robot's length follows the grid: two cells, so NSPMR's lattice (pitch
    delta/2) runs through the cell centres.  On a MovingAI map or an image the
    sensors reach three cells and the robot moves at the package's 10 m/s.  A
    ROS map is a real place in metres, so there the robot is a mobile robot's:
    a TurtleBot3's laser range of 3.5 m (:data:`ROS_SENSOR_RANGE`) and top
    speed of 0.22 m/s (:data:`ROS_SPEED`).
    """
    ext = os.path.splitext(path)[1].lower()
    spec: dict = {"file": path}
    if ext == ".map":
        grid = maps.load_movingai_map(path)
        start, goal, name = _movingai_placement(path, grid, start, goal, scen, row)
    elif ext in (".png", ".pgm"):
        if resolution is None:
            raise ScenarioError(path, "--resolution", "an image map needs a resolution (m/pixel)")
        grid = maps.load_image_map(path, resolution)
        spec["resolution"] = resolution
        name = os.path.basename(path)
    else:
        grid = maps.load_ros_map(path, unknown)
        if unknown is not None:
            spec["unknown"] = unknown
        name = os.path.basename(path)
    if unknown is not None and ext in (".map", ".png", ".pgm"):
        raise ScenarioError(path, "--unknown", "unknown cells are a ROS map's (a map_server "
                            ".yaml); this map has none")
    if start is None or goal is None:       # a .map's are set (or refused) by now
        raise ScenarioError(path, "--start", "a map needs --start X,Y and --goal X,Y (metres)")
    res = grid.resolution
    ros = ext not in (".map", ".png", ".pgm")
    log.info("map %s: %d x %d cells at %g m%s", path, grid.shape[1], grid.shape[0], res,
             f", unknown cells {unknown or 'free'}" if ros else "")
    s = Scenario(name=name, start=(float(start[0]), float(start[1])),
                 goal=(float(goal[0]), float(goal[1])), bounds=grid.bounds(),
                 robot=Robot(step=2.0 * res, speed=ROS_SPEED) if ros else Robot(step=2.0 * res),
                 sensor_range=max(ROS_SENSOR_RANGE, 3.0 * res) if ros else 3.0 * res,
                 source=path, grid=grid, map_spec=spec)
    try:
        validate_placement(s)
    except ScenarioError as e:
        raise ScenarioError(path, f"--{e.key}" if e.key in ("start", "goal") else e.key,
                            e.problem) from None
    return s


def _movingai_placement(path: str, grid: GridMap, start: Point | None, goal: Point | None,
                        scen: str | None, row: int | None) -> tuple[Point, Point, str]:
    """A MovingAI map's start and goal (metres, at the cells' centres) and the scenario's
    name: from ``--scen``/``--row``, or from the ``start`` and ``goal`` cells."""
    if scen is not None:
        if start is not None or goal is not None:
            raise ScenarioError(path, "--start", "give either --scen/--row or --start/--goal")
        rows = maps.load_movingai_scen(scen, grid)
        if row is None:
            raise ScenarioError(scen, "--row", "which row of the .scen file? (0-based)")
        if not 0 <= row < len(rows):
            raise ScenarioError(scen, "--row", f"{row} is out of range: the file has "
                                f"{len(rows)} rows (0 to {len(rows) - 1})")
        start, goal = rows[row].start, rows[row].goal
        name = f"{os.path.basename(path)}#{row}"
    else:
        if row is not None:
            raise ScenarioError(path, "--row", "--row goes with --scen")
        name = os.path.basename(path)
    if start is None or goal is None:
        raise ScenarioError(path, "--start", "a .map needs --start X,Y and --goal X,Y "
                            "(MovingAI cells), or --scen FILE --row K")
    cells = {}
    for key, c in (("start", start), ("goal", goal)):
        x, y = check_point(c, path, f"--{key}")      # finite, within the coordinate limit
        if x != int(x) or y != int(y):
            raise ScenarioError(path, f"--{key}", f"MovingAI cells are whole numbers, got {c}")
        rows_, cols_ = grid.shape
        if not (0 <= x < cols_ and 0 <= y < rows_):
            raise ScenarioError(path, f"--{key}", f"cell ({x:g}, {y:g}) is outside the "
                                f"{cols_}x{rows_} map")
        if grid.blocked[rows_ - 1 - int(y), int(x)]:
            raise ScenarioError(path, f"--{key}", f"cell ({x:g}, {y:g}) is blocked")
        cells[key] = maps.movingai_centre(grid, int(x), int(y))
    return cells["start"], cells["goal"], name
