"""D* Lite (Koenig & Likhachev 2002, Fig. 4): keys, one replan, incremental exactness, runs."""

import heapq
import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import (  # noqa: E402
    DEV_PAIRS,
    assert_collision_free,
    reachable_with_clearance,
    readable_core,  # noqa: E402,F401
    requires_movingai,
)
from nspmr.core.observation import Observation, SensorConfig
from nspmr.evaluation.optimum import octile_path, shortest_path
from nspmr.planners.search.dstar_lite import AXIS, DIAG, DIR_OF, DN, GOAL, INF, DStarLite, ij
from nspmr.planners.search.dstar_lite import vertex as V
from nspmr.scenarios.generate import random_polygons, u_cup, walled_goal
from nspmr.scenarios.spec import Robot, Scenario
from nspmr.world.grid import GridMap
from nspmr.world.maps import load_movingai_scen

# this module tests the readable core (its dicts and methods); the compiled twin is held
# to it by tests/planners/test_search_twin.py
pytestmark = pytest.mark.usefixtures("readable_core")
PAIRS = DEV_PAIRS
REACHED, UNREACHABLE = nspmr.Status.REACHED, nspmr.Status.UNREACHABLE
# D* Lite's verdict: rhs(s_start) = inf (Action.declare_unreachable)
VERDICT = (UNREACHABLE,)


# ------------------------------------------------------------ helpers (independent of the planner)

def observe(planner, position, goal, wall=None, extra=None):
    """A hand-made observation: the planner's ring, a wall x = wall[0] for |y| <= wall[1].

    ``extra`` maps ray indices to readings that replace the computed ones.
    """
    cfg = planner.sensor()
    angles = cfg.angles()
    ranges = np.full(cfg.rays, cfg.range)
    px, py = position

    def cast(a):
        c, s = math.cos(a), math.sin(a)
        if wall is None or c <= 1e-12:
            return cfg.range
        t = (wall[0] - px) / c
        if t < 0 or abs(py + t * s) > wall[1]:
            return cfg.range
        return min(t, cfg.range)

    for i, a in enumerate(angles):
        ranges[i] = cast(a)
    for i, r in (extra or {}).items():
        ranges[i] = r
    gd = math.hypot(goal[0] - px, goal[1] - py)
    gr = cast(math.atan2(goal[1] - py, goal[0] - px))
    return Observation(position=position, goal=goal, angles=angles, ranges=ranges,
                       max_range=cfg.range, goal_range=min(gr, cfg.range) if gd > 0 else cfg.range,
                       time=0.0, step=0)


def dijkstra_from_goal(planner, window):
    """Goal distances over the planner's own memory, by a plain Dijkstra (integer costs).

    ``window`` = (lo, hi): only cells with lo <= i, j <= hi exist (the test walls them in).
    """
    lo, hi = window
    blocked = {ij(b) for b in planner.blocked}

    def cut(c, n):
        return planner.cut.get(V(*c), 0) >> DIR_OF[V(*n) - V(*c)] & 1

    dist = {}
    heap = []
    for c, w in planner.goal_cells.items():
        if c not in planner.blocked and c not in planner.goal_cut:
            heap.append((w, ij(c)))
    heapq.heapify(heap)
    while heap:
        d, c = heapq.heappop(heap)
        if c in dist:
            continue
        dist[c] = d
        i, j = c
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                n = (i + di, j + dj)
                if (di, dj) == (0, 0) or n in dist or not (lo <= n[0] <= hi and lo <= n[1] <= hi):
                    continue
                if n in blocked or cut(c, n):
                    continue
                if di and dj:
                    if (i + di, j) in blocked or (i, j + dj) in blocked:
                        continue
                    heapq.heappush(heap, (d + DIAG, n))
                else:
                    heapq.heappush(heap, (d + AXIS, n))
    return {V(*c): d for c, d in dist.items()}


class Recording(DStarLite):
    """D* Lite that keeps every (observation, action) pair, for the property tests."""

    def reset(self, start, goal):
        super().reset(start, goal)
        self.log = []

    def act(self, obs):
        action = super().act(obs)
        self.log.append((obs, action))
        return action


def assert_moves_along_rays(planner):
    """Every move runs along one of the ring's rays, shorter than that ray's reading."""
    assert planner.log
    for obs, action in planner.log:
        if action.stops:
            continue
        (x, y), (tx, ty) = obs.position, action.target
        d = math.hypot(tx - x, ty - y)
        assert d > 0
        if action.target == obs.goal:
            assert obs.goal_range > d, "the last move runs along a blocked goal ray"
            continue
        a = math.atan2(ty - y, tx - x) % (2 * math.pi)
        k = int(round(a / (2 * math.pi) * len(obs.angles))) % len(obs.angles)
        assert abs((obs.angles[k] - a + math.pi) % (2 * math.pi) - math.pi) < 1e-9, \
            f"move at {math.degrees(a):.6f} deg is not along a ray"
        assert d < obs.ranges[k], f"move of {d} along ray {k} reading {obs.ranges[k]}"


def grid_collision_free(scen, trajectory):
    """Whether the polyline touches no blocked cell (cells as shapely boxes) and stays inside."""
    grid = scen.grid
    rows, cols = grid.blocked.shape
    r = grid.resolution
    x0, y0 = grid.origin
    cells = [shapely.box(x0 + c * r, y0 + j * r, x0 + (c + 1) * r, y0 + (j + 1) * r)
             for j in range(rows) for c in range(cols) if grid.blocked[j, c]]
    path = shapely.LineString(trajectory) if len(trajectory) > 1 else shapely.Point(trajectory[0])
    (bx0, by0), (bx1, by1) = grid.bounds()
    if cells and path.intersects(shapely.union_all(cells)):
        return False
    return shapely.box(bx0, by0, bx1, by1).buffer(-1e-9).contains(path)


def run(scen, **options):
    p = Recording(step=scen.robot.step, sensor_range=scen.sensor_range, **options)
    r = nspmr.simulate(scen, p)
    assert r.status in (REACHED, *VERDICT), r.message
    return r, p


def random_grid(seed, rows=10, cols=12, density=0.3, res=1.0):
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows, cols)) < density
    free = np.argwhere(~blocked)
    a, b = rng.choice(len(free), 2, replace=False)
    grid = GridMap(blocked, res, (0.0, 0.0), f"random-grid-{seed}")
    (sj, si), (gj, gi) = free[a], free[b]
    return Scenario(name=grid.name, start=grid.centre(si, sj), goal=grid.centre(gi, gj),
                    bounds=grid.bounds(), robot=Robot(step=2.0 * res), sensor_range=3.0 * res,
                    grid=grid)


# ------------------------------------------------------------ options

def test_options_and_defaults():
    p = DStarLite(step=0.2, sensor_range=1.0)
    assert p.size == pytest.approx(0.1)                    # the lattice pitch step / 2
    assert p.sensor() == SensorConfig(rays=72, range=1.0)
    assert DStarLite(step=0.2, cell=0.5).size == 0.5
    # the ring must reach past a diagonal move, so that every move is checked by its ray
    assert DStarLite(step=2.0, sensor_range=0.5).sensor().range > math.sqrt(2.0)
    with pytest.raises(ValueError, match="multiple of 8"):
        DStarLite(rays=36)
    for bad in (0.0, -1.0, math.inf, True):
        with pytest.raises(ValueError):
            DStarLite(cell=bad)


# ------------------------------------------------------------ keys and the priority queue

def test_initialize_puts_only_the_goal_in_u_with_key_h_and_0():
    p = DStarLite(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (0.5, 0.0))                        # the goal is the centre of cell (5, 0)
    assert set(p.open) == {GOAL}
    assert p.rhs[GOAL] == 0 and p.g.get(GOAL, INF) == INF and p.k_m == 0
    # h(s_start, s_goal) runs through the cheapest goal cell: (4, 0), then one cell on
    assert p.goal_cells[V(4, 0)] == AXIS and p.goal_cells[V(5, 0)] == 1
    assert p.open[GOAL] == (5 * AXIS, 0)
    assert p.u_top() == (GOAL, (5 * AXIS, 0))


def test_calculate_key_is_min_g_rhs_plus_h_plus_k_m():
    p = DStarLite(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (2.0, 0.0))
    s = V(2, 1)
    p.g[s], p.rhs[s], p.k_m = 3 * AXIS, 2 * AXIS, 7
    h = AXIS + DIAG                                        # octile from (0, 0) to (2, 1)
    assert p.calculate_key(s) == (2 * AXIS + h + 7, 2 * AXIS)
    p.g[s] = AXIS                                          # now g < rhs
    assert p.calculate_key(s) == (AXIS + h + 7, AXIS)
    # the key follows the robot: h is measured from the current s_start
    p.s_start = V(2, 1)
    assert p.calculate_key(s) == (AXIS + 7, AXIS)


def test_u_orders_keys_lexicographically_and_skips_stale_entries():
    p = DStarLite(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (2.0, 0.0))
    p.u_remove(GOAL)
    p.u_insert((1, 0), (5, 3))
    p.u_insert((2, 0), (5, 1))
    p.u_insert((3, 0), (4, 9))
    assert p.u_top() == ((3, 0), (4, 9))                  # the first component decides
    p.u_remove((3, 0))
    assert p.u_top() == ((2, 0), (5, 1))                  # then the second
    p.u_insert((2, 0), (6, 0))                            # U.Update: the old entry goes stale
    assert p.u_top() == ((1, 0), (5, 3))
    p.u_remove((1, 0))
    assert p.u_top() == ((2, 0), (6, 0))
    p.u_remove((2, 0))
    assert p.u_top() == (None, (INF, INF))


def test_update_vertex_keeps_exactly_the_inconsistent_vertices_in_u():
    p = DStarLite(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (2.0, 0.0))
    s = V(3, 0)
    p.g[s], p.rhs[s] = INF, 4 * AXIS
    p.update_vertex(s)
    assert p.open[s] == p.calculate_key(s)
    p.g[s] = 4 * AXIS                                     # consistent: out of U
    p.update_vertex(s)
    assert s not in p.open
    p.rhs[s] = 6 * AXIS                                   # under-consistent: back in, key on g
    p.update_vertex(s)
    assert p.open[s] == (4 * AXIS + p.h(p.s_start, s), 4 * AXIS)


def test_first_search_on_an_empty_grid_gives_the_octile_distance():
    p = DStarLite(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (1.0, 0.5))                       # cell (10, 5)
    p.compute_shortest_path()
    # to (9, 4), then the diagonal goal edge (its own cell's edge costs one unit more)
    assert p.rhs[V(0, 0)] == 5 * AXIS + 5 * DIAG
    assert p.counts["replans"] == 1


# ------------------------------------------------------------ one replan on hand-made observations

def test_a_wall_seen_ahead_is_marked_and_the_plan_goes_round_it():
    p = DStarLite(step=0.2, sensor_range=1.0)
    goal = (1.0, 0.0)
    p.reset((0.0, 0.0), goal)
    obs = observe(p, (0.0, 0.0), goal, wall=(0.35, 0.3))
    action = p.act(obs)
    # each hit lies on the face x = 0.35 of the column i = 4 and marks the cell behind it
    assert p.blocked == {V(4, j) for j in range(-3, 4)}
    assert p.counts["replans"] == 1
    # the cost to the goal is the shortest path round the known wall, exactly
    dist = dijkstra_from_goal(p, (-40, 40))
    assert p.rhs[V(0, 0)] == dist[V(0, 0)]
    assert p.rhs[V(0, 0)] > 10 * AXIS + 1
    # the first move is diagonal (the wall is passed above or below; ties: lowest direction)
    assert action.target == pytest.approx((0.1, 0.1))
    # the next observation, after the move, still sees the wall: no new cell, no replan
    obs2 = observe(p, (0.1, 0.1), goal, wall=(0.35, 0.3))
    before = p.counts["replans"]
    action2 = p.act(obs2)
    assert p.counts["replans"] == before
    assert p.rhs[V(1, 1)] == dist[V(1, 1)]
    assert action2.target == pytest.approx((0.2, 0.2))


def test_a_move_whose_ray_reads_short_cuts_the_edge_and_the_robot_chooses_again():
    p = DStarLite(step=0.2, sensor_range=1.0)
    goal = (1.0, 0.0)
    p.reset((0.0, 0.0), goal)
    # the east ray (index 0) sees something 3 cm away: inside the robot's own cell, which is
    # never marked, so only the move east can be refused
    obs = observe(p, (0.0, 0.0), goal, extra={0: 0.03})
    action = p.act(obs)
    assert p.blocked == set()
    assert p.counts["edges_cut"] == 1
    assert p.cut[V(0, 0)] == 1 << 0 and p.cut[V(1, 0)] == 1 << 4     # east, and back west
    assert p.counts["replans"] == 2                       # the first search, then the replan
    assert p.rhs[V(0, 0)] == dijkstra_from_goal(p, (-40, 40))[V(0, 0)]
    assert action.target == pytest.approx((0.1, 0.1))     # NE and SE tie; NE is direction 1
    # the diagonal rays read short too: each refusal cuts one more edge
    p.reset((0.0, 0.0), goal)
    obs = observe(p, (0.0, 0.0), goal, extra={0: 0.03, 9: 0.03, 63: 0.03})
    action = p.act(obs)
    assert p.counts["edges_cut"] == 3
    assert action.target in [pytest.approx(q) for q in ((0.0, 0.1), (0.0, -0.1))]


def test_a_hit_on_a_cell_vertex_marks_nothing_and_a_hit_on_a_face_marks_the_cell_behind():
    p = DStarLite(step=2.0, sensor_range=3.0)             # cells of 1 m
    goal = (5.0, 0.0)
    p.reset((0.0, 0.0), goal)
    ne = 9                                                # 45 deg in a 72-ray ring
    obs = observe(p, (0.0, 0.0), goal, extra={ne: math.sqrt(0.5)})   # touches (0.5, 0.5)
    assert p.scan(obs) == []
    assert p.counts["vertex_hits_ignored"] == 1
    obs = observe(p, (0.0, 0.0), goal, extra={0: 0.5})               # the face x = 0.5
    assert p.scan(obs) == [V(1, 0)]


def test_the_robot_steps_onto_an_off_grid_goal_from_its_cell_only_along_a_free_goal_ray():
    p = DStarLite(step=0.2, sensor_range=1.0)
    goal = (0.33, 0.04)
    p.reset((0.0, 0.0), goal)
    p.act(observe(p, (0.0, 0.0), goal))
    assert p.act(observe(p, (0.3, 0.0), goal)).target == goal
    # with the goal ray blocked, the goal edge of that cell is cut and the robot moves on
    p.reset((0.0, 0.0), goal)
    p.act(observe(p, (0.0, 0.0), goal))
    obs = observe(p, (0.3, 0.0), goal)
    obs = Observation(obs.position, obs.goal, obs.angles, obs.ranges, obs.max_range,
                      0.01, 0.0, 1)
    action = p.act(obs)
    assert V(3, 0) in p.goal_cut and p.counts["goal_edges_cut"] == 1
    assert action.target != goal and math.hypot(action.target[0] - goal[0],
                                                action.target[1] - goal[1]) < 0.15


# ------------------------------------------------------------ incremental exactness

@settings(max_examples=25)
@given(st.integers(0, 10_000), st.integers(1, 6), st.floats(-0.45, 0.45), st.floats(-0.45, 0.45))
def test_every_replan_gives_the_exact_goal_distance_of_the_memory(seed, batches, fx, fy):
    """After each batch of new blocked cells, rhs(s_start) is Dijkstra's answer on the memory.

    The robot moves along argmin c + g between batches (so k_m grows), exactly as in Fig. 4.
    """
    rng = np.random.default_rng(seed)
    lo, hi = -6, 6
    p = DStarLite(step=0.2, sensor_range=1.0)
    gi, gj = (int(v) for v in rng.integers(lo + 2, hi - 1, 2))
    p.reset((0.0, 0.0), (0.1 * (gi + fx), 0.1 * (gj + fy)))
    p.visited.add(V(0, 0))
    ring = [V(i, j) for i in range(lo - 1, hi + 2) for j in range(lo - 1, hi + 2)
            if not (lo <= i <= hi and lo <= j <= hi)]
    p.learn(cells=ring)                                  # a wall round the window
    for _ in range(batches):
        dist = dijkstra_from_goal(p, (lo, hi))
        assert p.rhs.get(p.s_start, INF) == dist.get(p.s_start, INF)
        if p.rhs.get(p.s_start, INF) == INF:
            break
        # walk along the plan: each move lowers the cost by exactly its edge
        for _ in range(int(rng.integers(0, 4))):
            if p.s_start in p.goal_cells and p.goal_cells[p.s_start] == p.rhs[p.s_start]:
                break
            k = p.choose()
            t = p.s_start + DN[k]
            assert p.cost(p.s_start, t) + p.g[t] == dist[p.s_start]
            p.s_start = t
            p.visited.add(t)
            dist = dijkstra_from_goal(p, (lo, hi))
        picks = rng.integers(lo, hi + 1, (int(rng.integers(1, 12)), 2))
        cells = {V(int(i), int(j)) for i, j in picks}
        cells -= p.visited | p.blocked
        if cells:
            p.learn(cells=sorted(cells))


# ------------------------------------------------------------ property: every move along a ray

@settings(max_examples=8)
@given(st.integers(0, 10_000), st.integers(4, 12), st.sampled_from([0.1, 0.15, 0.25]))
def test_every_move_runs_along_a_ray_shorter_than_its_reading(seed, n, cell):
    scen = random_polygons(n, seed=seed, density=0.15, radius=0.8)
    r, p = run(scen, cell=cell)
    assert_moves_along_rays(p)
    assert_collision_free(scen, r)
    if reachable_with_clearance(scen, 2 * cell):
        assert r.status is REACHED, r.message


@settings(max_examples=15)
@given(st.integers(0, 100_000), st.sampled_from([0.2, 0.3, 0.4]))
def test_on_random_grids_dstar_lite_is_exact_and_moves_only_along_free_rays(seed, density):
    """Cells = map cells: the goal is reached iff an octile path exists, never by a collision."""
    scen = random_grid(seed, density=density)
    r, p = run(scen)
    assert_moves_along_rays(p)
    assert grid_collision_free(scen, r.trajectory)
    best = octile_path(scen.grid, scen.start, scen.goal)
    assert (r.status is REACHED) == best.reachable, r.message
    if best.reachable:
        assert r.path_length >= best.length - 1e-9
    # every cell it believes blocked is blocked: it never marks a free map cell
    for b in p.blocked:
        c = scen.grid.cell_of(p.centre(b))
        rows, cols = scen.grid.shape
        assert not (0 <= c[0] < cols and 0 <= c[1] < rows) or scen.grid.blocked[c[1], c[0]]


# ------------------------------------------------------------ whole runs

def test_paper_1_is_reached_near_the_optimum():
    scen = nspmr.load_scenario("paper-1")
    r, p = run(scen)
    assert r.status is REACHED
    assert_collision_free(scen, r)
    assert_moves_along_rays(p)
    opt = shortest_path(scen).length
    assert opt <= r.path_length <= 1.1 * opt
    for key in ("replans", "cells_expanded", "cells_known_blocked"):
        assert r.stats[key] > 0
    assert r.stats["replans"] == p.counts["replans"]


@pytest.mark.parametrize("name", ["u-cup", "cup-row", "maze", "spiral"])
def test_trap_worlds_are_reached_without_collision(name):
    scen = nspmr.load_scenario(name)
    r, p = run(scen)
    assert r.status is REACHED, r.message
    assert_collision_free(scen, r)
    assert_moves_along_rays(p)
    assert r.path_length >= shortest_path(scen).length


def test_walled_goal_is_unreachable():
    scen = nspmr.load_scenario("walled-goal")
    r, p = run(scen)
    assert r.status in VERDICT
    assert "rhs(s_start) is infinite" in r.message
    assert_collision_free(scen, r)
    assert r.stats["goal_cost_m"] is None                 # rhs(s_start) = inf, JSON-safe


def test_a_seeded_walled_goal_is_unreachable_and_a_seeded_cup_reached():
    size = 2.5
    scen = walled_goal(size=size)
    r, _ = run(scen)
    assert r.status in VERDICT
    assert_collision_free(scen, r)
    scen = u_cup(width=size, depth=size + 1.0)
    r, _ = run(scen)
    assert r.status is REACHED
    assert_collision_free(scen, r)


@requires_movingai
def test_its_cells_are_the_map_cells_on_a_movingai_map():
    m, s = PAIRS[2]                                       # room-32-32-4
    scen = nspmr.load_scenario(m, scen=s, row=5)
    r, _ = run(scen)
    assert r.status is REACHED
    for x, y in r.trajectory:
        assert x % 1.0 == pytest.approx(0.5) and y % 1.0 == pytest.approx(0.5)


@requires_movingai
@pytest.mark.parametrize("map_path, scen_path", PAIRS, ids=[os.path.basename(s) for _, s in PAIRS])
def test_movingai_rows_are_reached_without_collision(map_path, scen_path):
    """Every 10th row of each dev map (all rows are measured in the report, not here)."""
    rows = load_movingai_scen(scen_path)
    for k in range(0, len(rows), 10):
        scen = nspmr.load_scenario(map_path, scen=scen_path, row=k)
        r, p = run(scen)
        assert r.status is REACHED, (k, r.message)
        assert grid_collision_free(scen, r.trajectory), k
        assert r.path_length >= rows[k].optimal_length - 1e-6, k
        assert_moves_along_rays(p)


def test_a_cut_edge_widens_the_search_box_so_a_door_on_its_ring_stays_open():
    # Found by `nspmr bench -p dstar-lite:rays=8 --suite indoor:20:1`: the robot
    # stood on the box's ring beside a door, its northward edge was cut (the move's
    # ray read short at a wall's end) and, with the box not widened for it, the door
    # cells lay outside the graph: a false `unreachable`.
    from nspmr.scenarios.generate import SUITES

    scen = SUITES["indoor"](100_003 + 8)
    assert shortest_path(scen).reachable
    p = DStarLite(step=scen.robot.step, sensor_range=scen.sensor_range, rays=8)
    r = nspmr.simulate(scen, p)
    assert r.status is nspmr.Status.REACHED, r.message
    assert p.counts["edges_cut"] >= 1
    i0, j0, i1, j1 = p.box
    for u in p.cut:                        # every cut edge lies strictly inside the box
        ui, uj = ij(u)
        assert i0 < ui < i1 and j0 < uj < j1
    assert_collision_free(scen, r)


@settings(max_examples=30)
@given(st.integers(0, 10_000))
def test_succ_lists_exactly_the_finite_costs_of_cost(seed):
    """succ(u), the search's fast view of the graph, agrees with the one-edge cost(u, v)."""
    rng = np.random.default_rng(seed)
    p = DStarLite(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (0.1 * int(rng.integers(-4, 5)) + 0.03, 0.1 * int(rng.integers(-4, 5))))
    cells = {V(int(i), int(j)) for i, j in rng.integers(-5, 6, (int(rng.integers(0, 20)), 2))}
    p.learn(cells=sorted(cells - {V(0, 0)}))
    for _ in range(int(rng.integers(0, 4))):
        u = V(*(int(v) for v in rng.integers(-4, 5, 2)))
        k = int(rng.integers(0, 8))
        p.learn(edges=[(u, u + DN[k])])
    for u in [GOAL, *(V(i, j) for i in range(-8, 9) for j in range(-8, 9))]:
        want = [(v, p.cost(u, v)) for v in p.neighbours(u) if p.cost(u, v) != INF]
        assert p.succ(u) == want, ij(u) if u != GOAL else u
