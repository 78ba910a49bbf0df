"""Bug1, Bug2 and the shared boundary following."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free
from nspmr.core.observation import SensorConfig
from nspmr.planners.bug.boundary import BoundaryFollower, free_clearance, goal_step
from nspmr.scenarios.generate import u_cup, walled_goal
from nspmr.scenarios.spec import Scenario
from nspmr.sim.sensing import RangeSensor
from nspmr.world import PolygonWorld


def test_bug2_on_paper1_is_within_ten_percent_of_the_paper():
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, "bug2")
    assert r.status is nspmr.Status.REACHED
    assert abs(r.path_length - 45.71) <= 0.10 * 45.71
    assert_collision_free(scen, r)


def test_bug1_on_paper1_circles_each_obstacle_it_hits():
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, "bug1")
    assert r.status is nspmr.Status.REACHED
    hits = [e for e in r.events if e.kind == "hit"]
    leaves = [e for e in r.events if e.kind == "leave"]
    assert len(hits) == len(leaves) == 3        # OB1, the corner of OB2, OB3 (see README)
    # a full lap of each: longer than the optimum plus the three perimeters
    perimeters = 2 * (1.7 + 8.8) + 2 * (12.5 + 2.8) + 2 * (1.3 + 10.0)
    assert r.path_length > 36.32 + perimeters
    assert_collision_free(scen, r)


def test_bug2_leaves_on_the_m_line_nearer_the_goal_than_it_hit():
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, "bug2")
    goal = np.array(scen.goal)
    events = [e for e in r.events if e.kind in ("hit", "leave")]
    for hit, leave in zip(events[::2], events[1::2]):
        assert hit.kind == "hit" and leave.kind == "leave"
        x, y = leave.position
        assert abs(x - y) / math.sqrt(2) <= 0.15 * math.sqrt(2) + 1e-9   # m-line: y = x
        assert np.linalg.norm(goal - leave.position) < np.linalg.norm(goal - hit.position)


def test_bug1_leaves_at_the_loops_closest_point():
    scen = u_cup()
    r = nspmr.simulate(scen, "bug1")
    assert r.status is nspmr.Status.REACHED
    hit = next(i for i, p in enumerate(r.trajectory) if p == next(
        e for e in r.events if e.kind == "hit").position)
    leave = next(e for e in r.events if e.kind == "leave")
    loop = r.trajectory[hit:leave.step + 1]
    goal = np.array(scen.goal)
    closest = min(np.linalg.norm(goal - np.array(p)) for p in loop)
    assert np.linalg.norm(goal - leave.position) == pytest.approx(closest)


@pytest.mark.parametrize("planner, reason", [("bug1", "step 4"), ("bug2", "step 3")])
@pytest.mark.parametrize("size", [3.0, 4.0, 6.5])
def test_walled_goal_is_unreachable(planner, reason, size):
    scen = walled_goal(size=size)
    r = nspmr.simulate(scen, planner)
    assert r.status is nspmr.Status.UNREACHABLE
    assert reason in r.message
    assert_collision_free(scen, r)


@pytest.mark.parametrize("planner", ["bug1", "bug2"])
@pytest.mark.parametrize("turn", ["left", "right"])
def test_both_turning_sides_escape_the_cup(planner, turn):
    scen = u_cup()
    r = nspmr.simulate(scen, planner, turn=turn)
    assert r.status is nspmr.Status.REACHED
    assert_collision_free(scen, r)


def test_goal_beside_a_wall_is_reached():
    scen = Scenario(name="goal-by-wall", start=(0.0, 0.0), goal=(5.0, 0.9),
                    obstacles=(((3.0, 1.0), (7.0, 1.0), (7.0, 2.0), (3.0, 2.0)),))
    for planner in ("bug1", "bug2"):
        r = nspmr.simulate(scen, planner)
        assert r.status is nspmr.Status.REACHED, planner


def observation(world, position, goal, rays=72, rng=1.0):
    return RangeSensor(SensorConfig(rays, rng)).observe(world, position, goal)


def test_goal_step_stops_a_standoff_short_of_a_wall():
    world = PolygonWorld([((2.0, -5.0), (3.0, -5.0), (3.0, 5.0), (2.0, 5.0))])
    obs = observation(world, (1.5, 0.0), (10.0, 0.0))
    q = goal_step(obs, 0.2, 0.3)
    assert q == pytest.approx((1.7, 0.0))
    assert goal_step(observation(world, (1.7, 0.0), (10.0, 0.0)), 0.2, 0.3) is None


def test_goal_step_keeps_the_standoff_from_a_wall_met_at_a_slant():
    world = PolygonWorld([((2.0, -5.0), (3.0, -5.0), (3.0, 5.0), (2.0, 5.0))])
    p = (0.0, 0.0)
    goal = (10.0, 6.0)
    for _ in range(50):
        q = goal_step(observation(world, p, goal), 0.2, 0.3)
        if q is None:
            break
        p = q
    # the bumper sees the wall at 72 sampled points, 5 degrees apart
    assert shapely.Point(p).distance(shapely.box(2.0, -5.0, 3.0, 5.0)) >= 0.3 - 0.003
    assert p[0] > 1.6


convex = st.builds(
    lambda cx, cy, r, n, phase: [(cx + r * math.cos(phase + 2 * math.pi * i / n),
                                  cy + r * math.sin(phase + 2 * math.pi * i / n))
                                 for i in range(n)],
    st.just(0.0), st.just(0.0), st.floats(0.2, 3.0), st.integers(3, 8), st.floats(0, math.tau))


@settings(max_examples=30)
@given(convex, st.sampled_from(["left", "right"]))
def test_follower_closes_a_loop_round_any_convex_obstacle(poly, turn):
    world = PolygonWorld([poly])
    shape = shapely.Polygon(poly)
    s, pitch = 0.3, 0.15
    # start a standoff away from the obstacle, as motion to goal would leave it
    far = (10.0, 0.0)
    start = (max(x for x, y in poly) + s + 1e-3, 0.0)
    while shape.exterior.distance(shapely.Point(start)) > s:   # in, as the bumper stops
        start = (start[0] - 1e-3, 0.0)
    f = BoundaryFollower(s, pitch, turn)
    f.begin(observation(world, start, far), math.pi)
    pos = start
    for _ in range(5000):
        q = f.propose(observation(world, pos, far))
        if q is None:
            break
        assert not world.collides(pos, q)
        pos = q
    assert f.closed_at is not None, "the contour trace never closed"
    # round the whole obstacle, at the standoff
    assert shapely.Polygon(f.path[f.closed_at:]).buffer(1e-9).contains(shape)
    clear = [shape.exterior.distance(shapely.Point(q)) for q in f.path[1:]]
    assert min(clear) >= free_clearance(s, pitch) - 0.02
    assert max(clear) <= s + pitch * math.sqrt(2) + 0.05


def test_bug_sensor_ring_must_hold_the_lattice_directions():
    with pytest.raises(ValueError, match="multiple of 8"):
        nspmr.simulate("paper-1", "bug2", rays=30)
    r = nspmr.simulate("paper-1", "bug2", rays=16)
    assert r.sensor.rays == 16


@settings(max_examples=20)
@given(st.integers(0, 10_000), st.sampled_from(["random", "triangles"]),
       st.sampled_from(["bug1", "bug2"]), st.sampled_from(["left", "right"]))
def test_bugs_reach_every_goal_with_room_to_spare(seed, kind, planner, turn):
    """Where a 0.5 m clearance path exists (standoff 0.3 m), Bug1 and Bug2 always arrive."""
    from helpers import reachable_with_clearance
    from nspmr.scenarios.generate import random_polygons, triangles

    scen = random_polygons(30, seed=seed, density=0.18) if kind == "random" \
        else triangles(20, seed=seed)
    r = nspmr.simulate(scen, planner, turn=turn)
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE)
    assert_collision_free(scen, r)
    if reachable_with_clearance(scen, 0.5):
        assert r.status is nspmr.Status.REACHED, r.message
