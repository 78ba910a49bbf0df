"""Random clutter: triangles and convex polygons, seeded.

:func:`random_polygons` keeps the obstacle density constant, so the world
grows with the count (the ``random`` suite, and the scaling benchmarks).
"""

from __future__ import annotations

import math
import random

import shapely

from nspmr.core import checks
from nspmr.core.errors import InputError
from nspmr.core.observation import Point
from nspmr.scenarios.generate.common import count, metres, scenario, seed_of
from nspmr.scenarios.spec import Scenario


def regular(cx: float, cy: float, radius: float, n: int, phase: float) -> tuple[Point, ...]:
    return tuple((cx + radius * math.cos(phase + 2 * math.pi * i / n),
                  cy + radius * math.sin(phase + 2 * math.pi * i / n)) for i in range(n))


def triangles(n: int = 12, size: float = 1.5, extent: float = 20.0, seed: int = 1) -> Scenario:
    """``n`` random triangles (seeded) scattered between start and goal."""
    count(n, "triangles", "n", lo=0)
    metres(size, "triangles", "size")
    metres(extent, "triangles", "extent", lo=3.0)
    rng = random.Random(seed_of(seed, "triangles"))
    start, goal = (0.0, 0.0), (extent, extent)
    obstacles: list[tuple[Point, ...]] = []
    tries = 0
    while len(obstacles) < n and tries < 100 * n:
        tries += 1
        cx, cy = rng.uniform(1.5, extent - 1.5), rng.uniform(1.5, extent - 1.5)
        r = rng.uniform(0.5, 1.0) * size
        pts = []
        for a in sorted(rng.uniform(0, 2 * math.pi) for _ in range(3)):
            pts.append((cx + r * math.cos(a), cy + r * math.sin(a)))
        poly = shapely.Polygon(pts)
        if poly.area < 0.1 * r * r:
            continue
        if poly.distance(shapely.Point(start)) < 0.5 or poly.distance(shapely.Point(goal)) < 0.5:
            continue
        obstacles.append(tuple(pts))
    bounds = ((-3.0, -3.0), (extent + 3.0, extent + 3.0))
    return scenario(f"triangles-{n}-s{seed}", start, goal, obstacles, bounds)


def random_polygons(n: int, density: float = 0.08, radius: float = 1.0, seed: int = 1,
                    bounded: bool = True) -> Scenario:
    """``n`` random convex polygons at constant density (area grows with n).

    The side of the square world is chosen so that obstacles cover about
    ``density`` of it; start and goal sit at opposite corners.
    """
    count(n, "random_polygons", "n")
    checks.number(density, "random_polygons", "density", lo=1e-3, hi=0.5, error=InputError)
    metres(radius, "random_polygons", "radius")
    rng = random.Random(seed_of(seed, "random_polygons"))
    mean_area = 0.6 * math.pi * radius * radius
    side = math.sqrt(n * mean_area / density)
    start, goal = (radius, radius), (side - radius, side - radius)
    obstacles: list[tuple[Point, ...]] = []
    tries = 0
    while len(obstacles) < n and tries < 50 * n:
        tries += 1
        cx, cy = rng.uniform(0, side), rng.uniform(0, side)
        if math.hypot(cx - start[0], cy - start[1]) < 2.5 * radius or \
                math.hypot(cx - goal[0], cy - goal[1]) < 2.5 * radius:
            continue
        obstacles.append(regular(cx, cy, rng.uniform(0.5, 1.0) * radius, rng.randint(3, 7),
                                  rng.uniform(0, 2 * math.pi)))
    bounds = ((-1.0, -1.0), (side + 1.0, side + 1.0)) if bounded else None
    return scenario(f"random-{n}-s{seed}", start, goal, obstacles, bounds)

