"""Independent checks used by the tests (shapely only, never the package's kernels)."""

from __future__ import annotations

import math
import os
import pathlib
from collections import deque

import numpy as np
import pytest
import shapely

from nspmr.scenarios.spec import Scenario

#: the Moving AI Lab benchmark maps, read in place (never copied into the repository)
DEV = str(pathlib.Path(os.environ.get(
    "NSPMR_MOVINGAI_DIR",
    pathlib.Path(__file__).resolve().parents[2] / "shared" / "maps" / "movingai")))
#: the three small dev maps the tests sweep (the benchmarks use all ten)
DEV_MAPS = [("empty-16-16.map", "empty-16-16-even-10.scen"),
            ("random-32-32-10.map", "random-32-32-10-random-1.scen"),
            ("room-32-32-4.map", "room-32-32-4-even-10.scen")]
HAVE_MOVINGAI = all(os.path.isfile(os.path.join(DEV, m)) for m, _ in DEV_MAPS)
DEV_PAIRS = [(os.path.join(DEV, m), os.path.join(DEV, s)) for m, s in DEV_MAPS] if HAVE_MOVINGAI \
    else []
requires_movingai = pytest.mark.skipif(
    not HAVE_MOVINGAI, reason=f"the MovingAI maps are not in {DEV} (set NSPMR_MOVINGAI_DIR)")


def collision_free(scenario: Scenario, trajectory) -> tuple[bool, str]:
    """Whether the polyline touches no obstacle (nor blocked cell) and stays inside the bounds."""
    if len(trajectory) < 2:
        return True, ""
    path = shapely.LineString(trajectory)
    if scenario.grid is not None:
        g = scenario.grid
        r = g.resolution
        x0, y0 = g.origin
        rows, cols = g.blocked.shape
        cells = [shapely.box(x0 + c * r, y0 + j * r, x0 + (c + 1) * r, y0 + (j + 1) * r)
                 for j in range(rows) for c in range(cols) if g.blocked[j, c]]
        if cells and path.intersects(shapely.union_all(cells)):
            return False, "trajectory touches a blocked cell"
    for i, poly in enumerate(scenario.obstacles):
        if path.intersects(shapely.Polygon(poly)):
            return False, f"trajectory touches obstacles[{i}]"
    if scenario.bounds is not None:
        (x0, y0), (x1, y1) = scenario.bounds
        if path.intersects(shapely.box(x0, y0, x1, y1).exterior):
            return False, "trajectory touches the bounds"
        if not shapely.box(x0, y0, x1, y1).contains(path):
            return False, "trajectory leaves the bounds"
    return True, ""


def assert_collision_free(scenario: Scenario, result) -> None:
    ok, why = collision_free(scenario, result.trajectory)
    assert ok, f"{result.planner} on {scenario.name}: {why}"


def lattice_reachable(scenario: Scenario, step: float) -> bool:
    """Breadth-first search over NSPMR's lattice (pitch step/2), moves checked with shapely."""
    p = step / 2.0
    sx, sy = scenario.start
    gx, gy = scenario.goal
    blocked = shapely.unary_union([shapely.Polygon(poly) for poly in scenario.obstacles])
    walls = None
    if scenario.bounds is not None:
        (x0, y0), (x1, y1) = scenario.bounds
        walls = shapely.box(x0, y0, x1, y1).exterior
    shapely.prepare(blocked)

    def free(a, b):
        # a clearance of 1e-9 counts as touching, so that float rounding of
        # coincident coordinates cannot decide the answer either way
        seg = shapely.LineString([a, b])
        return ((blocked.is_empty or seg.distance(blocked) > 1e-9)
                and (walls is None or seg.distance(walls) > 1e-9))

    def point(n):
        return (sx + p * n[0], sy + p * n[1])

    reach = p * math.sqrt(2.0) + 1e-9
    seen = {(0, 0)}
    queue = deque([(0, 0)])
    dirs = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
    while queue:
        n = queue.popleft()
        a = point(n)
        if math.hypot(gx - a[0], gy - a[1]) <= reach and free(a, (gx, gy)):
            return True
        for di, dj in dirs:
            m = (n[0] + di, n[1] + dj)
            if m not in seen and free(a, point(m)):
                seen.add(m)
                queue.append(m)
    return False


def reachable_with_clearance(scenario: Scenario, clearance: float) -> bool:
    """Whether start and goal share a region of the plane at least ``clearance`` from obstacles."""
    blocked = shapely.unary_union([shapely.Polygon(o) for o in scenario.obstacles])
    blocked = blocked.buffer(clearance) if not blocked.is_empty else blocked
    if scenario.bounds is not None:
        (x0, y0), (x1, y1) = scenario.bounds
        free = shapely.box(x0, y0, x1, y1).buffer(-clearance)
    else:
        x0, y0, x1, y1 = scenario.extent()
        free = shapely.box(x0 - 100, y0 - 100, x1 + 100, y1 + 100)
    free = free.difference(blocked)
    s, g = shapely.Point(scenario.start), shapely.Point(scenario.goal)
    return any(part.distance(s) < clearance and part.distance(g) < clearance
               for part in getattr(free, "geoms", [free]))


def seeded_traps(seed: int, cups: int, rows: int) -> list[Scenario]:
    """Trap worlds nobody tuned for: ``cups`` U-cups and ``rows`` rows of cups of
    seeded random sizes, then two spirals, two mazes, two triangle fields and two
    cluttered worlds, all fixed."""
    import random

    from nspmr.scenarios.generate import cup_row, maze, random_polygons, spiral, triangles, u_cup

    rng = random.Random(seed)
    worlds = [u_cup(width=rng.uniform(2.5, 6), depth=rng.uniform(3, 8), gap=rng.uniform(1.5, 4),
                    beyond=rng.uniform(1.5, 4)) for _ in range(cups)]
    worlds += [cup_row(n=rng.randint(2, 4), width=rng.uniform(2, 3.5), depth=rng.uniform(3, 5),
                       pitch=rng.uniform(5.5, 7.5)) for _ in range(rows)]
    worlds += [spiral(turns=1), spiral(turns=2, corridor=1.8)]
    worlds += [maze(4, 4, cell=2.0, seed=s) for s in (3, 11)]
    worlds += [triangles(14, seed=s) for s in (4, 9)]
    worlds += [random_polygons(25, seed=s, density=0.12) for s in (2, 8)]
    return worlds


def random_traps(seed: int) -> list[Scenario]:
    """Like :func:`seeded_traps`, with every size drawn from the seed: three U-cups,
    two rows of cups, two spirals, two mazes, a triangle field and a cluttered world."""
    import random

    from nspmr.scenarios.generate import cup_row, maze, random_polygons, spiral, triangles, u_cup

    rng = random.Random(seed)
    worlds = [u_cup(width=rng.uniform(2.5, 6), depth=rng.uniform(3, 8), gap=rng.uniform(1.5, 4),
                    beyond=rng.uniform(1.5, 4)) for _ in range(3)]
    worlds += [cup_row(n=rng.randint(2, 4), width=rng.uniform(2, 3.5), depth=rng.uniform(3, 5),
                       pitch=rng.uniform(5.5, 7.5)) for _ in range(2)]
    worlds += [spiral(turns=1, corridor=rng.uniform(1.3, 2.0)),
               spiral(turns=2, corridor=rng.uniform(1.3, 2.0))]
    worlds += [maze(rng.randint(3, 5), rng.randint(3, 5), cell=rng.uniform(1.8, 2.4),
                    seed=rng.randint(0, 10**6)) for _ in range(2)]
    worlds += [triangles(16, seed=rng.randint(0, 10**6))]
    worlds += [random_polygons(25, seed=rng.randint(0, 10**6), density=0.15)]
    return worlds


#: a small valid scenario file (a box between start and goal) for the CLI and bad-input tests
BOX_YAML = """\
name: box
start: [0, 0]
goal: [6, 0]
bounds: [[-3, -4], [9, 4]]
obstacles:
  - [[2, -1], [3, -1], [3, 1], [2, 1]]
robot: {step: 0.2, speed: 10}
sensor: {rays: 8, range: 1.0}
"""


@pytest.fixture(scope="module")
def readable_core():
    """Select the readable search core (``NSPMR_REFERENCE=1``) for a whole test module: the
    module tests the reference's own state; ``tests/planners/test_search_twin.py`` demands
    that the compiled core gives the same runs."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("NSPMR_REFERENCE", "1")
        yield


def grown_cells_shortest(blocked, start, goal, eps: float = 1e-6) -> float:
    """The shortest start-goal length (cell units) among the blocked cells grown by ``eps``.

    An independent check of the any-angle grid optimum (shapely and a plain
    Dijkstra only): each blocked square grows to ``[i - eps, i + 1 + eps]``, which
    closes the pinches between diagonal neighbours, the map's edge moves in by
    ``eps``, and the visibility graph over every vertex of the union gives the
    shortest path there (Lozano-Perez & Wesley 1979).  As ``eps -> 0`` it tends to
    the optimum among the closed squares that never squeezes through a pinch.
    """
    import heapq

    rows, cols = blocked.shape
    squares = [shapely.box(i - eps, j - eps, i + 1 + eps, j + 1 + eps)
               for j in range(rows) for i in range(cols) if blocked[j, i]]
    box = shapely.box(eps, eps, cols - eps, rows - eps)
    union = shapely.union_all(squares) if squares else shapely.Polygon()
    free = box.difference(union)
    if not free.covers(shapely.Point(start)) or not free.covers(shapely.Point(goal)):
        return math.inf
    nodes = [tuple(start), tuple(goal)]
    for part in getattr(union, "geoms", [union]):
        if part.is_empty:
            continue
        for ring in [part.exterior, *part.interiors]:
            nodes.extend(tuple(c) for c in list(ring.coords)[:-1])
    nodes = [p for p in nodes if free.covers(shapely.Point(p))]
    shapely.prepare(free)
    n = len(nodes)
    adj = [[] for _ in range(n)]
    for a in range(n):
        for b in range(a + 1, n):
            seg = shapely.LineString([nodes[a], nodes[b]])
            if free.covers(seg):
                w = math.dist(nodes[a], nodes[b])
                adj[a].append((b, w))
                adj[b].append((a, w))
    dist = [math.inf] * n
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, w in adj[u]:
            if d + w < dist[v]:
                dist[v] = d + w
                heapq.heappush(heap, (d + w, v))
    return dist[1]


def write_ros_map(folder) -> str:
    """A 4 m x 3 m room at 5 cm a cell: walls, two pillars, a crate, and unknown space."""
    rows, cols = 60, 80
    img = np.full((rows, cols), 254, dtype=np.uint8)        # free
    img[:2, :] = img[-2:, :] = 0                            # walls (row 0 is the top)
    img[:, :2] = img[:, -2:] = 0
    img[20:24, 30:34] = 0                                   # a pillar
    img[38:42, 50:54] = 0                                   # another
    img[10:30, 60:66] = 0                                   # a crate
    img[45:58, 10:20] = 128                                 # unknown: blocked
    pgm = os.path.join(folder, "room.pgm")
    with open(pgm, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (cols, rows) + img.tobytes())
    path = os.path.join(folder, "room.yaml")
    with open(path, "w") as f:
        f.write("image: room.pgm\nmode: trinary\nresolution: 0.05\norigin: [0.0, 0.0, 0]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n")
    return path


def readable_and_compiled(monkeypatch, scen, planner: str, **kw):
    """The same run twice: with the readable forms (``NSPMR_REFERENCE=1``), then compiled."""
    import nspmr

    monkeypatch.setenv("NSPMR_REFERENCE", "1")
    ref = nspmr.simulate(scen, planner, **kw)
    monkeypatch.setenv("NSPMR_REFERENCE", "0")
    fast = nspmr.simulate(scen, planner, **kw)
    return ref, fast


def assert_same_run(ref, fast) -> None:
    """A compiled twin's run is the readable run: status, steps, path and times bit for bit,
    message, statistics and events."""
    assert (fast.status, fast.steps, fast.message) == (ref.status, ref.steps, ref.message)
    assert fast.trajectory == ref.trajectory          # bit for bit
    assert fast.times == ref.times
    assert fast.path_length == ref.path_length
    assert fast.travel_time_s == ref.travel_time_s
    assert fast.stats == ref.stats
    assert [e.to_dict() for e in fast.events] == [e.to_dict() for e in ref.events]
