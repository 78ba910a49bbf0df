"""VisBug-21 (Lumelsky & Skewis 1990): the steps of Compute T_i, its decisions, and trap worlds."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free, random_traps, reachable_with_clearance
from nspmr.core.observation import SensorConfig
from nspmr.planners.bug.boundary import free_clearance
from nspmr.planners.bug.distbug import free_travel
from nspmr.planners.bug.visbug import BLOCKED, FREE, UNKNOWN, VisBug, _View
from nspmr.scenarios.generate import random_polygons, triangles, wall, walled_goal
from nspmr.scenarios.spec import Scenario
from nspmr.sim.sensing import RangeSensor
from nspmr.world import PolygonWorld

WALL = Scenario(name="wall", start=(0.0, 0.0), goal=(10.0, 0.0),
                obstacles=(((3.0, -2.0), (3.4, -2.0), (3.4, 2.0), (3.0, 2.0)),))
BOX = Scenario(name="box", start=(0.0, 0.0), goal=(5.0, 0.0),
               obstacles=(((2.0, -1.0), (3.0, -1.0), (3.0, 1.0), (2.0, 1.0)),))
_base = walled_goal(size=4.0)
# the goal walled in, with a bay on top of its box: Bug2 hugs the bay, VisBug cuts across
WALLED_BAY = Scenario(name="walled-bay", start=_base.start, goal=_base.goal,
                      obstacles=_base.obstacles + (wall((9.0, 2.0), (9.0, 4.5), 0.4),
                                                   wall((11.0, 2.0), (11.0, 4.5), 0.4)),
                      bounds=((-5.0, -7.0), (17.0, 9.0)))


def run(scen, sensor_range=None, **options):
    scen = scen.with_overrides(sensor_range=sensor_range)
    planner = VisBug(step=scen.robot.step, sensor_range=scen.sensor_range, **options)
    r = nspmr.simulate(scen, planner)
    assert_collision_free(scen, r)
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE), r.message
    return r, planner, scen


def bug2(scen, sensor_range=None):
    return nspmr.simulate(scen.with_overrides(sensor_range=sensor_range), "bug2")


def observe(scen, planner, p):
    return RangeSensor(planner.sensor()).observe(scen.world(), p, scen.goal)


def on_line(p, a, b, tol=1e-6):
    ax, ay = b[0] - a[0], b[1] - a[1]
    return abs(ax * (p[1] - a[1]) - ay * (p[0] - a[0])) / math.hypot(ax, ay) < tol


@pytest.mark.parametrize("sensor_range", [1.0, 5.0, 10.0])
def test_paper_1_is_no_longer_than_bug2(sensor_range):
    scen = nspmr.load_scenario("paper-1")
    r, _, _ = run(scen, sensor_range)
    assert r.status is nspmr.Status.REACHED
    assert r.path_length <= bug2(scen, sensor_range).path_length + 1e-9


def test_a_longer_range_shortens_the_path_on_paper_1():
    scen = nspmr.load_scenario("paper-1")
    lengths = [run(scen, d)[0].path_length for d in (1.0, 5.0)]
    assert lengths[1] < lengths[0] - 1.0


def test_step_1_goal_visible_goes_straight_to_the_goal():
    r, planner, scen = run(BOX, 5.0)
    assert r.status is nspmr.Status.REACHED
    leave = next(e for e in r.events if e.kind == "leave")
    assert "T visible" in leave.note
    obs = observe(scen, planner, leave.position)
    thr = free_clearance(planner.standoff, planner.pitch)
    assert free_travel(obs, planner.standoff, thr, planner.standoff + planner.step) \
        >= obs.goal_distance - 1e-9
    # the rest of the path is the straight line to the goal, with no further hit
    assert all(on_line(p, leave.position, scen.goal) for p in r.trajectory[leave.step:])
    assert [e.kind for e in r.events] == ["hit", "leave"]
    # with a 1 m range the goal is not visible from there: Bug2's way, or an m-line target
    r1, _, _ = run(BOX, 1.0)
    assert all("T visible" not in e.note for e in r1.events)


@pytest.mark.parametrize("sensor_range", [1.0, 5.0])
def test_step_3_goes_along_a_ray_to_the_m_line_nearer_the_goal(sensor_range):
    r, planner, scen = run(WALL, sensor_range)
    assert r.status is nspmr.Status.REACHED
    hit = next(e for e in r.events if e.kind == "hit")
    leave = next(e for e in r.events if e.kind == "leave")
    assert "m-line" in leave.note
    a, b = r.trajectory[leave.step], r.trajectory[leave.step + 1]
    # T_i is on the m-line, nearer the goal than H by a quarter pitch at least ...
    assert on_line(b, scen.start, scen.goal)
    assert math.dist(b, scen.goal) < math.dist(hit.position, scen.goal) - planner.pitch / 4
    # ... and the move runs along one of the ring's rays, short of its reading by s
    obs = observe(scen, planner, a)
    heading = math.atan2(b[1] - a[1], b[0] - a[0]) % (2 * math.pi)
    k = int(np.argmin(np.abs(np.angle(np.exp(1j * (obs.angles - heading))))))
    assert abs(np.angle(np.exp(1j * (obs.angles[k] - heading)))) < 1e-9
    assert math.dist(a, b) <= obs.ranges[k] - planner.standoff + 1e-9
    # from there it goes on along the m-line (step 2) to the goal
    assert all(on_line(p, scen.start, scen.goal) for p in r.trajectory[leave.step + 1:])
    # and the path is no longer than Bug2's, which walks down to the m-line
    assert r.path_length <= bug2(WALL, sensor_range).path_length + 1e-9


def test_step_3_target_must_let_the_robot_go_on():
    # the m-line points just past the hit point lie within the standoff of the wall: not
    # targets, so the first move off the hit point is a boundary move, not a leave
    r, planner, _ = run(WALL, 5.0)
    hit = next(e for e in r.events if e.kind == "hit")
    assert r.events[1].step > hit.step + 1
    assert len([e for e in r.events if e.kind == "hit"]) == 1


@pytest.mark.parametrize("sensor_range", [5.0, 10.0])
def test_step_4_boundary_shortcuts(sensor_range):
    scen = nspmr.load_scenario("u-cup")
    r, planner, scen = run(scen, sensor_range)
    assert r.status is nspmr.Status.REACHED
    cuts = [e for e in r.events if e.kind == "shortcut"]
    assert cuts and planner.stats()["boundary_shortcuts"] == len(cuts)
    for e in cuts:
        a, b = r.trajectory[e.step], r.trajectory[e.step + 1]
        dx, dy = b[0] - a[0], b[1] - a[1]
        # along one of the 8 lattice directions ...
        assert min(abs(dx), abs(dy)) < 1e-9 or abs(abs(dx) - abs(dy)) < 1e-9
        # ... longer than a lattice move, and shorter than the reading of its ray
        assert math.hypot(dx, dy) > planner.pitch * math.sqrt(2) + 1e-9
        obs = observe(scen, planner, a)
        k = int(round(math.atan2(dy, dx) / (math.pi / 4))) % 8
        assert obs.ranges[k * (len(obs.angles) // 8)] > math.hypot(dx, dy)
    plain = run(scen, sensor_range, lookahead=0)[0]
    assert not [e for e in plain.events if e.kind == "shortcut"]
    assert r.path_length < plain.path_length
    assert r.path_length < bug2(scen, sensor_range).path_length


@pytest.mark.parametrize("sensor_range", [1.0, 5.0, 10.0])
def test_loop_test_survives_the_shortcuts(sensor_range):
    """Unreachable: back at H_j, with the follower's state taken over at each T_i."""
    r, planner, scen = run(WALLED_BAY, sensor_range)
    assert r.status is nspmr.Status.UNREACHABLE
    assert "step 3" in r.message
    assert planner.stats()["boundary_shortcuts"] > 0
    hit = next(e for e in r.events if e.kind == "hit")
    assert math.dist(r.trajectory[-1], hit.position) < 1.5 * planner.pitch
    assert r.path_length < bug2(WALLED_BAY, sensor_range).path_length


@pytest.mark.parametrize("size", [2.5, 4.0, 6.5])
@pytest.mark.parametrize("sensor_range", [1.0, 5.0])
def test_walled_goal_is_unreachable(size, sensor_range):
    r, _, _ = run(walled_goal(size=size), sensor_range)
    assert r.status is nspmr.Status.UNREACHABLE and "step 3" in r.message


def test_a_broken_step_1_raises_the_bar():
    scen = BOX.with_overrides(sensor_range=5.0)
    planner = VisBug(step=0.2, sensor_range=5.0)
    planner.reset(scen.start, scen.goal)
    sensor = RangeSensor(planner.sensor())
    world = scen.world()
    planner._hit(sensor.observe(world, (1.7, 0.0), scen.goal))
    obs = sensor.observe(world, (3.05, 1.35), scen.goal)
    assert planner._goal_visible(obs) is not None         # step 1 holds here
    # say an obstacle the scan missed stopped the robot at 1.5 m from the goal
    planner._hit(sensor.observe(world, (3.5, 0.0), scen.goal))
    assert planner.visible_bar == pytest.approx(1.5 - planner.step)
    planner.mode = "follow"
    assert planner._goal_visible(obs) is None             # not from as far as before


def test_view_of_a_wall():
    world = PolygonWorld([((2.0, -5.0), (3.0, -5.0), (3.0, 5.0), (2.0, 5.0))])
    obs = RangeSensor(SensorConfig(112, 5.0)).observe(world, (0.0, 0.0), (10.0, 0.0))
    view = _View(obs, 0.3, 0.25)
    x = np.array([1.0, 1.8, 2.2, 2.5, 4.0, 0.0, 0.0, 1.0])
    y = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 4.9, -3.0, 3.0])
    v = view.verdicts(x, y)
    assert v[0] == FREE                     # in clear view
    assert v[1] == BLOCKED                  # 0.2 m from the wall
    assert v[2] == BLOCKED                  # inside it, near the surface seen
    assert v[3] == UNKNOWN                  # deeper inside: the scan cannot tell
    assert v[4] == UNKNOWN                  # behind it
    assert v[5] == UNKNOWN                  # at the range limit
    assert v[6] == FREE and v[7] == FREE


convex = st.builds(
    lambda cx, cy, r, n, phase: [(cx + r * math.cos(phase + 2 * math.pi * i / n),
                                  cy + r * math.sin(phase + 2 * math.pi * i / n))
                                 for i in range(n)],
    st.floats(-4, 4), st.floats(1.5, 4), st.floats(0.2, 1.5), st.integers(3, 7),
    st.floats(0, math.tau))


@settings(max_examples=30)
@given(st.lists(convex, min_size=1, max_size=3), st.sampled_from([1.0, 5.0]))
def test_view_verdicts_are_sound(polys, sensor_range):
    """A point the scan calls blocked is within the follower's threshold of an obstacle; one
    it calls free is that far from every obstacle, less what a corner between two rays can
    stand out by (at most the gap between neighbouring rays at that range, for corners of
    60 degrees or more, as these are)."""
    blocked = shapely.unary_union([shapely.Polygon(p) for p in polys])
    if blocked.distance(shapely.Point(0, 0)) < 0.35:
        return
    world = PolygonWorld(polys)
    planner = VisBug(sensor_range=sensor_range)
    obs = RangeSensor(planner.sensor()).observe(world, (0.0, 0.0), (10.0, 0.0))
    thr = free_clearance(planner.standoff, planner.pitch)
    view = _View(obs, planner.standoff, thr)
    g = np.arange(-sensor_range, sensor_range + 1e-9, 0.15)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    v = view.verdicts(x, y)
    true = shapely.distance(blocked, shapely.points(x, y))
    gap = np.hypot(x, y) * 2 * math.pi / len(obs.angles)
    assert (v == FREE).any()
    assert np.all(true[v == FREE] >= thr - gap[v == FREE] - 1e-9)
    assert np.all(true[v == BLOCKED] < thr + 1e-9)
    # nothing inside an obstacle is called free
    assert not np.any(shapely.contains_xy(blocked, x[v == FREE], y[v == FREE]))


def test_look_ahead_stays_in_view():
    scen = WALL.with_overrides(sensor_range=1.0)
    planner = VisBug(step=0.2, sensor_range=1.0)
    planner.reset(scen.start, scen.goal)
    sensor = RangeSensor(planner.sensor())
    world = scen.world()
    p = scen.start
    while planner.mode == "goal":                    # motion to goal until the hit point
        obs = sensor.observe(world, p, scen.goal)
        a = planner.act(obs)
        p = a.target
    obs = sensor.observe(world, p, scen.goal)
    view = _View(obs, planner.standoff, free_clearance(planner.standoff, planner.pitch))
    f = planner.follower
    before = (f.node, f.search_from, list(f.path), dict(f.known), dict(f._seen))
    known, nodes = planner._look_ahead(obs, view)
    assert len(nodes) > 3
    for n in nodes:
        q = f.point(n)
        assert math.dist(q, p) <= 1.0 - planner.standoff + 1e-9   # all in view
        assert known[n] is True
    # consecutive virtual nodes are lattice neighbours: a contour, not jumps
    assert all(max(abs(a[0] - b[0]), abs(a[1] - b[1])) == 1 for a, b in zip(nodes, nodes[1:]))
    # the virtual run did not touch the robot's own follower
    assert (f.node, f.search_from, f.path, f.known, f._seen) == before


def test_ring_is_dense_at_long_range():
    for d, rays in ((1.0, 72), (5.0, 112), (10.0, 216)):
        cfg = VisBug(sensor_range=d).sensor()
        assert cfg.rays == rays and cfg.range == d
        # neighbouring rays at most a standoff apart at the full range
        assert 2 * math.pi * d / cfg.rays <= 0.3 + 1e-12
    assert VisBug(sensor_range=5.0, rays=16).sensor().rays == 16
    with pytest.raises(ValueError, match="multiple of 8"):
        VisBug(rays=30)
    with pytest.raises(ValueError, match="lookahead"):
        VisBug(lookahead=-1)


TRAPS = random_traps(1990)


@pytest.mark.parametrize("scen", TRAPS, ids=[s.name for s in TRAPS])
def test_reaches_every_seeded_trap_goal(scen):
    assert reachable_with_clearance(scen, 0.5)
    r, _, _ = run(scen)
    assert r.status is nspmr.Status.REACHED, r.message


@pytest.mark.parametrize("scen", TRAPS[::3], ids=[s.name for s in TRAPS[::3]])
def test_reaches_seeded_trap_goals_at_5_m(scen):
    r, _, _ = run(scen, 5.0)
    assert r.status is nspmr.Status.REACHED, r.message


def test_right_turns_too():
    for scen in TRAPS[:3] + [nspmr.load_scenario("paper-1")]:
        r, _, _ = run(scen, turn="right")
        assert r.status is nspmr.Status.REACHED, (scen.name, r.message)


@settings(max_examples=12)
@given(st.integers(0, 10_000), st.sampled_from(["random", "triangles"]),
       st.sampled_from([1.0, 5.0]))
def test_reaches_every_goal_with_room_to_spare(seed, kind, sensor_range):
    scen = random_polygons(30, seed=seed, density=0.18) if kind == "random" \
        else triangles(20, seed=seed)
    r, _, _ = run(scen, sensor_range)
    if reachable_with_clearance(scen, 0.5):
        assert r.status is nspmr.Status.REACHED, r.message
