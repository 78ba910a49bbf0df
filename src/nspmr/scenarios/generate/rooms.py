"""Indoor worlds: the office of PointBug's Fig. 12 and seeded floors of rooms and doors.

:func:`indoor` draws the ``indoor`` suite: rooms on a grid, joined by a random
spanning tree of doors (so every room can be reached) plus some extra doors,
with furniture kept clear of the doorways.
"""

from __future__ import annotations

import random
from collections.abc import Sequence

import shapely

from nspmr.core.errors import InputError, ScenarioError
from nspmr.core.limits import MAX_GENERATED
from nspmr.core.observation import Point
from nspmr.scenarios.generate.common import (
    Cell,
    box,
    count,
    metres,
    random_tree,
    scenario,
    seed_of,
    wall,
)
from nspmr.scenarios.spec import Scenario

Door = tuple[Cell, Cell]


def office(wall_thickness: float = 0.2) -> Scenario:
    """A reconstruction of the "office like environment" of PointBug [18] (the paper's Fig. 12).

    The paper gives no coordinates for this world; this layout is ours, drawn
    to the description: a 60 m x 36 m floor, a 6 m corridor across the
    middle, four rooms on each side with 2 m doors onto the corridor, two
    pillars in the corridor.  The start is in the bottom-left room and the
    goal in the top-right one; the straight line between them runs into the
    start room's wall, and the top rooms along the way are dead ends whose
    doors face the goal direction, which traps a short-range sensor.
    """
    t = wall_thickness

    def wall_with_doors(y: float, doors: list[tuple[float, float]]) -> list:
        pieces, x = [], 0.0
        for a, b in doors:
            pieces.append(wall((x, y), (a, y), t))
            x = b
        pieces.append(wall((x, y), (60.0, y), t))
        return pieces

    obstacles: list[tuple[Point, ...]] = []
    obstacles += wall_with_doors(15.0, [(10.0, 12.0), (16.0, 18.0), (40.0, 42.0), (46.0, 48.0)])
    obstacles += wall_with_doors(21.0, [(3.0, 5.0), (25.0, 27.0), (33.0, 35.0), (48.0, 50.0)])
    for x in (15.0, 30.0, 45.0):
        obstacles.append(wall((x, 0.0), (x, 15.0), t))
        obstacles.append(wall((x, 21.0), (x, 36.0), t))
    obstacles.append(((21.5, 17.5), (22.5, 17.5), (22.5, 18.5), (21.5, 18.5)))   # pillars
    obstacles.append(((37.5, 17.5), (38.5, 17.5), (38.5, 18.5), (37.5, 18.5)))
    bounds = ((0.0, 0.0), (60.0, 36.0))
    return scenario("office", (3.0, 3.0), (57.0, 33.0), obstacles, bounds)


def indoor(seed: int = 1, rooms_x: int = 4, rooms_y: int = 3, room: float = 5.0,
           wall_thickness: float = 0.2, door: tuple[float, float] = (1.0, 1.6),
           extra_doors: float = 0.25, furniture: int = 1) -> Scenario:
    """A seeded indoor world of rooms and doors, in the manner of McGuire et al. 2019.

    Rooms form a ``rooms_x`` x ``rooms_y`` grid inside walls.  A random spanning
    tree of doors connects every room (so the goal is reachable unless a piece
    of furniture closes a door, which the reachability label then records),
    and each remaining wall between neighbouring rooms gets a door with
    probability ``extra_doors``.  Each room holds up to ``furniture`` random
    boxes kept clear of the doors.  Start and goal are at random free points
    of two different rooms.
    """
    count(rooms_x, "indoor", "rooms_x")
    count(rooms_y, "indoor", "rooms_y")
    if rooms_x * rooms_y < 2:
        raise InputError("indoor", "rooms_x", "needs at least two rooms (start and goal are in "
                         "different rooms)")
    count(rooms_x * rooms_y, "indoor", "rooms_x x rooms_y")
    count(furniture, "indoor", "furniture", lo=0, hi=MAX_GENERATED // (rooms_x * rooms_y))
    metres(room, "indoor", "room", lo=4.0)
    metres(wall_thickness, "indoor", "wall_thickness")
    rng = random.Random(seed_of(seed, "indoor"))
    cells = [(i, j) for i in range(rooms_x) for j in range(rooms_y)]
    doors = _doors(rng, rooms_x, rooms_y, cells, extra_doors)
    obstacles, door_spans = _walls(rng, doors, rooms_x, rooms_y, room, wall_thickness, door)
    obstacles += _furniture(rng, cells, room, furniture, door_spans)
    blocked = shapely.unary_union([shapely.Polygon(o) for o in obstacles]).buffer(0.3)
    name = f"indoor-s{seed}"
    a, b = rng.sample(cells, 2)
    return scenario(name, _free_point(rng, blocked, a, room, name),
                    _free_point(rng, blocked, b, room, name), obstacles,
                    ((0.0, 0.0), (rooms_x * room, rooms_y * room)))


def _pair(a: Cell, b: Cell) -> Door:
    """The two rooms a door joins, in sorted order (the key of a door)."""
    return (a, b) if a <= b else (b, a)


def _doors(rng: random.Random, rooms_x: int, rooms_y: int, cells: Sequence[Cell],
           extra_doors: float) -> set[Door]:
    """A random spanning tree of doors, then each other neighbouring pair with probability
    ``extra_doors``."""
    doors = {_pair(a, b) for a, b in random_tree(rng, rooms_x, rooms_y)}
    for i, j in cells:
        for n in ((i + 1, j), (i, j + 1)):
            if n[0] < rooms_x and n[1] < rooms_y and rng.random() < extra_doors:
                doors.add(_pair((i, j), n))
    return doors


def _walls(rng: random.Random, doors: set[Door], rooms_x: int, rooms_y: int, room: float,
           t: float, door: tuple[float, float]
           ) -> tuple[list[tuple[Point, ...]], list[tuple[Point, Point]]]:
    """The inner walls (vertical at x = k * room, then horizontal), each cut by its door.

    Returns the wall pieces and the door spans (the openings, for the furniture to keep clear).
    """
    obstacles: list[tuple[Point, ...]] = []
    spans: list[tuple[Point, Point]] = []

    def side(at: float, lo: float, hi: float, opened: bool, vertical: bool) -> None:
        def pt(u: float) -> Point:
            return (at, u) if vertical else (u, at)
        if not opened:
            obstacles.append(wall(pt(lo), pt(hi), t))
            return
        w = rng.uniform(*door)
        a = rng.uniform(lo + 0.6, hi - 0.6 - w)
        obstacles.extend([wall(pt(lo), pt(a), t), wall(pt(a + w), pt(hi), t)])
        spans.append((pt(a), pt(a + w)))

    for k in range(1, rooms_x):
        for j in range(rooms_y):
            side(k * room, j * room, (j + 1) * room, _pair((k - 1, j), (k, j)) in doors, True)
    for k in range(1, rooms_y):
        for i in range(rooms_x):
            side(k * room, i * room, (i + 1) * room, _pair((i, k - 1), (i, k)) in doors, False)
    return obstacles, spans


def _furniture(rng: random.Random, cells: Sequence[Cell], room: float, furniture: int,
               door_spans: Sequence[tuple[Point, Point]]) -> list[tuple[Point, ...]]:
    """Up to ``furniture`` random boxes per room; a box near a doorway is left out."""
    keep_clear = [shapely.LineString(s).buffer(1.0) for s in door_spans]
    out = []
    for i, j in cells:
        for _ in range(furniture):
            w, h = rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)
            x = rng.uniform(i * room + 0.5, (i + 1) * room - 0.5 - w)
            y = rng.uniform(j * room + 0.5, (j + 1) * room - 0.5 - h)
            piece = shapely.box(x, y, x + w, y + h)
            if not any(piece.intersects(c) for c in keep_clear):
                out.append(box(x, y, w, h))
    return out


def _free_point(rng: random.Random, blocked, cell: Cell, room: float, name: str) -> Point:
    """A random point of a room at least 0.3 m from every obstacle (200 tries)."""
    i, j = cell
    for _ in range(200):
        p = (rng.uniform(i * room + 0.5, (i + 1) * room - 0.5),
             rng.uniform(j * room + 0.5, (j + 1) * room - 0.5))
        if not blocked.covers(shapely.Point(p)):
            return p
    raise ScenarioError(name, "furniture", f"no free point in room {cell}: "
                        "its furniture leaves no room for the robot")
