"""The readers of a scenario file's keys: each checks one value and names its key.

:func:`nspmr.scenarios.spec.scenario_from_dict` reads a file's mapping with
these, and :meth:`~nspmr.scenarios.spec.Scenario.with_overrides` checks a
changed value with the same ones, so a value gets the same message whichever
way it arrives.  Every number is checked by :mod:`nspmr.core.checks` against
:mod:`nspmr.core.limits`; every problem is a :class:`ScenarioError` naming the
source and the key (``dynamic_obstacles[2].speed``).
"""

from __future__ import annotations

import math
import os
from typing import Any

from nspmr.core import checks
from nspmr.core.errors import ScenarioError
from nspmr.core.limits import (
    MAX_COORDINATE,
    MAX_MOVERS,
    MAX_SPEED,
    MAX_SPEED_RATIO,
    MAX_VERTICES,
    MIN_LENGTH,
    MIN_STEP_FRACTION,
)
from nspmr.core.observation import Point
from nspmr.world import maps
from nspmr.world.dynamic import MovingObstacle
from nspmr.world.grid import GridMap


def positive(v: Any, source: str, key: str) -> float:
    """A number above zero (a period in seconds)."""
    return checks.number(v, source, key, lo=0.0, lo_open=True)


def length(v: Any, source: str, key: str, hi: float) -> float:
    """A length in metres: a step, a range, a resolution (at least MIN_LENGTH)."""
    return checks.number(v, source, key, lo=MIN_LENGTH, hi=hi, unit=" m")


def check_step(step: float, extent, source: str, key: str) -> None:
    """A step of at least MIN_STEP_FRACTION of the world's size (the larger side of its extent)."""
    x0, y0, x1, y1 = extent
    size = max(x1 - x0, y1 - y0)
    if step < MIN_STEP_FRACTION * size:
        raise ScenarioError(source, key, f"{step:g} m is below {MIN_STEP_FRACTION:g} of the "
                            f"world's size {size:g} m (at least {MIN_STEP_FRACTION * size:g} m)")


def radius(v: Any, source: str, key: str) -> float:
    """A robot's radius in metres: zero (a point) or more, finite, at most MAX_COORDINATE."""
    return checks.number(v, source, key, lo=0.0, hi=MAX_COORDINATE, unit=" m")


def point(v: Any, source: str, key: str) -> Point:
    """A point [x, y] of two finite numbers within +-MAX_COORDINATE, else ScenarioError."""
    if not (isinstance(v, (list, tuple)) or getattr(v, "shape", None) == (2,)):
        raise ScenarioError(source, key, f"expected a point [x, y], got {checks.echo(v)}")
    return checks.point(v, source, key)


def bounds(v: Any, source: str) -> tuple[Point, Point]:
    """The ``bounds`` key: [[xmin, ymin], [xmax, ymax]] with xmin < xmax and ymin < ymax."""
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ScenarioError(source, "bounds", "must be [[xmin, ymin], [xmax, ymax]]")
    lo = point(v[0], source, "bounds[0]")
    hi = point(v[1], source, "bounds[1]")
    if not (lo[0] < hi[0] and lo[1] < hi[1]):
        raise ScenarioError(source, "bounds", "needs xmin < xmax and ymin < ymax")
    return lo, hi


def mapping(v: Any, source: str, key: str, allowed: tuple[str, ...]) -> dict:
    """A mapping whose keys are all among ``allowed``."""
    if not isinstance(v, dict):
        raise ScenarioError(source, key, "expected a mapping")
    for k in v:
        if k not in allowed:
            raise ScenarioError(source, f"{key}.{checks.echo(k)}",
                                "unknown key (allowed: " + ", ".join(allowed) + ")")
    return v


def grid_map(v: Any, source: str) -> tuple[GridMap, dict]:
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
        origin = point(spec.get("origin", [0, 0]), source, "map.origin")
        grid = maps.load_image_map(path, length(spec["resolution"], source, "map.resolution",
                                                 MAX_COORDINATE), origin)
    else:
        raise ScenarioError(source, "map", f"unknown map type {ext or '(none)'} "
                            "(.map, .yaml, .png or .pgm)")
    return grid, dict(spec)


MOVER_KEYS = ("polygon", "velocity", "bounce", "period", "waypoints", "speed")


def movers(v: Any, source: str, bounds, robot_speed: float) -> tuple[MovingObstacle, ...]:
    """The ``dynamic_obstacles`` list: each a polygon with one motion, slower than the limit."""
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
        m = mapping(m, source, key, MOVER_KEYS)
        if "polygon" not in m:
            raise ScenarioError(source, f"{key}.polygon", "missing required key")
        poly = polygon(m["polygon"], source, f"{key}.polygon")
        has_v, has_w = "velocity" in m, "waypoints" in m
        if not has_v and not has_w:
            raise ScenarioError(source, key, "no motion: give velocity (with bounce or period) "
                                "or waypoints with speed")
        if has_v and has_w:
            raise ScenarioError(source, key, "give either velocity or waypoints, not both")
        if has_v:
            vel = velocity(m["velocity"], source, f"{key}.velocity")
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
            period = positive(m["period"], source, f"{key}.period") if "period" in m else None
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
            pts = tuple(point(p, source, f"{key}.waypoints[{j}]") for j, p in enumerate(wps))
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


def mover_dict(m: MovingObstacle) -> dict:
    """A moving obstacle as its entry of ``dynamic_obstacles`` (what :func:`movers` reads)."""
    d: dict[str, Any] = {"polygon": [list(p) for p in m.polygon]}
    if m.waypoints is not None:
        d["waypoints"] = [list(p) for p in m.waypoints]
        d["speed"] = m.speed
        return d
    if m.velocity is not None:
        d["velocity"] = list(m.velocity)
    if m.bounce:
        d["bounce"] = True
    if m.period is not None:
        d["period"] = m.period
    return d


def velocity(v: Any, source: str, key: str) -> Point:
    """A velocity [vx, vy] in m/s, each within +-MAX_SPEED."""
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise ScenarioError(source, key, f"expected [vx, vy], got {checks.echo(v)}")
    return (checks.number(v[0], source, key, lo=-MAX_SPEED, hi=MAX_SPEED, unit=" m/s"),
            checks.number(v[1], source, key, lo=-MAX_SPEED, hi=MAX_SPEED, unit=" m/s"))


def obstacles(v: Any, source: str) -> tuple[tuple[Point, ...], ...]:
    """The ``obstacles`` list: simple polygons, at most MAX_VERTICES vertices in all."""
    if not isinstance(v, (list, tuple)):
        raise ScenarioError(source, "obstacles", "expected a list of polygons")
    total = sum(len(p) for p in v if isinstance(p, (list, tuple)))
    if total > MAX_VERTICES:
        raise ScenarioError(source, "obstacles", f"{total:,} vertices is above the limit of "
                            f"{MAX_VERTICES:,}")
    return tuple(polygon(poly, source, f"obstacles[{i}]") for i, poly in enumerate(v))


def polygon(poly: Any, source: str, key: str) -> tuple[Point, ...]:
    """A simple polygon of non-zero area (a closing vertex equal to the first is dropped)."""
    import shapely
    from shapely.validation import explain_validity

    if not isinstance(poly, (list, tuple)):
        raise ScenarioError(source, key, "expected a list of [x, y] vertices, got "
                            + checks.echo(poly))
    if len(poly) > MAX_VERTICES:
        raise ScenarioError(source, key, f"{len(poly):,} vertices is above the limit of "
                            f"{MAX_VERTICES:,}")
    pts = [point(p, source, f"{key}[{j}]") for j, p in enumerate(poly)]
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
