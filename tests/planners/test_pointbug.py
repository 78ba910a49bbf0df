"""PointBug: sudden points, collision-free moves to them, and clean verdicts."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free, seeded_traps
from nspmr.core.observation import Observation, SensorConfig
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners.bug.pointbug import (
    UNLIMITED_RANGE,
    PointBug,
    approach,
    enclosed,
    seen_surface,
    sudden_points,
)
from nspmr.scenarios.generate import random_polygons, triangles, walled_goal
from nspmr.scenarios.spec import Scenario
from nspmr.sim.sensing import RangeSensor
from nspmr.world import PolygonWorld

CLEAN = (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE, nspmr.Status.GAVE_UP)


def pointbug(scen: Scenario, **options) -> PointBug:
    return PointBug(step=scen.robot.step, sensor_range=scen.sensor_range, **options)


def run(scen: Scenario, **options):
    r = nspmr.simulate(scen, pointbug(scen, **options))
    assert_collision_free(scen, r)
    assert r.status in CLEAN, r.message
    if r.status is nspmr.Status.UNREACHABLE:
        assert r.message.startswith("step 5:"), r.message
    return r


def ring(ranges, position=(0.0, 0.0), goal=(10.0, 0.0), max_range=UNLIMITED_RANGE,
         goal_range=3.0) -> Observation:
    """A hand-made observation: ray i at 2 pi i / n reads ranges[i]."""
    r = np.asarray(ranges, dtype=float)
    n = len(r)
    return Observation(position=position, goal=goal, angles=np.arange(n) * (2 * math.pi / n),
                       ranges=r, max_range=max_range, goal_range=goal_range, time=0.0, step=0)


def observe(world, position, goal=(0.0, 0.0), rays=360, rng=UNLIMITED_RANGE):
    return RangeSensor(SensorConfig(rays, rng)).observe(world, position, goal)


# --- step 2: sudden points on hand-made observations --------------------------------------

def test_an_even_reading_has_no_sudden_point():
    assert sudden_points(ring([UNLIMITED_RANGE] * 360), 0.6) == []   # nothing seen
    assert sudden_points(ring([2.0] * 360), 0.6) == []              # inside a round room


def test_a_surface_ending_in_nothing_seen_gives_two_open_sudden_points():
    r = [UNLIMITED_RANGE] * 360
    r[10:21] = [2.0] * 11
    sps = sudden_points(ring(r), 0.6)
    assert [(sp.ray, sp.side, sp.kind) for sp in sps] == [(10, -1, "open"), (20, +1, "open")]
    assert sps[1].point == pytest.approx((2 * math.cos(math.radians(20)),
                                          2 * math.sin(math.radians(20))))


def test_at_a_jump_the_nearer_end_is_the_sudden_point_and_the_far_side_is_free():
    r = [6.0] * 360                     # a round wall 6 m away ...
    r[10:21] = [2.0] * 11               # ... behind a near arc
    sps = sudden_points(ring(r), 0.6)
    assert [(sp.ray, sp.range, sp.side, sp.kind) for sp in sps] == [
        (10, 2.0, -1, "jump"), (20, 2.0, +1, "jump")]


def test_a_gap_narrower_than_two_standoffs_is_not_a_sudden_point():
    r = [UNLIMITED_RANGE] * 360
    r[10:21] = [2.0] * 11
    r[21:41] = [2.3] * 20               # 0.3 m deeper: a step the robot cannot pass into
    assert [sp.ray for sp in sudden_points(ring(r), 0.6)] == [10, 40]
    # with a smaller standoff (min gap 0.2 m) the same step is a sudden point
    assert [sp.ray for sp in sudden_points(ring(r), 0.2)] == [10, 20, 40]


def test_a_straight_wall_seen_edge_on_is_not_broken():
    world = PolygonWorld([((-50.0, 0.5), (50.0, 0.5), (50.0, 0.7), (-50.0, 0.7))])
    obs = observe(world, (0.0, 0.0))
    pts = np.array([(obs.ranges[i] * math.cos(obs.angles[i]), obs.ranges[i] * math.sin(
        obs.angles[i])) for i in (1, 2)])
    assert np.linalg.norm(pts[0] - pts[1]) > 10        # far apart: only straightness joins them
    sps = sudden_points(obs, 0.6)
    assert [(sp.ray, sp.side, sp.kind) for sp in sps] == [(1, -1, "open"), (179, +1, "open")]


def test_a_box_shows_its_two_silhouette_corners():
    world = PolygonWorld([((3.0, -1.0), (5.0, -1.0), (5.0, 1.0), (3.0, 1.0))],
                         bounds=((-20.0, -20.0), (20.0, 20.0)))
    obs = observe(world, (0.0, 0.0))
    sps = sudden_points(obs, 0.6)
    assert [(sp.ray, sp.side, sp.kind) for sp in sps] == [(18, +1, "jump"), (342, -1, "jump")]
    for sp, corner in zip(sps, [(3.0, 1.0), (3.0, -1.0)]):
        # within one ray spacing of the true corner
        assert math.dist(sp.point, corner) <= sp.range * math.radians(1) + 1e-9


def test_a_coarse_ring_is_refused():
    with pytest.raises(ValueError, match="more than 36 rays"):
        sudden_points(ring([2.0] * 36), 0.6)
    with pytest.raises(ValueError, match="at least 180 rays"):
        PointBug(rays=72)


# --- moving to a sudden point: along a ray, beside the edge, a standoff clear ------------

convex = st.builds(
    lambda r, n, phase: [(r * math.cos(phase + 2 * math.pi * i / n),
                          r * math.sin(phase + 2 * math.pi * i / n)) for i in range(n)],
    st.floats(0.2, 3.0), st.integers(3, 8), st.floats(0, math.tau))


@settings(max_examples=60)
@given(convex, st.floats(0.5, 9.0), st.floats(0, math.tau), st.sampled_from([0.2, 0.3, 0.5]),
       st.booleans())
def test_every_move_to_a_sudden_point_runs_along_a_ray_and_ends_a_standoff_clear(
        poly, away, bearing, s, bounded):
    shape = shapely.Polygon(poly)
    bounds = ((-15.0, -15.0), (15.0, 15.0)) if bounded else None
    world = PolygonWorld([poly], bounds)
    size = max(math.hypot(x, y) for x, y in poly)
    pos = ((size + away) * math.cos(bearing), (size + away) * math.sin(bearing))
    obs = observe(world, pos)
    surface = seen_surface(obs, 2 * s)
    sps = sudden_points(obs, 2 * s)
    assert len(sps) >= 2                          # a convex obstacle: its silhouette ends
    for sp in sps:
        move = approach(obs, sp, s, 0.05, surface)
        assert move is not None
        q, _ = move
        length = math.dist(pos, q)
        a = math.atan2(q[1] - pos[1], q[0] - pos[0]) % math.tau
        k = int(round(a / math.radians(1))) % 360
        assert abs(math.remainder(a - obs.angles[k], math.tau)) < 1e-9     # along ray k
        assert length <= obs.ranges[k] - s + 1e-9                          # short of its reading
        assert not world.collides(pos, q)
        assert math.dist(q, sp.point) >= s - 1e-9                           # not onto the edge
        # clear of the real obstacle (measured worst case over 6,000 moves: s + 0.02 m)
        assert shape.exterior.distance(shapely.Point(q)) >= s - 0.005
        if bounded:
            assert shapely.box(-15, -15, 15, 15).exterior.distance(shapely.Point(q)) >= s - 0.005


def test_the_move_goes_past_the_corner_on_its_free_side():
    world = PolygonWorld([((3.0, -1.0), (5.0, -1.0), (5.0, 1.0), (3.0, 1.0))],
                         bounds=((-20.0, -20.0), (20.0, 20.0)))
    obs = observe(world, (0.0, 0.0))
    top = sudden_points(obs, 0.6)[0]
    q, beside = approach(obs, top, 0.3, 0.05, seen_surface(obs, 0.6))
    assert beside
    assert q[1] > 1.0 + 0.2 and q[0] > 3.0 - 0.1       # above the top face, level with the corner


# --- steps 1, 3, 4, 5 on hand-made observations -----------------------------------------

def wall_ahead():
    """A near arc across the goal bearing, 3 m away, rays 340..359 and 0..30."""
    r = [UNLIMITED_RANGE] * 360
    for i in list(range(340, 360)) + list(range(0, 31)):
        r[i] = 3.0
    return ring(r, goal=(10.0, 0.0), goal_range=3.0)


def test_step_3_the_first_output_point_is_the_first_in_the_scan():
    obs = wall_ahead()
    sps = {sp.ray: sp for sp in sudden_points(obs, 0.6)}
    assert set(sps) == {30, 340}
    goal = (10.0, 0.0)
    assert math.dist(sps[340].point, goal) < math.dist(sps[30].point, goal)   # 340 is nearer
    for scan, first in (("ccw", 30), ("cw", 340)):
        p = PointBug(scan=scan)
        p.reset((0.0, 0.0), goal)
        p.act(obs)
        assert p.current[0] == sps[first].point
        assert p.events[0].kind == "sudden"


def test_step_4_later_output_points_are_the_nearest_to_the_target():
    obs = wall_ahead()
    sps = {sp.ray: sp for sp in sudden_points(obs, 0.6)}
    for choice, chosen in (("nearest", 340), ("first", 30)):
        p = PointBug(choice=choice)
        p.reset((0.0, 0.0), (10.0, 0.0))
        p.visited = [((-50.0, -50.0), 1.0)]       # as if an earlier output point lay far away
        p.act(obs)
        assert p.current[0] == sps[chosen].point, choice


def test_step_5_a_sudden_point_chosen_again_proves_nothing():
    """The rule fires: the standoff halves and the robot chooses afresh; at the least, gave_up."""
    obs = wall_ahead()
    near = [sp for sp in sudden_points(obs, 0.6) if sp.ray == 340][0]
    p = PointBug()
    p.reset((0.0, 0.0), (10.0, 0.0))
    p.visited = [((near.point[0] + 0.2, near.point[1]), 5.0)]   # seen before, 0.2 m off
    a = p.act(obs)
    assert not a.unreachable and not a.gave_up and a.target is not None
    assert p.standoff == 0.15 and p.events[0].kind == "standoff"
    assert "revisited" in p.events[0].note and p.events[0].note.startswith("step 5:")
    p.reset((0.0, 0.0), (10.0, 0.0))
    assert p.standoff == 0.3
    p.standoff = 0.3 / 16
    p.visited = [((near.point[0] + 0.01, near.point[1]), 5.0)]
    a = p.act(obs)
    assert a.gave_up and "revisited" in a.reason and "proves nothing" in a.reason


def test_step_5_unreachable_only_inside_a_closed_surface():
    n = 360
    angles = np.arange(n) * (2 * math.pi / n)
    ring = Observation(position=(0.0, 0.0), goal=(10.0, 0.0), angles=angles,
                       ranges=np.full(n, 0.5), max_range=1.0, goal_range=0.5, time=0.0, step=0)
    assert enclosed(ring)
    p = PointBug()
    p.reset((0.0, 0.0), (10.0, 0.0))
    a = p.act(ring)
    assert a.unreachable and "closed surface" in a.reason
    gap = ring.ranges.copy()
    gap[100:103] = 1.0                                    # a way out between two rays
    assert not enclosed(Observation(position=(0.0, 0.0), goal=(10.0, 0.0), angles=angles,
                                    ranges=gap, max_range=1.0, goal_range=0.5, time=0.0,
                                    step=0))


def test_a_move_stopped_short_goes_on_to_the_same_sudden_point_if_it_is_nearer():
    obs = wall_ahead()
    far = [sp for sp in sudden_points(obs, 0.6) if sp.ray == 30][0]     # not the nearest
    for arrived, seen_at, again in ((False, 3.5, True), (False, 3.0, False), (True, 3.5, False)):
        p = PointBug()
        p.reset((0.0, 0.0), (10.0, 0.0))
        p.visited = [((-50.0, -50.0), 1.0)]
        p.current, p.arrived = (far.point, seen_at), arrived
        a = p.act(obs)
        assert not a.unreachable
        # going on to it (a further leg) or, by step 4, to the nearest one (ray 340)
        assert (p.current[0] == far.point) is again, (arrived, seen_at)
        assert (len(p.visited) == 1) is again          # a further leg: nothing newly visited


def test_step_1_goes_straight_to_a_visible_target():
    scen = Scenario(name="open", start=(0.0, 0.0), goal=(10.0, 0.0), obstacles=())
    limited, unlimited = run(scen), run(scen, unlimited=True)
    assert limited.status is unlimited.status is nspmr.Status.REACHED
    assert limited.path_length == pytest.approx(10.0) == unlimited.path_length
    assert unlimited.steps == 1
    assert limited.steps == 14      # 13 moves of d - s = 0.7 m on the target ray, then the goal


def test_the_two_range_settings():
    scen = nspmr.load_scenario("paper-1")
    assert run(scen).sensor == SensorConfig(360, 1.0)                  # the scenario's d
    assert run(scen, unlimited=True).sensor == SensorConfig(360, UNLIMITED_RANGE)
    assert PointBug(sensor_range=0.2).sensor().range == pytest.approx(0.8)   # 2 s + step
    for bad in ({"scan": "up"}, {"choice": "best"}, {"standoff": 0.0}):
        with pytest.raises(ValueError):
            PointBug(**bad)


# --- whole runs -------------------------------------------------------------------------

@pytest.mark.parametrize("unlimited", [False, True])
def test_paper1_is_reached_near_the_optimum(unlimited):
    scen = nspmr.load_scenario("paper-1")
    r = run(scen, unlimited=unlimited)
    assert r.status is nspmr.Status.REACHED
    optimum = shortest_path(scen).length                     # 36.32 m
    assert optimum < r.path_length < 1.15 * optimum          # 38.38 m (d = 1 m), 41.12 m
    assert r.path_length < 45.60                             # Bug2 on paper-1 (README)


def test_paper1_unlimited_first_goes_round_ob1s_top_left_corner():
    r = run(nspmr.load_scenario("paper-1"), unlimited=True)
    sudden = [e for e in r.events if e.kind == "sudden"]
    assert len(sudden) == 2 == r.steps - 1
    assert "(5.80, 9.65)" in sudden[0].note                  # OB1's corner (5.8, 9.8), 1 ray off
    assert "(20.13, 12.00)" in sudden[1].note                # OB3's corner (20.2, 12)


@pytest.mark.parametrize("unlimited", [False, True])
@pytest.mark.parametrize("size", [3.0, 4.0, 6.5])
def test_walled_goal_gives_up_on_step_5(unlimited, size):
    """Outside the walls no scan shows a closed surface round the robot: step 5 proves nothing."""
    r = run(walled_goal(size=size), unlimited=unlimited)
    assert r.status is nspmr.Status.GAVE_UP
    assert "revisited" in r.message and "proves nothing" in r.message
    assert sum(e.kind == "standoff" for e in r.events) == 4


# measured outcomes on the built-in worlds (see the report): PointBug is not complete, and
# its step 5 proves nothing outside a closed surface (gave_up)
BUILTIN = {
    ("paper-1", False): "reached", ("paper-1", True): "reached",
    ("triangles", False): "reached", ("triangles", True): "reached",
    ("u-cup", False): "gave_up", ("u-cup", True): "reached",
    ("cup-row", False): "gave_up", ("cup-row", True): "reached",
    ("spiral", False): "gave_up", ("spiral", True): "gave_up",
    ("maze", False): "gave_up", ("maze", True): "gave_up",
    ("walled-goal", False): "gave_up", ("walled-goal", True): "gave_up",
}


@pytest.mark.parametrize("name, unlimited", list(BUILTIN), ids=lambda v: str(v))
def test_builtin_worlds_end_cleanly_as_measured(name, unlimited):
    r = run(nspmr.load_scenario(name), unlimited=unlimited)
    assert r.status.value == BUILTIN[(name, unlimited)], r.message


TRAPS = seeded_traps(2024, cups=4, rows=3)


@pytest.mark.parametrize("unlimited", [False, True])
@pytest.mark.parametrize("scen", TRAPS, ids=[s.name for s in TRAPS])
def test_seeded_traps_end_cleanly(scen, unlimited):
    r = run(scen, unlimited=unlimited)
    if scen.name.startswith("u-cup") and unlimited:
        # with an unlimited range the cup's rims are sudden points: it goes round them
        assert r.status is nspmr.Status.REACHED, r.message


def test_clutter_is_mostly_reached_with_an_unlimited_range():
    """Seeded clutter: measured 40/40 reached unlimited and 35/40 with d = 1 m."""
    reached = {False: 0, True: 0}
    for seed in range(20):
        for scen in (random_polygons(30, seed=seed, density=0.18), triangles(20, seed=seed)):
            for unlimited in (False, True):
                reached[unlimited] += run(scen, unlimited=unlimited).reached
    assert reached[True] >= 38
    assert reached[False] >= 30


@settings(max_examples=25)
@given(st.integers(0, 10_000), st.sampled_from(["random", "triangles", "open"]),
       st.booleans(), st.sampled_from(["ccw", "cw"]), st.sampled_from(["nearest", "first"]),
       st.sampled_from([0.2, 0.3, 0.5]), st.sampled_from([0.5, 1.0, 3.0]))
def test_every_run_ends_in_reached_or_unreachable_without_collision(
        seed, kind, unlimited, scan, choice, standoff, d):
    if kind == "triangles":
        scen = triangles(20, seed=seed)
    else:
        scen = random_polygons(30, seed=seed, density=0.18, bounded=kind == "random")
    p = PointBug(step=scen.robot.step, sensor_range=d, unlimited=unlimited, scan=scan,
                 choice=choice, standoff=standoff)
    r = nspmr.simulate(scen, p, sensor_range=d)      # the instance's range, said to the run
    assert r.status in CLEAN, r.message
    assert_collision_free(scen, r)
    if r.status is nspmr.Status.UNREACHABLE:
        assert r.message.startswith("step 5:")
