"""Checks for a :class:`Scenario` built in Python rather than read from a file.

A scenario file is checked key by key as it is read
(:func:`~nspmr.scenarios.spec.scenario_from_dict`), but a ``Scenario`` (or a
``Robot``) built by hand, or changed with :func:`dataclasses.replace`, has
not been: a NaN start used to run and end with ``invalid_action``, a speed of
0 divided by zero.  :func:`check_built` applies the same limits
(:mod:`nspmr.core.limits`) to every field that :func:`nspmr.simulate` and the
Gym environment use, and raises :class:`~nspmr.core.errors.InputError` naming
the field.  It is cheap (one pass over the vertices, in numpy), so it runs on
every call.
"""

from __future__ import annotations

import numpy as np

from nspmr.core import checks
from nspmr.core.errors import InputError
from nspmr.core.limits import (
    MAX_COORDINATE,
    MAX_RAYS,
    MAX_SENSOR_RANGE,
    MAX_SPEED,
    MAX_VERTICES,
    MIN_LENGTH,
    MIN_SPEED,
)
from nspmr.scenarios.spec import Robot, Scenario
from nspmr.sim.noise import Noise


def _point(p, source: str, key: str) -> None:
    try:
        ok = len(p) == 2
    except TypeError:
        ok = False
    if not ok or isinstance(p, (str, bytes)):
        raise InputError(source, key, f"expected a point (x, y), got {checks.echo(p)}")
    for i, c in enumerate(p):
        checks.number(c, source, f"{key}[{i}]", lo=-MAX_COORDINATE, hi=MAX_COORDINATE,
                      unit=" m", error=InputError)


def check_built(scen: Scenario, source: str) -> None:
    """Raise :class:`InputError` (naming ``source`` and the field) unless every field of
    ``scen`` that a run reads is of the right type and within its limit."""
    if not isinstance(scen, Scenario):
        raise InputError(source, "scenario", f"expected a Scenario, got {checks.echo(scen)}")
    if not isinstance(scen.name, str):
        raise InputError(source, "scenario.name", f"must be text, got {checks.echo(scen.name)}")
    _point(scen.start, source, "scenario.start")
    _point(scen.goal, source, "scenario.goal")
    if scen.bounds is not None:
        try:
            lo, hi = scen.bounds
        except (TypeError, ValueError):
            raise InputError(source, "scenario.bounds", "must be ((xmin, ymin), (xmax, ymax)), "
                             f"got {checks.echo(scen.bounds)}") from None
        _point(lo, source, "scenario.bounds[0]")
        _point(hi, source, "scenario.bounds[1]")
        if not (lo[0] < hi[0] and lo[1] < hi[1]):
            raise InputError(source, "scenario.bounds", "needs xmin < xmax and ymin < ymax")
    _check_obstacles(scen.obstacles, source)
    robot = scen.robot
    if not isinstance(robot, Robot):
        raise InputError(source, "scenario.robot", f"expected a Robot, got {checks.echo(robot)}")
    checks.number(robot.step, source, "scenario.robot.step", lo=MIN_LENGTH, hi=MAX_COORDINATE,
                  unit=" m", error=InputError)
    checks.number(robot.speed, source, "scenario.robot.speed", lo=MIN_SPEED, hi=MAX_SPEED,
                  unit=" m/s", error=InputError)
    checks.number(robot.radius, source, "scenario.robot.radius", lo=0.0, hi=MAX_COORDINATE,
                  unit=" m", error=InputError)
    checks.number(scen.sensor_range, source, "scenario.sensor_range", lo=MIN_LENGTH,
                  hi=MAX_SENSOR_RANGE, unit=" m", error=InputError)
    if scen.sensor_rays is not None:
        checks.integer(scen.sensor_rays, source, "scenario.sensor_rays", lo=1, hi=MAX_RAYS,
                       error=InputError)
    if not isinstance(scen.noise, Noise):
        raise InputError(source, "scenario.noise", f"expected an nspmr Noise, got "
                         f"{checks.echo(scen.noise)}")


def _check_obstacles(obstacles, source: str) -> None:
    """Every vertex finite and within the coordinate limit, at most MAX_VERTICES in all."""
    count = 0
    for i, poly in enumerate(obstacles):
        try:
            a = np.asarray(poly, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise InputError(source, f"scenario.obstacles[{i}]", "expected a polygon of (x, y) "
                             f"points, got {checks.echo(poly)}") from None
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3:
            raise InputError(source, f"scenario.obstacles[{i}]", "expected a polygon of at "
                             f"least three (x, y) points, got {checks.echo(poly)}")
        if not np.isfinite(a).all() or np.abs(a).max() > MAX_COORDINATE:
            raise InputError(source, f"scenario.obstacles[{i}]", "every vertex must be finite "
                             f"and within +-{MAX_COORDINATE:g} m")
        count += len(a)
        if count > MAX_VERTICES:
            raise InputError(source, "scenario.obstacles", f"more than {MAX_VERTICES:,} "
                             "vertices in all")
