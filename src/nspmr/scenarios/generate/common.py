"""What every generator shares: walls, argument checks, a spanning tree, the scenario.

Walls are thin rectangles that overlap at joints, so that no two of them meet
only at a corner (a zero-width gap that a point robot could never pass, since
touching counts as a collision).  Every count is checked against
``nspmr.core.limits.MAX_GENERATED``, every seed against ``MAX_SEED`` and every
size against the coordinate limit, so a generator's work is bounded whatever
it is asked; a bad argument raises :class:`~nspmr.core.errors.InputError` naming it.
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Sequence
from typing import Any

from nspmr.core import checks
from nspmr.core.errors import InputError
from nspmr.core.limits import MAX_COORDINATE, MAX_GENERATED, MAX_SEED
from nspmr.core.observation import Point
from nspmr.scenarios.spec import Robot, Scenario, validate_placement
from nspmr.world.dynamic import MovingObstacle

Cell = tuple[int, int]


def wall(a: Point, b: Point, thickness: float) -> tuple[Point, ...]:
    """An axis-aligned wall from a to b, grown by thickness/2 on every side."""
    h = thickness / 2.0
    x0, x1 = sorted((a[0], b[0]))
    y0, y1 = sorted((a[1], b[1]))
    return ((x0 - h, y0 - h), (x1 + h, y0 - h), (x1 + h, y1 + h), (x0 - h, y1 + h))


def box(x0: float, y0: float, w: float, h: float) -> tuple[Point, ...]:
    """An axis-aligned rectangle from its lower-left corner, width and height."""
    return ((x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h))


def count(v: Any, generator: str, key: str, lo: int = 1, hi: int = MAX_GENERATED) -> int:
    """A whole-number argument in [lo, hi], else InputError naming it."""
    return checks.integer(v, generator, key, lo=lo, hi=hi, error=InputError)


def seed_of(v: Any, generator: str) -> int:
    """A seed in [0, MAX_SEED], else InputError."""
    return checks.integer(v, generator, "seed", lo=0, hi=MAX_SEED, error=InputError)


def metres(v: Any, generator: str, key: str, lo: float = 0.0) -> float:
    """A size in metres: above ``lo`` (0 exclusive), at most a hundredth of the coordinate limit."""
    return checks.number(v, generator, key, lo=lo, lo_open=lo == 0.0, hi=MAX_COORDINATE / 100,
                         unit=" m", error=InputError)


def random_tree(rng: random.Random, n0: int, n1: int) -> Iterator[tuple[Cell, Cell]]:
    """The edges of a random spanning tree of an n0 x n1 grid of cells, in the order found.

    A randomised depth-first search (the recursive backtracker) from cell (0, 0);
    each edge is (a cell, the new neighbour it opens onto).  The neighbours are
    tried in a fixed order and one is drawn with ``rng.choice``, so a seed
    gives one tree.
    """
    seen = {(0, 0)}
    stack = [(0, 0)]
    while stack:
        a, b = stack[-1]
        nbrs = [(a + da, b + db) for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= a + da < n0 and 0 <= b + db < n1 and (a + da, b + db) not in seen]
        if not nbrs:
            stack.pop()
            continue
        n = rng.choice(nbrs)
        yield (a, b), n
        seen.add(n)
        stack.append(n)


def scenario(name: str, start: Point, goal: Point, obstacles: Sequence[Sequence[Point]],
             bounds: tuple[Point, Point] | None = None, step: float = 0.2,
             sensor_range: float = 1.0) -> Scenario:
    """A generated scenario: its bounds within the coordinate limit, start and goal placed."""
    if bounds is not None and not all(abs(v) <= MAX_COORDINATE for p in bounds for v in p):
        raise InputError(name, "bounds", f"the world spans {bounds}; coordinates are limited to "
                         f"+-{MAX_COORDINATE:g} m")
    s = Scenario(name=name, start=start, goal=goal, obstacles=tuple(tuple(p) for p in obstacles),
                 bounds=bounds, robot=Robot(step=step), sensor_range=sensor_range,
                 source=name)
    validate_placement(s)
    return s


def with_movers(s: Scenario, movers: Sequence[MovingObstacle]) -> Scenario:
    """``s`` with moving obstacles, its start checked against them."""
    out = Scenario(**{**s.__dict__, "dynamic_obstacles": tuple(movers)})
    validate_placement(out)
    return out
