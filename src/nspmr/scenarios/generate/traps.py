"""Trap worlds: cups, a spiral, a maze, a walled goal, and a seeded mix of them.

The cups and the spiral are the local minima a Bug or potential-field planner
meets on the straight line to the goal; the walled goal is unreachable, for
the verdicts.  :func:`trap_world` draws one of the four with random sizes
(every corridor wider than 1.5 m) for the ``traps`` suite.
"""

from __future__ import annotations

import random

from nspmr.core.limits import MAX_GENERATED
from nspmr.core.observation import Point
from nspmr.scenarios.generate.common import count, metres, random_tree, scenario, seed_of, wall
from nspmr.scenarios.spec import Scenario


def u_cup(width: float = 5.0, depth: float = 8.0, wall_thickness: float = 0.5,
          gap: float = 4.0, beyond: float = 4.5, margin: float = 6.0) -> Scenario:
    """A U-shaped cup that opens towards the start; the goal is behind its bottom.

    The start is at the origin, the cup's inner floor spans x in
    [gap, gap + width] and y in [-depth/2, depth/2], and the goal is
    ``beyond`` metres past the cup's back wall on the start-goal line.
    """
    for key, v in (("width", width), ("depth", depth), ("wall_thickness", wall_thickness),
                   ("gap", gap), ("beyond", beyond), ("margin", margin)):
        metres(v, "u_cup", key)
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
    return scenario("u-cup", (0.0, 0.0), goal, obstacles, bounds)


def cup_row(n: int = 3, width: float = 3.0, depth: float = 5.0, pitch: float = 7.0,
            wall_thickness: float = 0.4, margin: float = 5.0) -> Scenario:
    """``n`` cups in a row along the start-goal line, each opening towards the start."""
    count(n, "cup_row", "n")
    for key, v in (("width", width), ("depth", depth), ("pitch", pitch),
                   ("wall_thickness", wall_thickness), ("margin", margin)):
        metres(v, "cup_row", key)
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
    return scenario(f"cup-row-{n}", (0.0, 0.0), goal, obstacles, bounds)


def spiral(turns: int = 2, corridor: float = 1.6, wall_thickness: float = 0.3,
           margin: float = 3.0) -> Scenario:
    """A square spiral of walls; the goal sits at its centre, the start outside."""
    count(turns, "spiral", "turns", hi=MAX_GENERATED // 4)
    for key, v in (("corridor", corridor), ("wall_thickness", wall_thickness),
                   ("margin", margin)):
        metres(v, "spiral", key)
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
    return scenario(f"spiral-{turns}", start, goal, obstacles, bounds)


def maze(rows: int = 6, cols: int = 6, cell: float = 2.0, wall_thickness: float = 0.2,
         seed: int = 1) -> Scenario:
    """A perfect maze (recursive backtracker, seeded) inside bounds that act as its outer wall.

    The start is the centre of the bottom-left cell and the goal the centre of
    the top-right one.
    """
    count(rows, "maze", "rows")
    count(cols, "maze", "cols")
    count(rows * cols, "maze", "rows x cols")
    metres(cell, "maze", "cell")
    metres(wall_thickness, "maze", "wall_thickness")
    rng = random.Random(seed_of(seed, "maze"))
    # walls between cells: east[(r, c)] is the wall east of (r, c); north likewise
    east = {(r, c): True for r in range(rows) for c in range(cols - 1)}
    north = {(r, c): True for r in range(rows - 1) for c in range(cols)}
    for (r, c), (nr, nc) in random_tree(rng, rows, cols):
        if nr != r:
            north[(min(r, nr), c)] = False
        else:
            east[(r, min(c, nc))] = False
    t = wall_thickness
    obstacles: list[tuple[Point, ...]] = []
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
    return scenario(f"maze-{rows}x{cols}-s{seed}", start, goal, obstacles, bounds)


def walled_goal(size: float = 4.0, wall_thickness: float = 0.4, margin: float = 5.0) -> Scenario:
    """The goal is inside a closed square of walls: unreachable."""
    h = size / 2
    c = (10.0, 0.0)
    corners = [(c[0] - h, c[1] - h), (c[0] + h, c[1] - h), (c[0] + h, c[1] + h),
               (c[0] - h, c[1] + h)]
    obstacles = [wall(corners[i], corners[(i + 1) % 4], wall_thickness) for i in range(4)]
    bounds = ((-margin, -h - margin), (c[0] + h + margin, h + margin))
    return scenario("walled-goal", (0.0, 0.0), c, obstacles, bounds)


def trap_world(seed: int) -> Scenario:
    """A seeded trap world: a U-cup, a row of cups, a spiral or a maze, with
    random sizes (each corridor wider than 1.5 m), for worlds nobody tuned for."""
    rng = random.Random(seed_of(seed, "traps"))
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

