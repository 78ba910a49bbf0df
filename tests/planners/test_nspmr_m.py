"""nspmr-m (NSPMR with memory): the memory, the any-angle checks, D* Lite, whole runs."""

import heapq
import math
import random
import statistics
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free
from nspmr.core.observation import Observation
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners.nspmr.planner import NSPMR
from nspmr.planners.nspmr_m import (
    AXIS,
    COST,
    DIAG,
    INF,
    LEN,
    NSPMRM,
    Memory,
    Search,
    edge_key,
    ij_of,
    node_of,
)
from nspmr.scenarios.generate import indoor, maze, u_cup, walled_goal
from nspmr.world.maps import load_movingai_scen

E, NE, N, NW, W, SW, S, SE = range(8)
P = 0.1                                   # the lattice pitch of step 0.2
from helpers import DEV_PAIRS, requires_movingai  # noqa: E402

# nspmr-m's verdict: the known free region is closed (Action.declare_unreachable)
VERDICT = (nspmr.Status.UNREACHABLE,)


def observe(planner, position, ranges, goal_range=None):
    """An observation at ``position`` with the given ray readings (capped at the range)."""
    r = planner.sensor().range
    return Observation(position=position, goal=planner.goal, angles=np.arange(8) * math.pi / 4,
                       ranges=np.minimum(np.asarray(ranges, dtype=float), r), max_range=r,
                       goal_range=r if goal_range is None else min(goal_range, r),
                       time=0.0, step=0)


def fresh(goal, start=(0.0, 0.0), **options):
    p = NSPMRM(step=0.2, sensor_range=1.0, **options)
    p.reset(start, goal)
    return p


def edge(i, j, k):
    return edge_key(node_of(i, j), k)


# --- the memory ------------------------------------------------------------------------

def test_a_reading_frees_the_edges_before_it_and_blocks_the_one_it_ends_on():
    m = Memory()
    ranges = [1.0] * 8
    ranges[E] = 0.35                                      # an obstacle point at x = 0.35
    new, suspects, _ = m.record(node_of(0, 0), ranges, 1.0, P)
    assert {edge(0, 0, E), edge(1, 0, E), edge(2, 0, E)} <= m.free
    assert edge(3, 0, E) not in m.free
    assert new == [edge(3, 0, E)] and set(m.blocked) == {edge(3, 0, E)}
    assert suspects == {node_of(4, 0): True}              # the cell the point falls in
    # a ray reading the full range saw nothing: nine whole edges free, none blocked
    assert edge(-9, 0, E) in m.free and edge(-10, 0, E) not in m.free


def test_an_edge_and_its_reverse_are_one_key():
    assert edge(3, 2, W) == edge(2, 2, E)
    assert edge(3, 2, SW) == edge(2, 1, NE)
    assert edge(0, 5, SE) == edge(1, 4, NW)


def test_touching_a_lattice_point_blocks_the_edge_into_it():
    m = Memory()
    ranges = [1.0] * 8
    ranges[N] = 0.3                                       # touches the lattice point (0, 3)
    new, suspects, _ = m.record(node_of(0, 0), ranges, 1.0, P)
    assert edge(0, 1, N) in m.free and edge(0, 2, N) not in m.free
    assert new == [edge(0, 2, N)] and suspects == {node_of(0, 3): True}


def test_a_diagonal_hit_at_the_crossing_of_two_diagonals_makes_nothing_suspect():
    m = Memory()
    ranges = [1.0] * 8
    ranges[NE] = 0.5 * math.sqrt(2.0) * P                 # the middle of the first NE edge
    new, suspects, _ = m.record(node_of(0, 0), ranges, 1.0, P)
    assert new == [edge(0, 0, NE)] and suspects == {}


def test_a_suspect_point_swept_later_is_cleared():
    m = Memory()
    ranges = [1.0] * 8
    ranges[E] = 0.15
    m.record(node_of(0, 0), ranges, 1.0, P)
    assert node_of(2, 0) in m.suspect
    # seen from (2, -3), the N ray runs through (2, 0): it was a thin or slanted obstacle
    _, suspects, _ = m.record(node_of(2, -3), [1.0] * 8, 1.0, P)
    assert suspects == {node_of(2, 0): False} and not m.suspect
    assert edge(1, 0, E) in m.blocked                     # the hard fact stays


# --- the any-angle check -----------------------------------------------------------------

def swept_row(n=20, blocked_at=None):
    """The memory of a robot that stood on (0, 0) .. (n-1, 0) in open space."""
    m = Memory()
    for i in range(n):
        ranges = [1.0] * 8
        if blocked_at is not None and i == blocked_at[0]:
            ranges[blocked_at[1]] = blocked_at[2]
        m.record(node_of(i, 0), ranges, 1.0, P)
    return m


def test_squares_swept_from_several_points_are_certified_and_the_rest_not():
    m = swept_row()
    # beside the row the N and S rays and both diagonals close the squares
    assert all(m.square_certified(i, j) for i in range(2, 17) for j in (-2, -1, 0, 1))
    # ahead of the last point one point's rays only radiate: nothing is closed
    assert not any(m.square_certified(i, j) for i in range(19, 25) for j in range(-3, 3))
    # far from the row no diagonal pair reaches
    assert not m.square_certified(9, 7) and not m.square_certified(0, 4)


def test_a_segment_is_certified_only_inside_closed_squares_and_clear_of_the_rest():
    m = swept_row()
    assert m.segment_certified((3, 0), (12, 2), 0.25)
    assert not m.segment_certified((3, 0), (12, 6), 0.25)     # leaves the swept band
    assert not m.segment_certified((12, 0), (21, 1), 0.0)     # ahead of the robot


def test_one_obstacle_point_unseals_the_squares_round_it():
    # at (8, 0) the N ray meets something 0.25 m up: the squares round (8, 2) are open
    m = swept_row(blocked_at=(8, N, 0.25))
    assert not m.square_certified(7, 2) and not m.square_certified(8, 2)
    assert swept_row().segment_certified((4, 0), (12, 5), 0.0)
    assert not m.segment_certified((4, 0), (12, 5), 0.0)      # passes over the point
    assert m.segment_certified((3, 0), (12, 1), 0.0)          # stays below it
    # the clearance is a margin round the segment: a segment 0.2 pitch below the open
    # squares passes without it and fails with it
    m2 = swept_row(blocked_at=(8, N, 0.15))                    # opens the squares at j = 1
    assert not m2.square_certified(7, 1) and not m2.square_certified(8, 1)
    assert m2.segment_certified((4, 0.8), (7.9, 0.8), 0.0)
    assert not m2.segment_certified((4, 0.8), (7.9, 0.8), 0.25)


# --- D* Lite against Dijkstra on the same graph ------------------------------------------

def dijkstra(search):
    dist = {search.GOAL: 0}
    queue = [(0, search.GOAL)]
    while queue:
        d, u = heapq.heappop(queue)
        if d > dist.get(u, INF):
            continue
        for p, c in search.preds(u):
            if d + c < dist.get(p, INF):
                dist[p] = d + c
                heapq.heappush(queue, (d + c, p))
    return dist


@settings(max_examples=40)
@given(seed=st.integers(0, 10_000), moves=st.integers(0, 2), side=st.booleans())
def test_incremental_d_star_lite_agrees_with_dijkstra_after_every_change(seed, moves, side):
    """After every change (blocked and freed edges, suspect points, cut goal links, with
    diagonals priced for their suspect side points or not), D* Lite's answer is the one a
    Dijkstra from scratch over the same costs gives."""
    rng = random.Random(seed)
    mem = Memory()
    goal = (rng.uniform(-3, 3), rng.uniform(-3, 3))
    links = {node_of(i, j): math.hypot(i - goal[0], j - goal[1])
             for i in range(-5, 6) for j in range(-5, 6)
             if math.hypot(i - goal[0], j - goal[1]) <= math.sqrt(2.0)}
    here = node_of(rng.randint(-4, 4), rng.randint(-4, 4))
    search = Search(mem, (-5, -5, 5, 5), links, goal, here, 40 * AXIS, side)
    for _ in range(15):
        edges, suspects = [], {}
        for _ in range(rng.randint(0, 4)):
            e = edge(rng.randint(-4, 4), rng.randint(-4, 4), rng.randint(0, 7))
            if e not in mem.blocked:
                mem.blocked[e] = 0.0
                edges.append(e)
        freed = []                                        # moving obstacles: edges reopen
        for e in list(mem.blocked):
            if e not in edges and rng.random() < 0.15:
                del mem.blocked[e]
                freed.append(e)
        for _ in range(rng.randint(0, 2)):
            suspects[node_of(rng.randint(-4, 4), rng.randint(-4, 4))] = rng.random() < 0.6
        cut = [n for n in links if rng.random() < 0.05]
        i, j = ij_of(here)
        here = node_of(max(-4, min(4, i + rng.randint(-moves, moves))),
                       max(-4, min(4, j + rng.randint(-moves, moves))))
        search.advance(here)
        search.change(edges, cut, suspects, freed)
        search.compute()
        truth = dijkstra(search).get(search.start, INF)
        assert search.cost_to_goal(search.start) == truth
        if truth < INF:                                   # the robot's best move is optimal
            assert min(c for c, _, _ in search.successors(search.start)) == truth


def test_a_diagonal_beside_a_suspect_point_pays_its_penalty():
    """side=True: the diagonal (0, 0)-(1, 1) squeezes between (1, 0) and (0, 1); a suspect
    (1, 0) charges it the penalty (in both directions), the axis moves beside it not."""
    mem = Memory()
    mem.suspect.add(node_of(1, 0))
    for side, extra in ((True, 40 * AXIS), (False, 0)):
        s = Search(mem, (-3, -3, 3, 3), {node_of(3, 3): 0.0}, (3.0, 3.0), node_of(0, 0),
                   40 * AXIS, side)
        a, b = s.local(node_of(0, 0)), s.local(node_of(1, 1))
        assert s._edge_cost(a, 1) == DIAG + extra
        assert s._edge_cost(b, 5) == DIAG + extra                    # the same edge, reversed
        assert s._edge_cost(a, 2) == AXIS                            # north: not beside it
        assert dict(s.succ(a))[b] == DIAG + extra


def test_integer_costs_keep_the_octile_heuristic_a_consistent_norm():
    assert COST[E] == AXIS and COST[NE] == DIAG
    assert DIAG >= math.sqrt(2.0) * AXIS and DIAG < 2 * AXIS
    assert LEN[NE] == pytest.approx(DIAG / AXIS, rel=1e-6)


# --- the planner on hand-made observations ------------------------------------------------

def test_in_open_space_a_flight_follows_the_goal_ray_to_a_lattice_line():
    p = fresh((10.0, 3.7))
    a = p.act(observe(p, (0.0, 0.0), [1.0] * 8))
    x, y = a.target
    assert math.hypot(x, y) < 1.0                         # shorter than the goal ray's reading
    assert abs(x * 3.7 - y * 10.0) < 1e-9                 # on the goal ray
    on_row = abs(y / P - round(y / P)) < 1e-9
    on_col = abs(x / P - round(x / P)) < 1e-9
    assert on_row or on_col
    # the goal ray closes: back onto the lattice along the row (or column) of the stop
    b = p.act(observe(p, a.target, [1.0] * 8, goal_range=0.2))
    bx, by = b.target
    assert abs(bx / P - round(bx / P)) < 1e-9 and abs(by / P - round(by / P)) < 1e-9
    assert (on_row and by == pytest.approx(y)) or (on_col and bx == pytest.approx(x))
    assert math.hypot(bx - x, by - y) <= P + 1e-9


@pytest.mark.parametrize("flight_memory", [True, False])
def test_a_flight_stops_rays_make_the_cells_of_their_obstacle_points_suspect(flight_memory):
    p = fresh((10.0, 3.7), flight_memory=flight_memory)
    a = p.act(observe(p, (0.0, 0.0), [1.0] * 8))
    x, y = a.target                                       # a flight stop, off the lattice
    assert p.node is None
    ranges = [1.0] * 8
    ranges[N] = 0.33                                      # an obstacle point straight up
    p.act(observe(p, a.target, ranges, goal_range=0.2))
    cell = node_of(round(x / P), round((y + 0.33) / P))   # the lattice cell it falls in
    assert (cell in p.memory.suspect) is flight_memory
    assert p.stats()["stop_suspects"] == (1 if flight_memory else 0)
    assert p.pending[2] == ({cell: True} if flight_memory else {})   # for the next search


def test_flights_only_where_the_staircase_is_longer():
    p = fresh((10.0, 10.0))                               # on a lattice diagonal
    assert p.act(observe(p, (0.0, 0.0), [1.0] * 8)).target == pytest.approx((0.1, 0.1))


def test_a_blocked_rejoin_falls_back_to_the_other_side_or_retraces():
    p = fresh((10.0, 3.7))
    a = p.act(observe(p, (0.0, 0.0), [1.0] * 8))
    b = p.act(observe(p, a.target, [0.0] * 8, goal_range=0.2))
    assert b.target == pytest.approx((0.0, 0.0))          # back the way it came


@settings(max_examples=60)
@given(gx=st.floats(-20, 20), gy=st.floats(-20, 20),
       ranges=st.lists(st.floats(0.0, 2.0), min_size=8, max_size=8))
def test_where_no_flight_is_open_the_first_step_is_nspmrs(gx, gy, ranges):
    """With the guard off, exactly NSPMR's step; with it on, NSPMR's step unless that one
    is tight, and then a move the guard does not call tight."""
    if math.hypot(gx, gy) < 1.5:
        return
    n = NSPMR(step=0.2, sensor_range=1.0)
    n.reset((0.0, 0.0), (gx, gy))
    off, on = fresh((gx, gy), guard=0.0), fresh((gx, gy))
    obs = observe(off, (0.0, 0.0), ranges, goal_range=0.5)  # the goal ray is not open
    an, a_off, a_on = n.act(obs), off.act(obs), on.act(obs)
    if an.unreachable:
        assert a_off.stops and a_on.stops                  # walled in on every side
        return
    assert a_off.target == pytest.approx(an.target)
    tight = fresh((gx, gy)).tight_moves(ranges, obs.max_range, (0.0, 0.0))
    k = round(math.atan2(an.target[1], an.target[0]) / (math.pi / 4)) % 8
    if tight >> k & 1 and a_on.target != pytest.approx(an.target):
        k_on = round(math.atan2(a_on.target[1], a_on.target[0]) / (math.pi / 4)) % 8
        assert not tight >> k_on & 1
    else:
        assert a_on.target == pytest.approx(an.target)


def test_the_guard_detours_from_a_face_that_slides_onto_the_robot():
    """dynamic-s100021 (a box sinking onto the robot's row, 0.2.0 collided): the face N / NE
    at 0.03 m is new, so the east move along it is tight and the guard steps away."""
    p = fresh((5.0, 0.0))
    ranges = [1.0, 0.04, 0.03, 0.04, 1.0, 0.92, 1.0, 1.0]
    tight = p.tight_moves(ranges, 1.0, (0.0, 0.0))
    assert tight >> 0 & 1 and not tight >> 7 & 1 and not tight >> 6 & 1
    # the same face again, as a static wall is, is not tight any more
    assert p.tight_moves(ranges, 1.0, (0.0, 0.0)) == 0
    # a wall half a pitch away (MovingAI's geometry) is never tight
    q = fresh((5.0, 0.0))
    assert q.tight_moves([1.0, 0.05 * math.sqrt(2), 0.05, 0.05 * math.sqrt(2), 1.0, 1.0, 1.0,
                          1.0], 1.0, (0.0, 0.0)) == 0


def test_the_dynamic_worlds_where_0_2_collided_are_safe_and_the_guard_is_why():
    """dynamic:60:1 rows 18, 54, 55, where 0.2.0 met its first mover: all reached now; on
    100021 (a lattice move) and 100058 (a 0.96 m flight leg) the guard does it (on 100021
    the first look would do it too), on 100057 the rule for something within a lattice
    step (no second look, move)."""
    from nspmr.scenarios.generate import SUITES
    for seed in (100021, 100057, 100058):
        scen = SUITES["dynamic"](seed)
        r = nspmr.simulate(scen, "nspmr-m")
        assert r.status is nspmr.Status.REACHED, (seed, r.message)
        if seed != 100057:
            assert nspmr.simulate(scen, "nspmr-m:guard=0").status is nspmr.Status.COLLISION
            if seed == 100021:
                assert nspmr.simulate(scen, "nspmr-m:guard=0:first_look=true").status is \
                    nspmr.Status.REACHED


@pytest.mark.parametrize("seed, rays", [(11 * 100_003 + 21, 8), (11 * 100_003 + 13, 72),
                                         (11 * 100_003 + 59, 72)])
def test_the_first_look_keeps_three_worlds_of_a_new_dynamic_seed_safe(seed, rays):
    """dynamic:60:11 rows 21 (8 rays) and 13, 59 (72 rays): a mover comes at the robot
    before any reading contradicts the memory; without the first look (the default, see
    docs/nspmr-m.md for why it is off) it collides."""
    from nspmr.scenarios.generate import SUITES
    scen = SUITES["dynamic"](seed)
    r = nspmr.simulate(scen, f"nspmr-m:rays={rays}:first_look=true")
    assert r.status is nspmr.Status.REACHED
    assert nspmr.simulate(scen, f"nspmr-m:rays={rays}").status is nspmr.Status.COLLISION


def test_in_a_static_world_the_first_look_waits_once_and_moves_as_without_it():
    ranges = [0.25, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]          # a wall 0.25 m east
    p, q = fresh((0.0, 5.0), first_look=True), fresh((0.0, 5.0))
    first = p.act(observe(p, (0.0, 0.0), ranges))
    assert first.target is None and p.stats()["looks"] == 1        # a wait: look again
    again = p.act(observe(p, (0.0, 0.0), ranges))                 # the same scan: static
    assert again.target == pytest.approx(q.act(observe(q, (0.0, 0.0), ranges)).target)


def test_the_goal_in_sight_is_reached_straight():
    p = fresh((0.55, 0.23))
    assert p.act(observe(p, (0.0, 0.0), [1.0] * 8, goal_range=1.0)).target == (0.55, 0.23)


def test_a_loop_hands_over_to_planning_and_a_sealed_start_is_unreachable():
    # guard off: these hand-made readings (E, NE and SE all 0.05 m) are no flat wall, and
    # the guard would read them as a new face beside the robot
    p = fresh((10.0, 0.0), guard=0.0)
    blocked_east = [0.05, 0.05, 1.0, 1.0, 1.0, 1.0, 1.0, 0.05]
    a = p.act(observe(p, (0.0, 0.0), blocked_east, goal_range=0.05))
    assert a.target == pytest.approx((0.0, 0.1)) and not p.planning
    # at (0, 0.1) Eq. 4 picks south again, a point already visited: a loop
    # (north reads 0.9: the point at y = 1 that the first north ray could not see)
    b = p.act(observe(p, a.target, [0.05, 0.05, 0.9, 1.0, 1.0, 1.0, 1.0, 0.05],
                      goal_range=0.05))
    assert p.planning and [e.kind for e in p.events] == ["plan"]
    assert not b.stops
    sealed = fresh((10.0, 0.0))
    c = sealed.act(observe(sealed, (0.0, 0.0), [0.05] * 8, goal_range=0.05))
    assert c.stops and c.unreachable and "closed" in c.reason


def test_options_are_checked():
    with pytest.raises(ValueError, match="8 rays"):
        NSPMRM(rays=12)
    with pytest.raises(ValueError, match="clearance"):
        NSPMRM(clearance=-0.1)
    with pytest.raises(ValueError, match="penalty"):
        NSPMRM(penalty=math.inf)


# --- whole runs ------------------------------------------------------------------------------

def run(scen, **options):
    return nspmr.simulate(scen, NSPMRM(step=scen.robot.step, sensor_range=scen.sensor_range,
                                       **options))


def test_paper_1_is_shorter_than_nspmr_and_never_needs_to_plan():
    scen = nspmr.load_scenario("paper-1")
    r = run(scen)
    assert r.reached
    assert_collision_free(scen, r)
    # measured 38.04 m; the faithful NSPMR gives 38.81 m, the optimum is 36.32 m
    assert r.path_length < 38.1
    assert r.path_length < 1.05 * shortest_path(scen).length
    assert r.stats["flight_legs"] > 0 and r.stats["plan_moves"] == 0


def test_runs_are_deterministic():
    scen = nspmr.load_scenario("u-cup")
    assert run(scen).trajectory == run(scen).trajectory


TRAPS = ["u-cup", "cup-row", "maze", "spiral", "office"]


@pytest.mark.parametrize("name", TRAPS)
def test_trap_worlds_are_escaped_without_filling_them(name):
    scen = nspmr.load_scenario(name)
    r = run(scen)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    # the faithful NSPMR needs 65x to 1,041x the optimum here; measured 1.05x to 3.1x (the
    # office, 204.9 m, with distance ties; 145.8 m, 2.2x, with bearing ties: docs/nspmr-m.md)
    assert r.path_length < 3.5 * shortest_path(scen).length


@pytest.mark.parametrize("scen", [u_cup(width=3.2, depth=5.8, gap=3.5, beyond=2.2),
                                  maze(6, 6, seed=5), indoor(3)], ids=lambda s: s.name)
def test_seeded_traps(scen):
    r = run(scen)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    assert r.path_length < 3.0 * shortest_path(scen).length


def test_a_certified_shortcut_is_taken_where_the_robot_comes_back_through_swept_ground():
    scen = indoor(19).with_overrides(sensor_range=2.0)
    r = run(scen)
    assert r.reached and r.stats["shortcut_moves"] >= 1
    assert_collision_free(scen, r)


@pytest.mark.parametrize("options", [{"flights": False}, {"any_angle": False}])
def test_the_ablations_still_escape(options):
    scen = nspmr.load_scenario("u-cup")
    r = run(scen, **options)
    assert r.reached
    assert_collision_free(scen, r)
    if not options.get("flights", True):
        assert r.stats["flight_legs"] == 0


@pytest.mark.parametrize("size", [2.0, 4.0])
def test_a_walled_goal_or_a_walled_start_is_unreachable(size):
    scen = walled_goal(size=size)
    for world in (scen, replace(scen, start=scen.goal, goal=scen.start),
                  replace(scen, bounds=None)):
        r = run(world)
        assert r.status in VERDICT, r.message
        assert_collision_free(world, r)
        assert r.steps < 1000                             # it goes round once, not for ever


def movingai_rows(per_file=12, seed=6):
    rng = random.Random(seed)
    rows = []
    for m, s in DEV_PAIRS:
        n = len(load_movingai_scen(s))
        rows += [(m, s, k) for k in sorted(rng.sample(range(n), per_file))]
    return rows


@requires_movingai
def test_movingai_rows_nobody_tuned_for():
    ratios = []
    cells = {}
    for m, s, k in movingai_rows():
        scen = nspmr.load_scenario(m, scen=s, row=k)
        r = run(scen)
        assert r.reached, (m, k, r.message)
        if m not in cells:
            g = scen.grid
            cells[m] = shapely.union_all([shapely.box(c, j, c + 1, j + 1)
                                          for j in range(g.shape[0]) for c in range(g.shape[1])
                                          if g.blocked[j, c]])
        # independent check: every segment stays off the blocked cells, inside the map
        line = shapely.LineString(r.trajectory)
        assert not line.intersects(cells[m]), (m, k)
        assert shapely.box(0, 0, scen.grid.shape[1], scen.grid.shape[0]).contains(line)
        ratios.append(r.path_length / load_movingai_scen(s)[k].optimal_length)
    assert statistics.median(ratios) <= 1.15
    assert max(ratios) < 5.0


# --- nspmr-m 2: any ring, moving obstacles, and the regressions of 0.1 -------------------

def test_a_ring_of_72_rays_keeps_the_lattice_rays_and_learns_from_the_others():
    p = NSPMRM(step=0.2, sensor_range=1.0, rays=72)
    assert p.sensor().rays == 72
    p.reset((0.0, 0.0), (5.0, 0.0))
    angles = np.arange(72) * (2 * math.pi / 72)
    ranges = np.full(72, 1.0)
    ranges[4] = 0.33                          # 20 deg, off the lattice: a point near (0.31, 0.11)
    obs = Observation(position=(0.0, 0.0), goal=p.goal, angles=angles, ranges=ranges,
                      max_range=1.0, goal_range=1.0, time=0.0, step=0)
    a = p.act(obs)
    assert a.target is not None
    assert node_of(3, 1) in p.memory.suspect              # the cell the point falls in
    assert p.counts["ray_suspects"] == 1
    # a point on a cell face (a grid map's wall): the cell beyond the face
    q = NSPMRM(step=0.2, sensor_range=1.0, rays=72)
    q.reset((0.0, 0.0), (5.0, 0.0))
    ranges = np.full(72, 1.0)
    ranges[4] = 0.25 / math.cos(math.radians(20))        # meets the face x = 2.5 pitches
    q.act(Observation(position=(0.0, 0.0), goal=q.goal, angles=angles, ranges=ranges,
                      max_range=1.0, goal_range=1.0, time=0.0, step=0))
    assert node_of(3, 1) in q.memory.suspect and q.counts["ray_suspects"] == 1


def test_a_reading_that_contradicts_the_memory_means_things_move_and_blocked_edges_age():
    m = Memory()
    ranges = [1.0] * 8
    m.record(node_of(0, 0), ranges, 1.0, P, now=0.0)      # east swept free up to 1 m
    assert not m.moved
    ranges[E] = 0.35                                      # something now stands at 0.35 m
    new, _, _ = m.record(node_of(0, 0), ranges, 1.0, P, now=0.5)
    assert m.moved and new == [edge(3, 0, E)]
    assert m.forget(1.0, after=2.0) == []                 # seen 0.5 s ago: kept
    assert m.forget(3.0, after=2.0) == [edge(3, 0, E)]    # not seen again for 2 s: forgotten
    ranges[E] = 0.35
    m.record(node_of(0, 0), ranges, 1.0, P, now=3.5)
    ranges[E] = 1.0                                       # it left: the ray sweeps it free
    _, _, freed = m.record(node_of(0, 0), ranges, 1.0, P, now=3.6)
    assert freed == [edge(3, 0, E)] and edge(3, 0, E) not in m.blocked


def test_the_corner_rule_closes_the_diagonal_between_two_suspect_points():
    m = Memory()
    ranges = [1.0] * 8
    ranges[W] = 0.05                                      # from (2, 0): a point in cell (1, 0)
    m.record(node_of(2, 0), ranges, 1.0, P)
    ranges = [1.0] * 8
    ranges[S] = 0.05                                      # from (0, 2): a point in cell (0, 1)
    new, suspects, _ = m.record(node_of(0, 2), ranges, 1.0, P)
    assert {node_of(1, 0), node_of(0, 1)} <= m.suspect
    between = edge(0, 0, NE)                              # squeezes between the two cells
    assert between in m.corners and between in m.blocked and between in new
    assert m.drop_corners() == [between]                  # a guess: dropped before a verdict
    assert between not in m.blocked and not m.use_corners


def test_paper_1_regression():
    """0.1: 38.04 m (goal 38.0 m; optimum 36.32 m): nspmr-m 2 does not lengthen it."""
    scen = nspmr.load_scenario("paper-1")
    r = run(scen)
    assert r.status is nspmr.Status.REACHED
    assert_collision_free(scen, r)
    assert r.path_length <= 38.05


def test_a_generated_trap_regression():
    from nspmr.scenarios.generate import SUITES
    scen = SUITES["traps"](100_003 + 3)                   # traps:30:1 row 3, a u-cup
    r = run(scen)
    assert r.status is nspmr.Status.REACHED
    assert_collision_free(scen, r)
    # 0.1 and 2 without the guard: 22.216 m; the guard makes one detour here (a face first
    # seen beside the robot cannot be told from a mover): 22.299 m
    assert r.path_length <= 22.30


@requires_movingai
def test_a_dev_map_row_where_0_1_took_the_staircase_walls_for_open():
    """room-32-32-4 row 8: 0.1 walked 43.52 m along staircase walls it believed had gaps at
    their corners; the corner rule closes them (38.01 m, the optimum 37.9 m is octile)."""
    import os

    from helpers import DEV
    m = os.path.join(DEV, "room-32-32-4.map")
    s = os.path.join(DEV, "room-32-32-4-even-10.scen")
    scen = nspmr.load_scenario(m, scen=s, row=8)
    r = run(scen)
    assert r.status is nspmr.Status.REACHED
    assert_collision_free(scen, r)
    assert r.path_length < 38.1 < 43.5


def test_a_dynamic_world_where_0_1_collided():
    """dynamic:60:1 row 40 (seed 100043): 0.1 met moving obstacle 0 at t = 1.46 s."""
    from nspmr.scenarios.generate import dynamic_world
    scen = dynamic_world(100_003 + 40)
    r = run(scen)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    assert r.stats["looks"] > 0                          # it saw things move and looked twice


# --- paired figures (evaluation/paired.py, nspmr report --paired) ---------------------------

def test_paired_counts_wins_ties_and_losses_row_by_row():
    from nspmr.evaluation import paired
    R = paired.Run
    a = {("m", 0, ""): R("reached", 10.0, 10.0, 0.1, 10),      # tie (within 1 %)
         ("m", 1, ""): R("reached", 10.0, 10.0, 0.1, 10),      # win: B 20 % longer
         ("m", 2, ""): R("collision", None, 10.0, 0.1, 10),    # loss: B reached
         ("n", 0, ""): R("reached", 12.0, 10.0, 0.3, 10)}      # loss
    b = {("m", 0, ""): R("reached", 10.05, 10.0, 0.2, 10),
         ("m", 1, ""): R("reached", 12.0, 10.0, 0.2, 10),
         ("m", 2, ""): R("reached", 11.0, 10.0, 0.2, 10),
         ("n", 0, ""): R("reached", 11.0, 10.0, 0.2, 10),
         ("n", 1, ""): R("reached", 11.0, 10.0, 0.2, 10)}      # A did not run it: left out
    m, n, pooled = paired.compare(a, b)
    assert (m.map, m.wins, m.ties, m.losses, m.rows) == ("m", 1, 1, 1, 3)
    assert (n.wins, n.ties, n.losses, n.rows) == (0, 0, 1, 1)
    assert pooled.map == paired.POOLED and (pooled.wins, pooled.losses) == (1, 2)
    assert m.ratios_a == [1.0, 1.0] and m.ratios_b == pytest.approx([1.005, 1.2])  # both reached
    assert pooled.step_time("a") == pytest.approx(0.6 / 40)
    text = paired.table([m, n, pooled], "A", "B")
    assert "| m | 3 | 2 | 3 | 1 | 1 | 1 |" in text


def test_the_bootstrap_interval_is_seeded_and_holds_the_median():
    from nspmr.evaluation.paired import bootstrap_median
    values = [1.0 + 0.01 * k for k in range(50)]
    lo, hi = bootstrap_median(values)
    assert (lo, hi) == bootstrap_median(values)                  # the same seed, the same answer
    assert lo <= statistics.median(values) <= hi and hi - lo < 0.2
    assert all(math.isnan(x) for x in bootstrap_median([]))


def test_report_paired_on_a_bench_database(tmp_path, capsys):
    from nspmr.cli import main
    db = str(tmp_path / "p.sqlite")
    assert main(["bench", "--no-progress", "--db", db, "--scenario", "u-cup",
                 "-p", "nspmr-m,dstar-lite:rays=8", "--workers", "1"]) == 0
    capsys.readouterr()
    assert main(["report", db, "--paired", "nspmr-m", "dstar-lite:rays=8"]) == 0
    out = capsys.readouterr().out
    assert "| u-cup | 1 | 1 | 1 |" in out
    assert main(["report", db, "--paired", "nspmr-m", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --paired: no configuration 'nope'")


@requires_movingai
def test_72_rays_rejoin_the_lattice_along_their_own_lattice_rays():
    """room-32-32-4 rows 97 and 124 with 72 rays: the rejoin after a flight once read ray k
    of the 72 as if it were I(k+1) of the 8 and moved into a wall."""
    import os

    from helpers import DEV
    m = os.path.join(DEV, "room-32-32-4.map")
    s = os.path.join(DEV, "room-32-32-4-even-10.scen")
    for row in (97, 124):
        scen = nspmr.load_scenario(m, scen=s, row=row)
        r = run(scen, rays=72)
        assert r.status is nspmr.Status.REACHED, (row, r.message)
        assert_collision_free(scen, r)


def test_the_bootstrap_interval_does_not_depend_on_the_order_of_the_rows():
    from nspmr.evaluation.paired import bootstrap_median
    rng = random.Random(3)
    values = [rng.uniform(1.0, 4.0) for _ in range(301)]
    shuffled = values[:]
    rng.shuffle(shuffled)
    assert bootstrap_median(values) == bootstrap_median(shuffled)
