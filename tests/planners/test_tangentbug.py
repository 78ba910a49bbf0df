"""TangentBug: the local tangent graph, its moves, and runs in worlds nobody tuned for."""

import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import (  # noqa: E402
    DEV,
    assert_collision_free,
    reachable_with_clearance,
    requires_movingai,
    seeded_traps,
)
from nspmr.core.observation import Observation, SensorConfig
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners.bug.boundary import free_clearance, goal_step
from nspmr.planners.bug.tangentbug import (
    TangentBug,
    aimed,
    continuity_labels,
    free_lengths,
    ltg_nodes,
    range_breaks,
)
from nspmr.scenarios.generate import maze, random_polygons, spiral, u_cup, walled_goal
from nspmr.sim.sensing import RangeSensor

S = 0.3                      # the default standoff
GAP, LINE = 2 * S, 0.5 * S   # what the planner passes to ltg_nodes by default


def tangentbug(scen, sensor_range=None, **options):
    r = sensor_range if sensor_range is not None else scen.sensor_range
    return TangentBug(step=scen.robot.step, sensor_range=r, **options)


def run(scen, sensor_range=None, **options):
    scen = scen.with_overrides(sensor_range=sensor_range)
    return scen, nspmr.simulate(scen, tangentbug(scen, **options))


# ---------------------------------------------------------------- hand-made scans

def scan(position, segments, max_range, rays=360, goal=(100.0, 0.0)):
    """An observation cast by hand against line segments (not the package's world)."""
    angles = SensorConfig(rays, max_range).angles()
    x, y = position
    ranges = np.full(rays, float(max_range))
    for (ax, ay), (bx, by) in segments:
        ex, ey = bx - ax, by - ay
        ux, uy = np.cos(angles), np.sin(angles)
        den = ux * ey - uy * ex
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((ax - x) * ey - (ay - y) * ex) / den        # along the ray
            u = ((ax - x) * uy - (ay - y) * ux) / den        # along the segment
        ok = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        ranges = np.where(ok, np.minimum(ranges, t), ranges)
    ranges = np.minimum(ranges, max_range)
    return Observation(position=position, goal=goal, angles=angles, ranges=ranges,
                       max_range=float(max_range), goal_range=float(max_range), time=0.0, step=0)


def node_set(obs):
    return {(n.ray, n.side) for n in ltg_nodes(obs, GAP, LINE)}


def test_a_wall_in_view_has_one_node_at_each_end():
    obs = scan((0.0, 0.0), [((2.0, -1.0), (2.0, 1.0))], 5.0)
    # the wall spans +-26.57 degrees: rays 334..359 and 0..26 hit it
    assert node_set(obs) == {(26, +1), (334, -1)}
    top = next(n for n in ltg_nodes(obs, GAP, LINE) if n.side > 0)
    assert top.point[0] == pytest.approx(2.0)
    assert 0.95 < top.point[1] <= 1.0


def test_an_occluding_obstacle_gives_nodes_at_its_own_ends_only():
    near = ((1.0, 0.0), (1.0, 0.5))
    far = ((3.0, -2.0), (3.0, 2.0))
    obs = scan((0.0, 0.0), [near, far], 5.0)
    nodes = {(n.ray, n.side): n.point for n in ltg_nodes(obs, GAP, LINE)}
    # the near wall's two ends (free beyond each, on the far wall's side), and the far
    # wall's two ends; the far wall's points next to the near wall are occluded, not nodes
    assert set(nodes) == {(26, +1), (0, -1), (33, +1), (327, -1)}
    assert nodes[(26, +1)][0] == pytest.approx(1.0)
    assert nodes[(0, -1)] == pytest.approx((1.0, 0.0))
    assert nodes[(33, +1)][0] == pytest.approx(3.0)


def test_a_wall_seen_at_a_grazing_angle_is_one_interval():
    # at long range its hits spread far apart: the gap test alone would cut it
    obs = scan((0.0, 0.0), [((0.5, 0.5), (20.0, 0.5))], 25.0)
    hit = obs.ranges < obs.max_range
    px, py = obs.ranges * np.cos(obs.angles), obs.ranges * np.sin(obs.angles)
    spread = np.hypot(np.diff(px[hit]), np.diff(py[hit]))
    assert spread.max() > 2.0 > GAP
    assert node_set(obs) == {(2, -1), (45, +1)}               # its far and near ends
    labels = continuity_labels(obs, range_breaks(obs, GAP, LINE))
    assert len(set(labels[hit])) == 1


def test_a_ray_that_passes_a_corner_is_a_discontinuity_even_near_the_faces_line():
    # the robot is just below a wall's face y = 0 that ends at x = 3; the ray that
    # passes under the corner meets a wall at x = 4.5 close to the face's line
    face = ((-5.0, 0.0), (3.0, 0.0))
    far = ((4.5, -5.0), (4.5, 5.0))
    obs = scan((0.0, -0.31), [face, far], 10.0)
    corner = [n for n in ltg_nodes(obs, GAP, LINE) if abs(n.point[0] - 3.0) < 0.2]
    assert len(corner) == 1 and corner[0].side == -1          # free space clockwise of it
    assert corner[0].point[1] == pytest.approx(0.0)


def test_an_enclosure_has_no_nodes():
    poly = [(3 * math.cos(a), 3 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 41)]
    obs = scan((0.5, 0.2), list(zip(poly, poly[1:])), 10.0)
    assert (obs.ranges < obs.max_range).all()
    assert node_set(obs) == set()
    labels = continuity_labels(obs, range_breaks(obs, GAP, LINE))
    assert set(labels) == {0}


def test_a_pole_seen_by_one_ray_has_a_node_on_each_side():
    obs = scan((0.0, 0.0), [((2.0, 1.66), (2.0, 1.70))], 5.0)
    ray = int(np.argmin(obs.ranges))
    assert (obs.ranges < obs.max_range).sum() == 1 and ray == 40   # at 40.0 degrees
    assert node_set(obs) == {(ray, +1), (ray, -1)}


def test_two_separate_obstacles_are_two_intervals():
    obs = scan((0.0, 0.0), [((2.0, -1.0), (2.0, 1.0)), ((-2.0, -1.0), (-2.0, 1.0))], 5.0)
    labels = continuity_labels(obs, range_breaks(obs, GAP, LINE))
    assert labels[0] != labels[180] and labels[0] >= 0 and labels[180] >= 0
    assert labels[90] == -1 and labels[270] == -1


@settings(max_examples=60)
@given(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.integers(0, 359),
       st.lists(st.tuples(st.floats(-4, 4), st.floats(-4, 4), st.floats(-4, 4), st.floats(-4, 4)),
                min_size=1, max_size=5))
def test_free_lengths_is_the_bumper_of_goal_step(x, y, k, segs):
    """The free disk and the moves along rays use one rule: the shared bumper."""
    obs = scan((x, y), [((a, b), (c, d)) for a, b, c, d in segs], 3.0)
    step, inner = 0.2, free_clearance(S, 0.15)
    a, r = float(obs.angles[k]), float(obs.ranges[k])
    q = goal_step(aimed(obs, a, r), step, S, inner)
    base = r - S if r < obs.max_range else obs.max_range - S
    length = float(free_lengths(obs, np.array([a]), np.array([base]), S, inner)[0])
    if length < 0.25 * step - 1e-9:
        assert q is None
    elif length > 0.25 * step + 1e-9:
        assert q is not None
        assert math.hypot(q[0] - x, q[1] - y) == pytest.approx(min(step, length), abs=1e-9)
        # and the step runs along ray k, shorter than its reading
        assert math.atan2(q[1] - y, q[0] - x) % math.tau == pytest.approx(a, abs=1e-9)
        assert math.hypot(q[0] - x, q[1] - y) < r


# ---------------------------------------------------------------- the planner's decisions

def test_the_sensor_is_a_ring_of_360_rays_at_the_scenario_range():
    assert TangentBug(sensor_range=1.0).sensor() == SensorConfig(360, 1.0)
    assert TangentBug(sensor_range=25.0).sensor() == SensorConfig(360, 25.0)
    # never shorter than what the shared follower needs: two standoffs and a step
    assert TangentBug(sensor_range=0.5).sensor() == SensorConfig(360, 0.8)
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, tangentbug(scen, 10.0), sensor_range=10.0)
    assert r.sensor == SensorConfig(360, 10.0)


def test_following_continues_the_motion_towards_the_pursued_node():
    p = TangentBug()
    p.pursued_aim = (5.0, 0.1)                 # heading east
    assert p.following_side((0.0, 0.0), math.pi / 2) == "right"   # obstacle north: on the left
    assert p.following_side((0.0, 0.0), -math.pi / 2) == "left"   # obstacle south: on the right
    p.pursued_aim = None
    assert p.following_side((0.0, 0.0), math.pi / 2) == p.turn


def test_in_a_cup_the_robot_switches_at_the_back_wall_and_leaves_beyond_it():
    scen, r = run(nspmr.load_scenario("u-cup"), 1.0)
    assert r.status is nspmr.Status.REACHED
    hits = [e for e in r.events if e.kind == "hit"]
    leaves = [e for e in r.events if e.kind == "leave"]
    assert len(hits) == len(leaves) == 1
    assert "h increased" in hits[0].note                       # step 2: a local minimum
    assert 7.5 < hits[0].position[0] < 9.0 and abs(hits[0].position[1]) < 0.5
    # d_reach < d_followed only once the robot sees past the back wall (x = 9.5)
    assert leaves[0].position[0] > 9.5
    assert_collision_free(scen, r)


def test_d_followed_counts_what_the_followed_obstacle_already_shows():
    """In a cup's corner the back wall's middle is nearer the goal than the robot, and it is
    in front of the obstacle being followed: it is no reason to leave."""
    scen = nspmr.load_scenario("u-cup").with_overrides(sensor_range=10.0)
    p = tangentbug(scen)
    p.reset(scen.start, scen.goal)
    pos = (8.5, 3.2)                               # inside, near the back wall's upper corner
    obs = RangeSensor(p.sensor()).observe(scen.world(), pos, scen.goal)
    dist, _, _, followed, front = p.free_disk(obs, math.inf)
    assert dist.min() < obs.goal_distance - 0.5    # the robot's own d would say "leave"
    assert followed[int(np.argmin(dist))]
    p._begin_boundary(obs, None, "test")
    assert p._leave_test(obs) is False
    assert p.d_followed == pytest.approx(front[followed].min())
    assert p.d_followed < dist.min() + p.leave_margin


def test_a_goal_in_a_closed_room_is_unreachable_after_one_loop():
    for size in (2.5, 6.5):
        for d in (1.0, 10.0):
            scen, r = run(walled_goal(size=size), d)
            assert r.status is nspmr.Status.UNREACHABLE, (size, d)
            assert "step 4" in r.message
            assert_collision_free(scen, r)


def test_each_leave_lowers_the_record():
    """Termination: D falls by more than a quarter pitch at every leave."""
    for scen, d in ((nspmr.load_scenario("cup-row"), 1.0), (spiral(turns=2, corridor=1.8), 1.0),
                    (maze(4, 4, cell=2.0, seed=2), 10.0)):
        scen = scen.with_overrides(sensor_range=d)
        p = tangentbug(scen)
        records = []
        original = p._leave_test

        def leave_test(obs, original=original, p=p, records=records):
            left = original(obs)
            if left:
                records.append(p.record)
            return left
        p._leave_test = leave_test
        r = nspmr.simulate(scen, p)
        assert r.status is nspmr.Status.REACHED
        assert len(records) >= 2
        assert all(b < a - 0.5 * p.leave_margin for a, b in zip(records, records[1:]))


@requires_movingai
def test_the_robot_follows_the_blocking_obstacle_not_the_pursued_nodes():
    """Step 3: the obstacle followed is the one that blocks [x, T].  In room-32-32-4 row 5
    the robot stops under a wall (y = 11) that blocks the goal, pursuing the corner of a
    cross below it (y = 10) across a 1 m corridor; following the cross instead, it went
    once round it and answered 'unreachable'."""
    scen = nspmr.load_scenario(os.path.join(DEV, "room-32-32-4.map"),
                               scen=os.path.join(DEV, "room-32-32-4-even-10.scen"), row=5)
    p = tangentbug(scen)
    starts = []
    original = p._begin_boundary

    def begin(obs, pursued, reason, aim=None):
        original(obs, pursued, reason, aim)
        k = p.approach_ray
        starts.append((obs, pursued, p.blocking_ray(obs), k))
    p._begin_boundary = begin
    r = nspmr.simulate(scen, p)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    obs, pursued, blocking, k = starts[0]
    assert pursued is not None and pursued.node.point[1] == pytest.approx(10.0)   # the cross
    assert blocking == k                         # approached: the blocking obstacle
    x, y = obs.position
    a, d = float(obs.angles[k]), float(obs.ranges[k])
    assert y + d * math.sin(a) == pytest.approx(11.0, abs=1e-6)               # the wall
    # one episode: the follower starts beside the wall, with it on its left, heading east
    # (towards V), and leaves through the gap at its end
    assert len(starts) == 1
    assert p.follower.anchor[1] == pytest.approx(11.0 - S, abs=0.02)
    assert p.follow_turn == "right"


def test_a_robot_squeezed_into_a_gap_backs_off_and_follows():
    # motion to goal can enter a gap of about 2 s that no lattice point of the follower
    # clears: the follower begins on an isolated point; the robot retraces a move
    scen = random_polygons(37, seed=804697, density=0.129351029971791)
    scen, r = run(scen, 2.0, turn="right")
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)


def test_both_fixed_sides_escape_the_cup():
    for turn in ("left", "right"):
        scen, r = run(u_cup(), 1.0, turn=turn, choose_side=False)
        assert r.status is nspmr.Status.REACHED
        assert_collision_free(scen, r)


def check_moves(scen, planner):
    """Run and check that every move is along a ray (or the goal ray), shorter than its
    reading, or retraces a move already made."""
    made = set()
    original = planner.act
    n = planner.sensor().rays
    spacing = 2 * math.pi / n
    kinds = {"ray": 0, "goal ray": 0, "retrace": 0}

    def act(obs):
        action = original(obs)
        if action.target is None:
            return action
        (x, y), (qx, qy) = obs.position, action.target
        length = math.hypot(qx - x, qy - y)
        a = math.atan2(qy - y, qx - x) % (2 * math.pi)
        k = int(round(a / spacing)) % n
        if abs((a - k * spacing + math.pi) % (2 * math.pi) - math.pi) < 1e-7:
            assert length < obs.ranges[k], (obs.position, action.target)
            kinds["ray"] += 1
        elif abs((a - obs.goal_bearing + math.pi) % (2 * math.pi) - math.pi) < 1e-7:
            assert length < obs.goal_range or (length == pytest.approx(obs.goal_distance)
                                               and obs.goal_range > obs.goal_distance)
            kinds["goal ray"] += 1
        else:
            assert ((qx, qy), (x, y)) in made, (obs.position, action.target)
            kinds["retrace"] += 1
        made.add(((x, y), (qx, qy)))
        return action
    planner.act = act
    return nspmr.simulate(scen, planner), kinds


@pytest.mark.parametrize("scen, d", [(nspmr.load_scenario("paper-1"), 10.0),
                                     (nspmr.load_scenario("u-cup"), 1.0),
                                     (nspmr.load_scenario("cup-row"), 10.0),
                                     (maze(4, 4, cell=2.0, seed=4), 10.0)],
                         ids=["paper-1-10", "u-cup-1", "cup-row-10", "maze-4x4-s4-10"])
def test_every_move_runs_along_a_ray_shorter_than_its_reading(scen, d):
    scen = scen.with_overrides(sensor_range=d)
    r, kinds = check_moves(scen, tangentbug(scen))
    assert r.status is nspmr.Status.REACHED
    assert kinds["ray"] > 0 and kinds["goal ray"] > 0
    assert_collision_free(scen, r)


def min_clearance(scen, trajectory):
    blocked = shapely.unary_union([shapely.Polygon(p) for p in scen.obstacles])
    if scen.bounds is not None:
        (x0, y0), (x1, y1) = scen.bounds
        blocked = blocked.union(shapely.box(x0, y0, x1, y1).exterior)
    return shapely.LineString(trajectory).distance(blocked)


def assert_keeps_standoff(scen, r):
    # s less a third of a pitch is what the bumper and the follower allow (less the
    # sampling of the ring); the last move onto the goal only needs the goal ray
    assert min_clearance(scen, r.trajectory[:-1]) >= free_clearance(S, 0.15) - 0.02


# ---------------------------------------------------------------- runs

@pytest.mark.parametrize("d", [1.0, 5.0, 10.0])
def test_paper1_is_reached_near_the_optimum_and_shorter_than_bug2(d):
    scen = nspmr.load_scenario("paper-1")
    best = shortest_path(scen).length
    bug2 = nspmr.simulate(scen, "bug2").path_length
    scen, r = run(scen, d)
    assert r.status is nspmr.Status.REACHED
    assert r.path_length <= 1.10 * best
    assert r.path_length < bug2
    assert_collision_free(scen, r)
    assert_keeps_standoff(scen, r)


@pytest.mark.parametrize("name", ["u-cup", "cup-row", "spiral", "maze", "triangles"])
@pytest.mark.parametrize("d", [1.0, 10.0])
def test_builtin_traps_are_reached_keeping_the_standoff(name, d):
    scen, r = run(nspmr.load_scenario(name), d)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    assert_keeps_standoff(scen, r)


def test_a_long_range_shortens_the_way_out_of_cups():
    for scen in (nspmr.load_scenario("u-cup"), nspmr.load_scenario("cup-row")):
        bug2 = nspmr.simulate(scen, "bug2").path_length
        _, short = run(scen, 1.0)
        _, long = run(scen, 10.0)
        assert long.path_length < short.path_length < bug2


TRAPS = seeded_traps(99, cups=3, rows=2)


@pytest.mark.parametrize("d", [1.0, 10.0])
@pytest.mark.parametrize("scen", TRAPS, ids=[s.name for s in TRAPS])
def test_seeded_traps_are_reached(scen, d):
    assert reachable_with_clearance(scen, 0.5)
    scen, r = run(scen, d)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)


@settings(max_examples=12)
@given(st.integers(1, 10**6), st.integers(5, 30), st.floats(0.05, 0.2),
       st.sampled_from([1.0, 10.0]), st.booleans())
def test_random_clutter_ends_in_a_verdict_and_reaches_every_wide_way(seed, n, density, d, bounded):
    scen = random_polygons(n, density=density, seed=seed, bounded=bounded)
    scen, r = run(scen, d)
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE), r.message
    assert_collision_free(scen, r)
    if reachable_with_clearance(scen, 0.5):
        assert r.status is nspmr.Status.REACHED, r.message
