"""The Python entry point: ``simulate(scenario, planner=...)``."""

from __future__ import annotations

import math
import os

from dataclasses import replace

from nspmr.world import maps
from nspmr.sim.noise import Noise
from nspmr.core.observation import Point
from .planners import Planner, PlannerConfig, make_planner
from nspmr.sim.result import Result
from nspmr.scenarios.spec import Robot, Scenario, ScenarioError, read_scenario, validate_placement
from nspmr.sim.simulator import Run, run
from nspmr.scenarios.catalogue import BUILTIN

#: NSPMR's depth-first search uses each (lattice point, direction) pair at most
#: once forward and once back, so 16 moves per lattice point bound it in a
#: bounded world; the same bound is the safety net for every planner.
MOVES_PER_LATTICE_POINT = 16
MAX_STEPS_CAP = 5_000_000


MAP_EXTENSIONS = (".map", ".png", ".pgm")


def load_scenario(name_or_path: str | os.PathLike, *, start: Point | None = None,
                  goal: Point | None = None, scen: str | None = None, row: int | None = None,
                  resolution: float | None = None) -> Scenario:
    """A built-in scenario by name (see ``nspmr list``), a scenario YAML file, or a map.

    Maps are MovingAI ``.map`` files (with ``start``/``goal`` as MovingAI cells
    (x, y from the top), or a ``scen`` file and a 0-based ``row``), ROS
    map_server YAML files and ``.png``/``.pgm`` images (with ``resolution`` in
    metres per pixel); for those, ``start`` and ``goal`` are in metres.  For an
    ordinary scenario, ``start`` and ``goal`` replace its own.
    """
    text = os.fspath(name_or_path)
    if text.lower().endswith(MAP_EXTENSIONS) or _is_ros_map(text):
        return load_map_scenario(text, start=start, goal=goal, scen=scen, row=row,
                                 resolution=resolution)
    if scen is not None or row is not None:
        raise ScenarioError(text, "--scen", "a .scen file goes with a MovingAI .map")
    if text in BUILTIN:
        s = BUILTIN[text].make()
    elif not os.path.exists(text) and os.sep not in text and not text.endswith((".yaml", ".yml")):
        raise ScenarioError(text, None, "no such file, and not a built-in scenario (built-ins: "
                            + ", ".join(BUILTIN) + ")")
    else:
        s = read_scenario(text)
    if start is not None or goal is not None:
        s = replace(s, start=start or s.start, goal=goal or s.goal)
        validate_placement(s)
    return s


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
                      resolution: float | None = None) -> Scenario:
    """A scenario on a map file; see :func:`load_scenario`.

    The robot's defaults follow the grid: its length is two cells, so NSPMR's
    lattice (pitch delta/2) runs through the cell centres, and its sensors
    reach three cells.
    """
    ext = os.path.splitext(path)[1].lower()
    spec: dict = {"file": path}
    if ext == ".map":
        grid = maps.load_movingai_map(path)
        if scen is not None:
            if start is not None or goal is not None:
                raise ScenarioError(path, "--start", "give either --scen/--row or --start/--goal")
            rows = maps.load_movingai_scen(scen, grid)
            if row is None:
                raise ScenarioError(scen, "--row", "which row of the .scen file? (0-based)")
            if not 0 <= row < len(rows):
                raise ScenarioError(scen, "--row", f"{row} is out of range: the file has "
                                    f"{len(rows)} rows (0 to {len(rows) - 1})")
            r = rows[row]
            start, goal = r.start, r.goal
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
            x, y = c
            if x != int(x) or y != int(y):
                raise ScenarioError(path, f"--{key}", f"MovingAI cells are whole numbers, got {c}")
            rows_, cols_ = grid.shape
            if not (0 <= x < cols_ and 0 <= y < rows_):
                raise ScenarioError(path, f"--{key}", f"cell ({x:g}, {y:g}) is outside the "
                                    f"{cols_}x{rows_} map")
            if grid.blocked[rows_ - 1 - int(y), int(x)]:
                raise ScenarioError(path, f"--{key}", f"cell ({x:g}, {y:g}) is blocked")
            cells[key] = maps.movingai_centre(grid, int(x), int(y))
        start, goal = cells["start"], cells["goal"]
    elif ext in (".png", ".pgm"):
        if resolution is None:
            raise ScenarioError(path, "--resolution", "an image map needs a resolution (m/pixel)")
        grid = maps.load_image_map(path, resolution)
        spec["resolution"] = resolution
        name = os.path.basename(path)
    else:
        grid = maps.load_ros_map(path)
        name = os.path.basename(path)
    if ext != ".map" and (start is None or goal is None):
        raise ScenarioError(path, "--start", "a map needs --start X,Y and --goal X,Y (metres)")
    res = grid.resolution
    s = Scenario(name=name, start=(float(start[0]), float(start[1])),
                 goal=(float(goal[0]), float(goal[1])), bounds=grid.bounds(),
                 robot=Robot(step=2.0 * res), sensor_range=3.0 * res, source=path, grid=grid,
                 map_spec=spec)
    try:
        validate_placement(s)
    except ScenarioError as e:
        raise ScenarioError(path, f"--{e.key}" if e.key in ("start", "goal") else e.key,
                            e.problem) from None
    return s


def default_max_steps(scenario: Scenario) -> int:
    """A safety bound on steps: 16 per lattice point of the (padded) extent, plus 10,000."""
    x0, y0, x1, y1 = scenario.extent()
    if scenario.bounds is None:
        pad = max(5.0, 0.2 * max(x1 - x0, y1 - y0))
        x0, y0, x1, y1 = x0 - pad, y0 - pad, x1 + pad, y1 + pad
    pitch = scenario.robot.step / 2.0
    points = (x1 - x0) * (y1 - y0) / (pitch * pitch)
    return int(min(MAX_STEPS_CAP, math.ceil(MOVES_PER_LATTICE_POINT * points) + 10_000))


def simulate(scenario: Scenario | str | os.PathLike, planner: str | Planner = "nspmr",
             sensor_range: float | None = None, step: float | None = None,
             max_steps: int | None = None, noise: Noise | None = None,
             goal_tolerance: float | None = None, **options) -> Result:
    """Run one planner on one scenario and return its :class:`Result`.

    ``scenario`` is a :class:`Scenario`, a built-in name or a YAML path.
    ``planner`` is a registered name (``nspmr.PLANNERS``), a configuration
    (``"nspmr:forget_after=5"`` or a :class:`PlannerConfig`, whose options win
    over keyword options) or a ready :class:`Planner` instance.  ``sensor_range``, ``step`` and ``noise``
    override the scenario's; further keyword arguments are the planner's own
    options.  ``goal_tolerance`` defaults to 1e-6 m, or 0.25 m with odometry
    noise.
    """
    scen = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    scen = scen.with_overrides(step=step, sensor_range=sensor_range)
    if isinstance(planner, (str, PlannerConfig)):
        rays = options.pop("rays", scen.sensor_rays)
        planner = make_planner(planner, step=scen.robot.step, sensor_range=scen.sensor_range,
                               rays=rays, **options)
    elif options:
        raise TypeError("planner options go to the planner's constructor when it is an instance")
    if max_steps is None:
        max_steps = default_max_steps(scen)
    elif not isinstance(max_steps, int) or isinstance(max_steps, bool) or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    setup = Run(world=scen.world(), start=scen.start, goal=scen.goal, step=scen.robot.step,
                speed=scen.robot.speed, max_steps=max_steps, scenario=scen.name,
                noise=scen.noise if noise is None else noise, goal_tolerance=goal_tolerance)
    return run(setup, planner)
