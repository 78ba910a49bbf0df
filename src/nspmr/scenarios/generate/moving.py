"""Worlds with moving obstacles: crossing boxes, a sliding door, a seeded mix.

Every moving box is slower than the robot (10 m/s): at most ``max_speed``
for :func:`dynamic_world` (the ``dynamic`` suite), at most ``MAX_MOVERS`` of
them.
"""

from __future__ import annotations

import math
import random

import shapely

from nspmr.core import checks
from nspmr.core.errors import InputError
from nspmr.core.limits import MAX_MOVERS
from nspmr.scenarios.generate.clutter import random_polygons
from nspmr.scenarios.generate.common import box, count, scenario, seed_of, wall, with_movers
from nspmr.scenarios.spec import Scenario
from nspmr.world.dynamic import MovingObstacle


def crossing() -> Scenario:
    """Three boxes cross the straight line from start to goal, back and forth or on a loop."""
    s = scenario("crossing", (0.0, 0.0), (20.0, 0.0), [], ((-2.0, -6.0), (22.0, 6.0)))
    return with_movers(s, [
        MovingObstacle(box(4.5, -3.5, 1.0, 1.0), velocity=(0.0, 2.5), period=4.0),
        MovingObstacle(box(9.5, 2.5, 1.0, 1.0), velocity=(0.0, -3.0), period=4.0),
        MovingObstacle(box(14.5, -1.5, 1.0, 1.0),
                       waypoints=((14.5, -1.5), (16.5, 1.5), (12.5, 1.5)), speed=2.0),
    ])


def corridor() -> Scenario:
    """A corridor the robot must pass, closed at first by a slowly sliding door.

    The door (1 m x 4.25 m, as wide as its alcove) moves back and forth across
    the corridor into an alcove above it, at 0.03 m/s: a gap opens under it
    after 90 s and closes again at 190 s.  Beyond it a box patrols along the corridor.  A
    robot that gives up when its search of the closed part is exhausted never
    gets through; one that waits and searches again does.
    """
    t = 0.2
    obstacles = [
        wall((0.0, -0.75 - t / 2), (20.0, -0.75 - t / 2), t),           # bottom wall
        wall((0.0, 0.75 + t / 2), (6.5, 0.75 + t / 2), t),              # top wall, left
        wall((7.5, 0.75 + t / 2), (20.0, 0.75 + t / 2), t),             # top wall, right
        wall((6.5 - t / 2, 0.75), (6.5 - t / 2, 5.0), t),               # alcove sides
        wall((7.5 + t / 2, 0.75), (7.5 + t / 2, 5.0), t),
        wall((6.5, 5.0 + t / 2), (7.5, 5.0 + t / 2), t),                # alcove top
    ]
    s = scenario("corridor", (4.6, 0.0), (19.0, 0.0), obstacles, ((4.0, -0.85), (20.0, 5.05)))
    return with_movers(s, [
        # the door reaches 2.7 m below the corridor's floor: a gap opens under it
        # only when it has risen that far
        MovingObstacle(box(6.5, -3.45, 1.0, 4.25), velocity=(0.0, 0.03), period=280.0),
        MovingObstacle(box(11.0, 0.2, 0.5, 0.5), velocity=(1.5, 0.0), period=8.0),
    ])


def paper1_dynamic() -> Scenario:
    """The paper's scenario 1 with two moving boxes between its obstacles."""
    from importlib import resources

    from nspmr.scenarios.spec import parse_scenario

    base = parse_scenario(resources.files("nspmr.scenarios").joinpath("paper-1.yaml")
                          .read_text("utf-8"), source="paper-1-dynamic")
    base = Scenario(**{**base.__dict__, "name": "paper-1-dynamic"})
    return with_movers(base, [
        MovingObstacle(box(10.0, 9.0, 1.0, 1.0), velocity=(0.0, 3.0), period=4.0),
        MovingObstacle(box(20.5, 16.0, 1.0, 1.0),
                       waypoints=((20.5, 16.0), (23.5, 16.0), (23.5, 20.0), (20.5, 20.0)),
                       speed=2.5),
    ])


def dynamic_world(seed: int, movers: int = 4, max_speed: float = 3.0) -> Scenario:
    """A seeded world of static clutter and ``movers`` moving boxes, all slower than the robot.

    Each box gets one of the three motions (bouncing drift, back and forth,
    a waypoint loop) at a speed below ``max_speed`` (the robot's is 10 m/s).
    """
    count(movers, "dynamic_world", "movers", hi=MAX_MOVERS)
    checks.number(max_speed, "dynamic_world", "max_speed", lo=0.3, hi=10.0, unit=" m/s",
                  error=InputError)
    rng = random.Random(seed_of(seed, "dynamic"))
    s = random_polygons(12, density=0.06, seed=seed)
    assert s.bounds is not None          # random_polygons is bounded by default
    (bx0, by0), (bx1, by1) = s.bounds
    out: list[MovingObstacle] = []
    tries = 0
    while len(out) < movers:
        tries += 1
        if tries > 1000 * movers:
            raise InputError(f"dynamic-s{seed}", "movers", f"found room for only {len(out)} of "
                             f"{movers} moving boxes")
        w, h = rng.uniform(0.4, 1.2), rng.uniform(0.4, 1.2)
        x, y = rng.uniform(bx0 + 0.5, bx1 - 0.5 - w), rng.uniform(by0 + 0.5, by1 - 0.5 - h)
        poly = box(x, y, w, h)
        shape = shapely.Polygon(poly)
        if shape.distance(shapely.Point(s.start)) < 1.5 or \
                shape.distance(shapely.Point(s.goal)) < 1.0:
            continue
        speed = rng.uniform(0.3, max_speed)
        a = rng.uniform(0, 2 * math.pi)
        v = (speed * math.cos(a), speed * math.sin(a))
        kind = rng.choice(["bounce", "period", "waypoints"])
        if kind == "bounce":
            out.append(MovingObstacle(poly, velocity=v, bounce=True, bounds=s.bounds))
        elif kind == "period":
            out.append(MovingObstacle(poly, velocity=v, period=rng.uniform(2.0, 8.0)))
        else:
            pts = [(x, y)] + [(rng.uniform(bx0 + 1, bx1 - 2), rng.uniform(by0 + 1, by1 - 2))
                              for _ in range(rng.randint(1, 3))]
            out.append(MovingObstacle(poly, waypoints=tuple(pts), speed=speed))
    scen = Scenario(**{**s.__dict__, "name": f"dynamic-s{seed}"})
    return with_movers(scen, out)

