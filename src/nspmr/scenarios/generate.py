"""Seeded generators of trap worlds and random clutter.

Every generator returns a :class:`~nspmr.scenarios.spec.Scenario` whose start and
goal lie in free space.  Walls are thin rectangles that overlap at joints, so
that no two of them meet only at a corner (a zero-width gap that a point
robot could never pass, since touching counts as a collision).

Every count a generator takes (obstacles, cups, turns, maze cells, rooms,
moving boxes) is a whole number of at most ``nspmr.core.limits.MAX_GENERATED``
(``MAX_MOVERS`` for moving boxes), every seed one in [0, 2^64 - 1], and the
world's bounds stay within the coordinate limit: a generator's work is bounded
whatever it is asked, and a bad argument raises :class:`InputError` naming it.
"""

from __future__ import annotations

import math
import random

import shapely

from nspmr.core import checks
from nspmr.core.errors import InputError, ScenarioError
from nspmr.core.limits import MAX_COORDINATE, MAX_GENERATED, MAX_MOVERS, MAX_SEED
from nspmr.core.observation import Point
from nspmr.scenarios.spec import Robot, Scenario, validate_placement
from nspmr.world.dynamic import MovingObstacle


def wall(a: Point, b: Point, thickness: float) -> tuple[Point, ...]:
    """An axis-aligned wall from a to b, grown by thickness/2 on every side."""
    h = thickness / 2.0
    x0, x1 = sorted((a[0], b[0]))
    y0, y1 = sorted((a[1], b[1]))
    return ((x0 - h, y0 - h), (x1 + h, y0 - h), (x1 + h, y1 + h), (x0 - h, y1 + h))


def _count(v, generator: str, key: str, lo: int = 1, hi: int = MAX_GENERATED) -> int:
    return checks.integer(v, generator, key, lo=lo, hi=hi, error=InputError)


def _seed(v, generator: str) -> int:
    return checks.integer(v, generator, "seed", lo=0, hi=MAX_SEED, error=InputError)


def _size(v, generator: str, key: str, lo: float = 0.0) -> float:
    return checks.number(v, generator, key, lo=lo, lo_open=lo == 0.0, hi=MAX_COORDINATE / 100,
                         unit=" m", error=InputError)


def _scenario(name: str, start: Point, goal: Point, obstacles, bounds=None,
              step: float = 0.2, sensor_range: float = 1.0) -> Scenario:
    if bounds is not None and not all(abs(v) <= MAX_COORDINATE for p in bounds for v in p):
        raise InputError(name, "bounds", f"the world spans {bounds}; coordinates are limited to "
                         f"+-{MAX_COORDINATE:g} m")
    s = Scenario(name=name, start=start, goal=goal, obstacles=tuple(tuple(p) for p in obstacles),
                 bounds=bounds, robot=Robot(step=step), sensor_range=sensor_range,
                 source=name)
    validate_placement(s)
    return s


def u_cup(width: float = 5.0, depth: float = 8.0, wall_thickness: float = 0.5,
          gap: float = 4.0, beyond: float = 4.5, margin: float = 6.0) -> Scenario:
    """A U-shaped cup that opens towards the start; the goal is behind its bottom.

    The start is at the origin, the cup's inner floor spans x in
    [gap, gap + width] and y in [-depth/2, depth/2], and the goal is
    ``beyond`` metres past the cup's back wall on the start-goal line.
    """
    for key, v in (("width", width), ("depth", depth), ("wall_thickness", wall_thickness),
                   ("gap", gap), ("beyond", beyond), ("margin", margin)):
        _size(v, "u_cup", key)
    t = wall_thickness
    x0, x1 = gap, gap + width
    y0, y1 = -depth / 2.0, depth / 2.0
    obstacles = [
        wall((x0, y1 + t / 2), (x1 + t / 2, y1 + t / 2), t),   # top arm
        wall((x0, y0 - t / 2), (x1 + t / 2, y0 - t / 2), t),   # bottom arm
        wall((x1 + t / 2, y0 - t / 2), (x1 + t / 2, y1 + t / 2), t),  # back wall
    ]
    goal = (x1 + t + beyond, 0.0)
    bounds = ((-margin, y0 - t - margin), (goal[0] + margin, y1 + t + margin))
    return _scenario("u-cup", (0.0, 0.0), goal, obstacles, bounds)


def cup_row(n: int = 3, width: float = 3.0, depth: float = 5.0, pitch: float = 7.0,
            wall_thickness: float = 0.4, margin: float = 5.0) -> Scenario:
    """``n`` cups in a row along the start-goal line, each opening towards the start."""
    _count(n, "cup_row", "n")
    for key, v in (("width", width), ("depth", depth), ("pitch", pitch),
                   ("wall_thickness", wall_thickness), ("margin", margin)):
        _size(v, "cup_row", key)
    t = wall_thickness
    obstacles = []
    for i in range(n):
        x0 = 3.0 + i * pitch
        x1 = x0 + width
        y0, y1 = -depth / 2.0, depth / 2.0
        obstacles += [wall((x0, y1), (x1, y1), t), wall((x0, y0), (x1, y0), t),
                      wall((x1, y0), (x1, y1), t)]
    goal = (3.0 + n * pitch, 0.0)
    bounds = ((-margin, -depth / 2 - margin), (goal[0] + margin, depth / 2 + margin))
    return _scenario(f"cup-row-{n}", (0.0, 0.0), goal, obstacles, bounds)


def spiral(turns: int = 2, corridor: float = 1.6, wall_thickness: float = 0.3,
           margin: float = 3.0) -> Scenario:
    """A square spiral of walls; the goal sits at its centre, the start outside."""
    _count(turns, "spiral", "turns", hi=MAX_GENERATED // 4)
    for key, v in (("corridor", corridor), ("wall_thickness", wall_thickness),
                   ("margin", margin)):
        _size(v, "spiral", key)
    g = corridor + wall_thickness
    # inward polyline: E, N, W, S, ... with lengths shrinking by g every two legs
    n_legs = 4 * turns + 1
    length = g * (2 * turns + 1)
    pts = [(-length / 2, -length / 2)]
    heading = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    leg = length
    for i in range(n_legs):
        dx, dy = heading[i % 4]
        x, y = pts[-1]
        pts.append((x + dx * leg, y + dy * leg))
        if i % 2 == 0 and i > 0:
            leg -= g
    obstacles = [wall(pts[i], pts[i + 1], wall_thickness) for i in range(len(pts) - 1)]
    # the free cell at the innermost end of the spiral corridor
    end = pts[-1]
    prev = pts[-2]
    ux = (end[0] - prev[0]) / max(abs(end[0] - prev[0]) + abs(end[1] - prev[1]), 1e-12)
    uy = (end[1] - prev[1]) / max(abs(end[0] - prev[0]) + abs(end[1] - prev[1]), 1e-12)
    # step back along the last leg and sideways into the corridor it bounds
    goal = (end[0] - ux * g / 2 - uy * g / 2, end[1] - uy * g / 2 + ux * g / 2)
    half = length / 2 + wall_thickness
    start = (-half - margin / 2, -half - margin / 2)
    bounds = ((-half - margin, -half - margin), (half + margin, half + margin))
    return _scenario(f"spiral-{turns}", start, goal, obstacles, bounds)


def maze(rows: int = 6, cols: int = 6, cell: float = 2.0, wall_thickness: float = 0.2,
         seed: int = 1) -> Scenario:
    """A perfect maze (recursive backtracker, seeded) inside bounds that act as its outer wall.

    The start is the centre of the bottom-left cell and the goal the centre of
    the top-right one.
    """
    _count(rows, "maze", "rows")
    _count(cols, "maze", "cols")
    _count(rows * cols, "maze", "rows x cols")
    _size(cell, "maze", "cell")
    _size(wall_thickness, "maze", "wall_thickness")
    rng = random.Random(_seed(seed, "maze"))
    # walls between cells: east[(r, c)] is the wall east of (r, c); north likewise
    east = {(r, c): True for r in range(rows) for c in range(cols - 1)}
    north = {(r, c): True for r in range(rows - 1) for c in range(cols)}
    seen = {(0, 0)}
    stack = [(0, 0)]
    while stack:
        r, c = stack[-1]
        nbrs = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= r + dr < rows and 0 <= c + dc < cols and (r + dr, c + dc) not in seen]
        if not nbrs:
            stack.pop()
            continue
        nr, nc = rng.choice(nbrs)
        if nr != r:
            north[(min(r, nr), c)] = False
        else:
            east[(r, min(c, nc))] = False
        seen.add((nr, nc))
        stack.append((nr, nc))
    t = wall_thickness
    obstacles = []
    for (r, c), up in east.items():
        if up:
            x = (c + 1) * cell
            obstacles.append(wall((x, r * cell), (x, (r + 1) * cell), t))
    for (r, c), up in north.items():
        if up:
            y = (r + 1) * cell
            obstacles.append(wall((c * cell, y), ((c + 1) * cell, y), t))
    bounds = ((0.0, 0.0), (cols * cell, rows * cell))
    start = (cell / 2, cell / 2)
    goal = ((cols - 0.5) * cell, (rows - 0.5) * cell)
    return _scenario(f"maze-{rows}x{cols}-s{seed}", start, goal, obstacles, bounds)


def walled_goal(size: float = 4.0, wall_thickness: float = 0.4, margin: float = 5.0) -> Scenario:
    """The goal is inside a closed square of walls: unreachable."""
    h = size / 2
    c = (10.0, 0.0)
    corners = [(c[0] - h, c[1] - h), (c[0] + h, c[1] - h), (c[0] + h, c[1] + h),
               (c[0] - h, c[1] + h)]
    obstacles = [wall(corners[i], corners[(i + 1) % 4], wall_thickness) for i in range(4)]
    bounds = ((-margin, -h - margin), (c[0] + h + margin, h + margin))
    return _scenario("walled-goal", (0.0, 0.0), c, obstacles, bounds)


def _regular(cx: float, cy: float, radius: float, n: int, phase: float) -> tuple[Point, ...]:
    return tuple((cx + radius * math.cos(phase + 2 * math.pi * i / n),
                  cy + radius * math.sin(phase + 2 * math.pi * i / n)) for i in range(n))


def triangles(n: int = 12, size: float = 1.5, extent: float = 20.0, seed: int = 1) -> Scenario:
    """``n`` random triangles (seeded) scattered between start and goal."""
    _count(n, "triangles", "n", lo=0)
    _size(size, "triangles", "size")
    _size(extent, "triangles", "extent", lo=3.0)
    rng = random.Random(_seed(seed, "triangles"))
    start, goal = (0.0, 0.0), (extent, extent)
    obstacles = []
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
    return _scenario(f"triangles-{n}-s{seed}", start, goal, obstacles, bounds)


def random_polygons(n: int, density: float = 0.08, radius: float = 1.0, seed: int = 1,
                    bounded: bool = True) -> Scenario:
    """``n`` random convex polygons at constant density (area grows with n).

    The side of the square world is chosen so that obstacles cover about
    ``density`` of it; start and goal sit at opposite corners.
    """
    _count(n, "random_polygons", "n")
    checks.number(density, "random_polygons", "density", lo=1e-3, hi=0.5, error=InputError)
    _size(radius, "random_polygons", "radius")
    rng = random.Random(_seed(seed, "random_polygons"))
    mean_area = 0.6 * math.pi * radius * radius
    side = math.sqrt(n * mean_area / density)
    start, goal = (radius, radius), (side - radius, side - radius)
    obstacles = []
    tries = 0
    while len(obstacles) < n and tries < 50 * n:
        tries += 1
        cx, cy = rng.uniform(0, side), rng.uniform(0, side)
        if math.hypot(cx - start[0], cy - start[1]) < 2.5 * radius or \
                math.hypot(cx - goal[0], cy - goal[1]) < 2.5 * radius:
            continue
        obstacles.append(_regular(cx, cy, rng.uniform(0.5, 1.0) * radius, rng.randint(3, 7),
                                  rng.uniform(0, 2 * math.pi)))
    bounds = ((-1.0, -1.0), (side + 1.0, side + 1.0)) if bounded else None
    return _scenario(f"random-{n}-s{seed}", start, goal, obstacles, bounds)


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

    obstacles = []
    obstacles += wall_with_doors(15.0, [(10.0, 12.0), (16.0, 18.0), (40.0, 42.0), (46.0, 48.0)])
    obstacles += wall_with_doors(21.0, [(3.0, 5.0), (25.0, 27.0), (33.0, 35.0), (48.0, 50.0)])
    for x in (15.0, 30.0, 45.0):
        obstacles.append(wall((x, 0.0), (x, 15.0), t))
        obstacles.append(wall((x, 21.0), (x, 36.0), t))
    obstacles.append(((21.5, 17.5), (22.5, 17.5), (22.5, 18.5), (21.5, 18.5)))   # pillars
    obstacles.append(((37.5, 17.5), (38.5, 17.5), (38.5, 18.5), (37.5, 18.5)))
    bounds = ((0.0, 0.0), (60.0, 36.0))
    return _scenario("office", (3.0, 3.0), (57.0, 33.0), obstacles, bounds)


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
    _count(rooms_x, "indoor", "rooms_x")
    _count(rooms_y, "indoor", "rooms_y")
    if rooms_x * rooms_y < 2:
        raise InputError("indoor", "rooms_x", "needs at least two rooms (start and goal are in "
                         "different rooms)")
    _count(rooms_x * rooms_y, "indoor", "rooms_x x rooms_y")
    _count(furniture, "indoor", "furniture", lo=0, hi=MAX_GENERATED // (rooms_x * rooms_y))
    _size(room, "indoor", "room", lo=4.0)
    _size(wall_thickness, "indoor", "wall_thickness")
    rng = random.Random(_seed(seed, "indoor"))
    t = wall_thickness
    W, H = rooms_x * room, rooms_y * room
    cells = [(i, j) for i in range(rooms_x) for j in range(rooms_y)]
    # random spanning tree over the rooms (randomised depth-first search)
    doors: set[tuple[tuple[int, int], tuple[int, int]]] = set()
    seen = {cells[0]}
    stack = [cells[0]]
    while stack:
        i, j = stack[-1]
        nbrs = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= i + di < rooms_x and 0 <= j + dj < rooms_y and (i + di, j + dj) not in seen]
        if not nbrs:
            stack.pop()
            continue
        n = rng.choice(nbrs)
        doors.add(tuple(sorted(((i, j), n))))
        seen.add(n)
        stack.append(n)
    for i, j in cells:
        for n in ((i + 1, j), (i, j + 1)):
            if n[0] < rooms_x and n[1] < rooms_y and rng.random() < extra_doors:
                doors.add(tuple(sorted(((i, j), n))))
    obstacles = []
    door_spans: list[tuple[Point, Point]] = []
    # vertical walls at x = k * room, horizontal at y = k * room, cut by doors
    for k in range(1, rooms_x):
        x = k * room
        for j in range(rooms_y):
            y0, y1 = j * room, (j + 1) * room
            if tuple(sorted(((k - 1, j), (k, j)))) in doors:
                w = rng.uniform(*door)
                a = rng.uniform(y0 + 0.6, y1 - 0.6 - w)
                obstacles += [wall((x, y0), (x, a), t), wall((x, a + w), (x, y1), t)]
                door_spans.append(((x, a), (x, a + w)))
            else:
                obstacles.append(wall((x, y0), (x, y1), t))
    for k in range(1, rooms_y):
        y = k * room
        for i in range(rooms_x):
            x0, x1 = i * room, (i + 1) * room
            if tuple(sorted(((i, k - 1), (i, k)))) in doors:
                w = rng.uniform(*door)
                a = rng.uniform(x0 + 0.6, x1 - 0.6 - w)
                obstacles += [wall((x0, y), (a, y), t), wall((a + w, y), (x1, y), t)]
                door_spans.append(((a, y), (a + w, y)))
            else:
                obstacles.append(wall((x0, y), (x1, y), t))
    keep_clear = [shapely.LineString(s).buffer(1.0) for s in door_spans]
    for i, j in cells:
        for _ in range(furniture):
            w, h = rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)
            x = rng.uniform(i * room + 0.5, (i + 1) * room - 0.5 - w)
            y = rng.uniform(j * room + 0.5, (j + 1) * room - 0.5 - h)
            box = shapely.box(x, y, x + w, y + h)
            if not any(box.intersects(c) for c in keep_clear):
                obstacles.append(((x, y), (x + w, y), (x + w, y + h), (x, y + h)))
    blocked = shapely.unary_union([shapely.Polygon(o) for o in obstacles]).buffer(0.3)

    def free_point(cell):
        i, j = cell
        for _ in range(200):
            p = (rng.uniform(i * room + 0.5, (i + 1) * room - 0.5),
                 rng.uniform(j * room + 0.5, (j + 1) * room - 0.5))
            if not blocked.covers(shapely.Point(p)):
                return p
        raise ScenarioError(f"indoor-s{seed}", "furniture", f"no free point in room {cell}: "
                            "its furniture leaves no room for the robot")

    a, b = rng.sample(cells, 2)
    return _scenario(f"indoor-s{seed}", free_point(a), free_point(b), obstacles,
                     ((0.0, 0.0), (W, H)))


def trap_world(seed: int) -> Scenario:
    """A seeded trap world: a U-cup, a row of cups, a spiral or a maze, with
    random sizes (each corridor wider than 1.5 m), for worlds nobody tuned for."""
    rng = random.Random(_seed(seed, "traps"))
    kind = rng.choice(["u-cup", "cup-row", "spiral", "maze"])
    if kind == "u-cup":
        s = u_cup(width=rng.uniform(2.5, 6.0), depth=rng.uniform(3.0, 9.0),
                  gap=rng.uniform(1.5, 4.0), beyond=rng.uniform(1.5, 4.5))
    elif kind == "cup-row":
        s = cup_row(n=rng.randint(2, 4), width=rng.uniform(2.0, 3.5), depth=rng.uniform(3.0, 6.0),
                    pitch=rng.uniform(5.5, 7.5))
    elif kind == "spiral":
        s = spiral(turns=rng.randint(1, 2), corridor=rng.uniform(1.6, 2.2))
    else:
        s = maze(rng.randint(3, 5), rng.randint(3, 5), cell=rng.uniform(2.0, 2.5),
                 seed=rng.randrange(10_000))
    return Scenario(**{**s.__dict__, "name": f"traps-s{seed}-{kind}"})


SUITES = {"indoor": indoor,
          "random": lambda seed: random_polygons(40, seed=seed, density=0.12),
          "traps": trap_world}


def _box(x0: float, y0: float, w: float, h: float) -> tuple[Point, ...]:
    return ((x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h))


def _with_movers(s: Scenario, movers) -> Scenario:
    out = Scenario(**{**s.__dict__, "dynamic_obstacles": tuple(movers)})
    validate_placement(out)
    return out


def crossing() -> Scenario:
    """Three boxes cross the straight line from start to goal, back and forth or on a loop."""
    s = _scenario("crossing", (0.0, 0.0), (20.0, 0.0), [], ((-2.0, -6.0), (22.0, 6.0)))
    return _with_movers(s, [
        MovingObstacle(_box(4.5, -3.5, 1.0, 1.0), velocity=(0.0, 2.5), period=4.0),
        MovingObstacle(_box(9.5, 2.5, 1.0, 1.0), velocity=(0.0, -3.0), period=4.0),
        MovingObstacle(_box(14.5, -1.5, 1.0, 1.0),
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
    s = _scenario("corridor", (4.6, 0.0), (19.0, 0.0), obstacles, ((4.0, -0.85), (20.0, 5.05)))
    return _with_movers(s, [
        # the door reaches 2.7 m below the corridor's floor: a gap opens under it
        # only when it has risen that far
        MovingObstacle(_box(6.5, -3.45, 1.0, 4.25), velocity=(0.0, 0.03), period=280.0),
        MovingObstacle(_box(11.0, 0.2, 0.5, 0.5), velocity=(1.5, 0.0), period=8.0),
    ])


def paper1_dynamic() -> Scenario:
    """The paper's scenario 1 with two moving boxes between its obstacles."""
    from importlib import resources

    from nspmr.scenarios.spec import parse_scenario

    base = parse_scenario(resources.files("nspmr.scenarios").joinpath("paper-1.yaml")
                          .read_text("utf-8"), source="paper-1-dynamic")
    base = Scenario(**{**base.__dict__, "name": "paper-1-dynamic"})
    return _with_movers(base, [
        MovingObstacle(_box(10.0, 9.0, 1.0, 1.0), velocity=(0.0, 3.0), period=4.0),
        MovingObstacle(_box(20.5, 16.0, 1.0, 1.0),
                       waypoints=((20.5, 16.0), (23.5, 16.0), (23.5, 20.0), (20.5, 20.0)),
                       speed=2.5),
    ])


def dynamic_world(seed: int, movers: int = 4, max_speed: float = 3.0) -> Scenario:
    """A seeded world of static clutter and ``movers`` moving boxes, all slower than the robot.

    Each box gets one of the three motions (bouncing drift, back and forth,
    a waypoint loop) at a speed below ``max_speed`` (the robot's is 10 m/s).
    """
    _count(movers, "dynamic_world", "movers", hi=MAX_MOVERS)
    checks.number(max_speed, "dynamic_world", "max_speed", lo=0.3, hi=10.0, unit=" m/s",
                  error=InputError)
    rng = random.Random(_seed(seed, "dynamic"))
    s = random_polygons(12, density=0.06, seed=seed)
    (bx0, by0), (bx1, by1) = s.bounds
    out = []
    tries = 0
    while len(out) < movers:
        tries += 1
        if tries > 1000 * movers:
            raise InputError(f"dynamic-s{seed}", "movers", f"found room for only {len(out)} of "
                             f"{movers} moving boxes")
        w, h = rng.uniform(0.4, 1.2), rng.uniform(0.4, 1.2)
        x, y = rng.uniform(bx0 + 0.5, bx1 - 0.5 - w), rng.uniform(by0 + 0.5, by1 - 0.5 - h)
        poly = _box(x, y, w, h)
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
    return _with_movers(scen, out)


SUITES["dynamic"] = dynamic_world
