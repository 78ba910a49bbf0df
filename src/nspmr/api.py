"""The Python entry point: ``simulate(scenario, planner=...)``."""

from __future__ import annotations

import dataclasses
import logging
import math
import numbers
import os
from dataclasses import replace

from nspmr.core import checks
from nspmr.core.errors import InputError, OptionError
from nspmr.core.limits import MAX_COORDINATE, MAX_STEPS, MAX_TIMEOUT
from nspmr.core.observation import Point
from nspmr.planners import PLANNERS, Planner, PlannerConfig, make_planner
from nspmr.scenarios.catalogue import BUILTIN
from nspmr.scenarios.spec import (
    Robot,
    Scenario,
    ScenarioError,
    check_point,
    read_scenario,
    validate_placement,
)
from nspmr.sim.noise import Noise
from nspmr.sim.result import Result
from nspmr.sim.simulator import Run, run
from nspmr.world import maps

#: NSPMR's depth-first search uses each (lattice point, direction) pair at most
#: once forward and once back, so 16 moves per lattice point bound it in a
#: bounded world; the same bound is the safety net for every planner.
MOVES_PER_LATTICE_POINT = 16
MAX_STEPS_CAP = 5_000_000


log = logging.getLogger(__name__)

MAP_EXTENSIONS = (".map", ".png", ".pgm")

#: the sensor range on a ROS map: a TurtleBot3's LDS-01 laser, 0.12 to 3.5 m (ROBOTIS,
#: TurtleBot3 e-Manual, Specifications; docs/maps.md)
ROS_SENSOR_RANGE = 3.5
#: the speed on a ROS map: a TurtleBot3 Burger's maximum translational velocity (same source)
ROS_SPEED = 0.22


def load_scenario(name_or_path: str | os.PathLike, *, start: Point | None = None,
                  goal: Point | None = None, scen: str | None = None, row: int | None = None,
                  resolution: float | None = None, unknown: str | None = None) -> Scenario:
    """A built-in scenario by name (see ``nspmr list``), a scenario YAML file, or a map.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A built-in name (``"paper-1"``), a scenario YAML file, or a map: a
        MovingAI ``.map`` file, a ROS map_server YAML file, or a ``.png`` /
        ``.pgm`` image.
    start, goal : (float, float), optional
        For a MovingAI map, cells (x, y from the top); for a ROS map or an
        image, metres.  For an ordinary scenario they replace its own.
    scen : str, optional
        A MovingAI ``.scen`` file: the start and goal of its row ``row``.
    row : int, optional
        The 0-based row of ``scen``.
    resolution : float, optional
        Metres per pixel of a ``.png`` / ``.pgm`` image.
    unknown : {"free", "blocked"}, optional
        What a ROS map's unknown cells are (default ``"free"``;
        :mod:`nspmr.world.ros_map`).

    Returns
    -------
    Scenario
        The scenario, checked: the start and goal are free and inside the world.

    Raises
    ------
    InputError
        A bad argument, naming it; :class:`~nspmr.ScenarioError` (a kind of
        it) for a file that cannot be read or does not describe a world.
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise InputError("load_scenario", "name_or_path", "expected a scenario name or a path, "
                         f"got {type(name_or_path).__name__} {name_or_path!r:.60}")
    try:
        text = os.fspath(name_or_path)
    except TypeError as e:
        raise InputError("load_scenario", "name_or_path", str(e)) from None
    if not isinstance(text, str):
        raise InputError("load_scenario", "name_or_path", "expected a text path, got bytes")
    start = _point_arg(start, "load_scenario", "start")
    goal = _point_arg(goal, "load_scenario", "goal")
    if scen is not None and not isinstance(scen, (str, os.PathLike)):
        raise InputError("load_scenario", "scen", f"expected the path of a .scen file, got "
                         f"{type(scen).__name__} {scen!r:.60}")
    if scen is not None:
        scen = os.fspath(scen)
    if row is not None and (not isinstance(row, numbers.Integral) or isinstance(row, bool)
                            or row < 0):
        raise InputError("load_scenario", "row", f"expected a whole number >= 0, got {row!r:.60}")
    if row is not None:
        row = int(row)
    if resolution is not None:
        resolution = _positive_arg(resolution, "load_scenario", "resolution")
    if text.lower().endswith(MAP_EXTENSIONS) or _is_ros_map(text):
        return load_map_scenario(text, start=start, goal=goal, scen=scen, row=row,
                                 resolution=resolution, unknown=unknown)
    if unknown is not None:
        raise ScenarioError(text, "--unknown", "unknown cells are a ROS map's (a map_server "
                            ".yaml)")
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


def _positive_arg(v, source: str, key: str) -> float:
    """A positive finite real number (not a bool), as a float, or InputError naming ``key``."""
    return checks.number(v, source, key, lo=0.0, lo_open=True, error=InputError)


def _nonnegative_arg(v, source: str, key: str) -> float:
    """Zero or a positive finite number of at most MAX_COORDINATE metres, as a float, or
    InputError naming ``key``."""
    return checks.number(v, source, key, lo=0.0, hi=MAX_COORDINATE, error=InputError)


def _point_arg(v, source: str, key: str) -> Point | None:
    """None, or a point of two finite real numbers as floats; else InputError naming ``key``."""
    if v is None:
        return None
    if isinstance(v, str):
        raise InputError(source, key, f"expected a point (x, y) of two numbers, got {v!r:.60}")
    return checks.point(v, source, key, error=InputError)


def load_map_scenario(path: str, *, start: Point | None = None, goal: Point | None = None,
                      scen: str | None = None, row: int | None = None,
                      resolution: float | None = None, unknown: str | None = None) -> Scenario:
    """A scenario on a map file; see :func:`load_scenario`.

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
        start, goal = cells["start"], cells["goal"]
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
    if ext != ".map" and (start is None or goal is None):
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


def default_max_steps(scenario: Scenario) -> int:
    """A safety bound on a run's steps: 16 per lattice point of the (padded) extent, plus 10,000.

    Parameters
    ----------
    scenario : Scenario
        The world; an unbounded one is padded by a fifth of its size (at least 5 m).

    Returns
    -------
    int
        The bound :func:`simulate` uses when ``max_steps`` is not given (status
        ``step_limit`` past it), capped at ``MAX_STEPS_CAP``.
    """
    x0, y0, x1, y1 = scenario.extent()
    if scenario.bounds is None:
        pad = max(5.0, 0.2 * max(x1 - x0, y1 - y0))
        x0, y0, x1, y1 = x0 - pad, y0 - pad, x1 + pad, y1 + pad
    pitch = scenario.robot.step / 2.0
    points = (x1 - x0) * (y1 - y0) / (pitch * pitch)
    return int(min(MAX_STEPS_CAP, math.ceil(MOVES_PER_LATTICE_POINT * points) + 10_000))


def simulate(scenario: Scenario | str | os.PathLike,
             planner: str | PlannerConfig | Planner = "nspmr",
             sensor_range: float | None = None, step: float | None = None,
             max_steps: int | None = None, noise: Noise | None = None,
             goal_tolerance: float | None = None, timeout: float | None = None,
             radius: float | None = None,
             **options) -> Result:
    """Run one planner on one scenario and return its :class:`Result`.

    Parameters
    ----------
    scenario : Scenario, str or os.PathLike
        A scenario, a built-in name or a YAML path (as :func:`load_scenario` reads it).
    planner : str, PlannerConfig or Planner
        A registered name (``nspmr.PLANNERS``), a configuration
        (``"nspmr:forget_after=5"`` or a :class:`PlannerConfig`, whose options
        win over keyword options), or a ready :class:`Planner` instance.  An
        instance follows the scenario: its ``step``, ``sensor_range`` and
        ``rays`` fields still at their class defaults are set to the
        scenario's (on the instance itself, as if it had been built with them).
    sensor_range, step : float, optional
        Override the scenario's sensor range d and robot length delta (m).
    max_steps : int, optional
        A bound on the steps (status ``step_limit``); default
        :func:`default_max_steps`.
    noise : Noise, optional
        Sensor and odometry noise, instead of the scenario's.
    goal_tolerance : float, optional
        How close counts as at the goal (m): 1e-6, or 0.25 with odometry noise.
    timeout : float, optional
        A bound on the run's wall-clock seconds (status ``timeout``).
    radius : float, optional
        A round body of that radius (m; default the scenario's, 0 for a point):
        the run happens in the configuration space, among obstacles grown by it.
    **options
        The planner's own options (``nspmr list`` shows them).

    Returns
    -------
    Result
        How the run ended, its measures and trajectory, and what the planner
        actually used (``Result.step``, ``Result.sensor``).

    Raises
    ------
    InputError
        A bad argument, naming it, or a planner instance whose ``step``,
        ``sensor_range`` or ``rays`` was set to something else than the
        scenario's.
    OptionError
        An unknown planner option or a value outside its declared range.

    Notes
    -----
    The world is built once per geometry and reused by later runs
    (:mod:`nspmr.world.cache`).  The path metrics of a run (clearance,
    smoothness) are measured apart, by
    :func:`nspmr.evaluation.metrics.path_metrics`.
    """
    if isinstance(scenario, Scenario):
        from nspmr.scenarios.validate import check_built

        check_built(scenario, "simulate")      # a Scenario built by hand: NaN, speed 0, ...
        scen = scenario
    elif isinstance(scenario, (str, os.PathLike)):
        scen = load_scenario(scenario)
    else:
        raise InputError("simulate", "scenario", "expected a Scenario, a built-in name or a "
                         f"path, got {type(scenario).__name__} {scenario!r:.60}")
    if step is not None:
        step = _positive_arg(step, "simulate", "step")
    if sensor_range is not None:
        sensor_range = _positive_arg(sensor_range, "simulate", "sensor_range")
    if max_steps is not None:
        max_steps = checks.integer(max_steps, "simulate", "max_steps", lo=1, hi=MAX_STEPS,
                                   error=InputError)
    if noise is not None and not isinstance(noise, Noise):
        raise InputError("simulate", "noise", "expected an nspmr Noise (e.g. "
                         "nspmr.sim.noise.parse_noise('range_sigma=0.05')), got "
                         f"{type(noise).__name__} {noise!r:.60}")
    if goal_tolerance is not None:
        goal_tolerance = _positive_arg(goal_tolerance, "simulate", "goal_tolerance")
    if timeout is not None:
        timeout = checks.number(timeout, "simulate", "timeout", lo=0.0, lo_open=True,
                                hi=MAX_TIMEOUT, unit=" s", error=InputError)
    if radius is not None:
        radius = _nonnegative_arg(radius, "simulate", "radius")
    scen = scen.with_overrides(step=step, sensor_range=sensor_range, radius=radius)
    if isinstance(planner, PlannerConfig) or (isinstance(planner, str) and ":" in planner):
        config = planner if isinstance(planner, PlannerConfig) else PlannerConfig.parse(planner)
        planner = _make(config.name, scen, {**options, **dict(config.options)})
    elif isinstance(planner, str):
        planner = _make(planner, scen, options)
    elif isinstance(planner, Planner):
        if options:
            raise InputError("simulate", ", ".join(sorted(options)), "planner options go to "
                             "the planner's constructor when the planner is an instance")
        _follow_scenario(planner, scen)
    else:
        raise InputError("simulate", "planner", "expected a planner name (" + ", ".join(PLANNERS)
                         + f"), a PlannerConfig or a Planner instance, got "
                         f"{type(planner).__name__} {planner!r:.60}")
    if max_steps is None:
        max_steps = default_max_steps(scen)
    setup = Run(world=scen.world(), start=scen.start, goal=scen.goal, step=scen.robot.step,
                speed=scen.robot.speed, max_steps=int(max_steps), scenario=scen.name,
                noise=scen.noise if noise is None else noise, goal_tolerance=goal_tolerance,
                timeout=timeout)
    log.debug("simulate %s on %s: step %g m, sensor %g m, max_steps %d", planner.name,
              scen.name, scen.robot.step, scen.sensor_range, setup.max_steps)
    result = run(setup, planner)
    log.info("%s on %s: %s after %d steps, %.3f m, planning %.3f s", result.planner,
             result.scenario, result.status.value, result.steps, result.path_length,
             result.planning_time_s)
    return result


def _make(name: str, scen: Scenario, options: dict) -> Planner:
    """A registered planner configured from the scenario; bad names and options raise."""
    cls = PLANNERS.get(name)
    if cls is None:
        raise InputError("simulate", "planner", f"unknown planner {name!r} (known: "
                         + ", ".join(PLANNERS) + ")")
    known = [f.name for f in dataclasses.fields(cls) if f.init]
    for key in options:
        if key not in known or key in ("step", "sensor_range"):
            hint = (" (use simulate's own step=/sensor_range= arguments)"
                    if key in ("step", "sensor_range") else "")
            raise OptionError("simulate", key, f"{name} has no such option{hint} (its options: "
                              + ", ".join(k for k in known if k not in ("step", "sensor_range"))
                              + ")")
    options = dict(options)
    rays = options.pop("rays", scen.sensor_rays)
    try:
        return make_planner(name, step=scen.robot.step, sensor_range=scen.sensor_range,
                            rays=rays, **options)
    except (TypeError, ValueError) as e:
        if isinstance(e, InputError):
            raise
        raise OptionError("simulate", name, str(e)) from None


#: the planner fields a scenario decides, and where the scenario keeps each
_SCENARIO_FIELDS = (("step", "robot.step"), ("sensor_range", "sensor range"),
                    ("rays", "sensor.rays"))


def _follow_scenario(planner: Planner, scen: Scenario) -> None:
    """Set the instance's step, sensor range and rays from the scenario where they are at
    their defaults; raise InputError where the user set them to something else."""
    wanted = {"step": scen.robot.step, "sensor_range": scen.sensor_range,
              "rays": scen.sensor_rays}
    defaults = {f.name: f.default for f in dataclasses.fields(planner) if f.init}
    changes = {}
    for key, where in _SCENARIO_FIELDS:
        want = wanted[key]
        if key not in defaults or want is None:
            continue
        have = getattr(planner, key, None)
        if have == want:
            continue
        if have == defaults[key]:
            changes[key] = want
            continue
        raise InputError("simulate", f"planner.{key}", (
            f"the {type(planner).__name__} instance has {key}={have!r} but the scenario's "
            f"{where} is {want!r}: build the planner with {key}={want!r} (or leave it at its "
            f"default), or give simulate() the scenario's value"
            + (f" ({key}={have!r})" if key != "rays" else " (sensor.rays in the scenario)")))
    if not changes:
        return
    try:
        configured = dataclasses.replace(planner, **changes)
    except (TypeError, ValueError) as e:
        raise InputError("simulate", "planner", f"cannot set {', '.join(changes)} of the "
                         f"{type(planner).__name__} instance from the scenario: {e}") from None
    if hasattr(planner, "__dict__"):
        planner.__dict__.update(configured.__dict__)
    else:
        for f in dataclasses.fields(planner):
            setattr(planner, f.name, getattr(configured, f.name))
