"""DistBug (Kamon & Rivlin 1997): its leaving conditions, its decisions, and trap worlds."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free, random_traps, reachable_with_clearance
from nspmr.planners.bug.boundary import free_clearance, goal_step
from nspmr.planners.bug.distbug import DistBug, free_travel
from nspmr.scenarios.generate import random_polygons, triangles, walled_goal
from nspmr.scenarios.spec import Scenario
from nspmr.sim.sensing import RangeSensor

# a wall across the start-goal line, the goal far beyond the sensor's range
WALL = Scenario(name="wall", start=(0.0, 0.0), goal=(10.0, 0.0),
                obstacles=(((3.0, -2.0), (3.4, -2.0), (3.4, 2.0), (3.0, 2.0)),))
# a box with the goal close behind it, within a 5 m range
BOX = Scenario(name="box", start=(0.0, 0.0), goal=(5.0, 0.0),
               obstacles=(((2.0, -1.0), (3.0, -1.0), (3.0, 1.0), (2.0, 1.0)),))


def run(scen, sensor_range=None, **options):
    scen = scen.with_overrides(sensor_range=sensor_range)
    planner = DistBug(step=scen.robot.step, sensor_range=scen.sensor_range, **options)
    r = nspmr.simulate(scen, planner)
    assert_collision_free(scen, r)
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE), r.message
    return r, planner, scen


_WORLDS = {}


def replay(scen, planner, r, i):
    """The observation the planner had at trajectory point i."""
    key = (id(scen), planner.sensor())
    if key not in _WORLDS:
        _WORLDS[key] = (scen, scen.world(), RangeSensor(planner.sensor()))
    _, world, sensor = _WORLDS[key]
    return sensor.observe(world, r.trajectory[i], scen.goal)


def conditions(planner, obs, d_min):
    """(2a, 2b) of the source at this observation, with this module's reading of F."""
    F = free_travel(obs, planner.standoff, free_clearance(planner.standoff, planner.pitch),
                    planner.standoff + planner.step)
    d = obs.goal_distance
    return d - F <= 0.0, d - F <= d_min - planner.Step


def check_leaves_follow_the_rule(scen, planner, r):
    """Between each hit and its leave, no leaving condition held; at the leave, one did."""
    events = [e for e in r.events if e.kind in ("hit", "leave")]
    assert events, "no hit point"
    checked = 0
    for hit, leave in zip(events, events[1:]):
        if hit.kind != "hit" or leave.kind != "leave":
            continue
        d_min = math.dist(hit.position, scen.goal)
        for i in range(hit.step + 1, leave.step + 1):
            obs = replay(scen, planner, r, i)
            d_min = min(d_min, obs.goal_distance)
            a, b = conditions(planner, obs, d_min)
            can_move = goal_step(obs, planner.step, planner.standoff,
                                 free_clearance(planner.standoff, planner.pitch)) is not None
            if i < leave.step:
                assert not ((a or b) and can_move), f"a leaving condition held at step {i}"
            else:
                assert (a or b) and can_move
                assert ("goal visible" in leave.note) == a
        checked += 1
    return checked


def test_range_leaving_condition_2b_on_a_wall():
    r, planner, scen = run(WALL, 1.0)
    assert r.status is nspmr.Status.REACHED
    leave = next(e for e in r.events if e.kind == "leave")
    assert "d - F <= d_min - Step" in leave.note
    assert check_leaves_follow_the_rule(scen, planner, r) == 1
    # the goal is 7 m away and the range 1 m: it was not visible when the robot left
    assert math.dist(leave.position, scen.goal) > 2.0


def test_goal_visible_condition_2a_comes_first():
    r, planner, scen = run(BOX, 5.0)
    assert r.status is nspmr.Status.REACHED
    leave = next(e for e in r.events if e.kind == "leave")
    assert "goal visible" in leave.note
    obs = replay(scen, planner, r, leave.step)
    assert obs.goal_range > obs.goal_distance        # the goal ray reaches the goal
    assert check_leaves_follow_the_rule(scen, planner, r) == 1
    # after a 2a leave the robot goes straight to the goal: no further hit
    assert [e.kind for e in r.events] == ["hit", "leave"]
    # with a 1 m range the goal is not visible there, and 2b decides instead
    r1, planner1, scen1 = run(BOX, 1.0)
    assert "d - F <= d_min - Step" in next(e for e in r1.events if e.kind == "leave").note


@pytest.mark.parametrize("name", ["paper-1", "u-cup", "cup-row", "maze"])
def test_every_leave_obeys_the_conditions(name):
    r, planner, scen = run(nspmr.load_scenario(name))
    assert r.status is nspmr.Status.REACHED
    assert check_leaves_follow_the_rule(scen, planner, r) >= 1


@pytest.mark.parametrize("size", [2.5, 4.0, 6.5])
@pytest.mark.parametrize("sensor_range", [1.0, 5.0])
def test_loop_back_at_the_hit_point_is_unreachable_2c(size, sensor_range):
    r, planner, scen = run(walled_goal(size=size), sensor_range)
    assert r.status is nspmr.Status.UNREACHABLE
    assert "step 2c" in r.message
    hit = next(e for e in r.events if e.kind == "hit")
    assert [e.kind for e in r.events] == ["hit"]        # no leaving condition held anywhere
    # it went once round the box and stopped back where it hit
    assert math.dist(r.trajectory[-1], hit.position) < planner.pitch * 1.5
    xs = [p[0] for p in r.trajectory[hit.step:]]
    assert max(xs) > 10.0 + size / 2                  # it went round the far side


def test_step_is_the_shorter_of_delta_and_the_standoff_unless_set():
    assert DistBug(step=0.2).Step == 0.2
    assert DistBug(step=0.4).Step == 0.3
    assert DistBug(step=2.0, standoff=0.5).Step == 0.5
    assert DistBug(step=0.2, leave_step=1.5).Step == 1.5
    with pytest.raises(ValueError, match="leave_step"):
        DistBug(leave_step=-1.0)


def test_step_is_the_progress_a_leave_must_promise():
    # Step larger than the usable range (R - s = 0.7 m): 2b can never hold, not even at the
    # boundary's point nearest the goal, and the goal is never within range: 2c
    r, _, _ = run(WALL, 1.0, leave_step=1.5)
    assert r.status is nspmr.Status.UNREACHABLE and "step 2c" in r.message
    # the same Step with a 5 m range: the robot sees far enough to promise it
    r, planner, scen = run(WALL, 5.0, leave_step=1.5)
    assert r.status is nspmr.Status.REACHED
    assert check_leaves_follow_the_rule(scen, planner, r) == 1
    # and every promise was kept: each hit at least Step/2 nearer than the boundary's d_min
    assert planner.counts["broken_promises"] == 0


def test_d_min_is_recorded_per_boundary():
    scen = nspmr.load_scenario("paper-1")
    r, planner, _ = run(scen)
    hits = [e for e in r.events if e.kind == "hit"]
    assert len(hits) >= 2
    # on the last boundary d_min started from its own hit point, and it is the least
    # distance to the goal reached on that boundary
    last = hits[-1]
    planner2 = DistBug(step=0.2, sensor_range=1.0)
    planner2.reset(scen.start, scen.goal)
    for i in range(len(r.trajectory)):
        obs = replay(scen, planner2, r, i)
        planner2.act(obs)
        if i == last.step:
            assert planner2.d_min == pytest.approx(math.dist(last.position, scen.goal))
    leave = [e for e in r.events if e.kind == "leave"][-1]
    on_boundary = r.trajectory[last.step:leave.step + 1]
    assert planner2.d_min == pytest.approx(min(math.dist(p, scen.goal) for p in on_boundary))


def test_free_travel_reads_F_with_the_standoff():
    world = WALL.world()
    sensor = RangeSensor(DistBug(sensor_range=5.0).sensor())
    s, thr = 0.3, free_clearance(0.3, 0.15)
    # straight at the wall from 2 m: the reading less the standoff
    obs = sensor.observe(world, (1.0, 0.0), WALL.goal)
    assert free_travel(obs, s, thr, 0.5) == pytest.approx(2.0 - s)
    # nothing in range: the range less the standoff
    sensor = RangeSensor(DistBug(sensor_range=1.0).sensor())
    obs = sensor.observe(world, (1.0, 0.0), WALL.goal)
    assert obs.goal_range == obs.max_range
    assert free_travel(obs, s, thr, 0.5) == pytest.approx(1.0 - s)
    obs = sensor.observe(world, (-3.0, 5.0), (-3.0, 20.0))
    assert obs.goal_range == obs.max_range
    assert free_travel(obs, s, thr, 0.5) == pytest.approx(obs.max_range - s)
    # the goal seen: all the way
    obs = sensor.observe(world, (0.0, 0.0), (0.5, 0.5))
    assert free_travel(obs, s, thr, 0.5) == pytest.approx(math.hypot(0.5, 0.5))
    # beside a wall, the bumper cuts F where the wall comes within the standoff
    obs = RangeSensor(DistBug(sensor_range=5.0).sensor()).observe(world, (2.0, 2.2), (8.0, 1.9))
    assert obs.goal_range == obs.max_range             # the goal ray passes over the wall
    F = free_travel(obs, s, thr, 0.5)
    assert 0.5 < F < 1.5


def test_a_broken_promise_raises_the_bar():
    scen = WALL.with_overrides(sensor_range=1.0)
    planner = DistBug(step=0.2, sensor_range=1.0)
    planner.reset(scen.start, scen.goal)
    sensor = RangeSensor(planner.sensor())
    world = scen.world()
    # a leave that promised the next hit at 7.0 m, then a hit at 7.3 m
    planner.promise = 7.0
    planner._hit(sensor.observe(world, (2.7, 0.0), scen.goal))
    assert planner.counts["broken_promises"] == 1
    assert planner.bar == pytest.approx(7.3 - planner.Step)
    # from then on no leave from points as far from the goal as the bar
    obs = sensor.observe(world, (3.2, 3.5), scen.goal)
    assert obs.goal_distance > planner.bar
    assert conditions(planner, obs, planner.d_min)[1]     # 2b holds here...
    assert planner._leave(obs) is None                    # ...but the bar forbids it
    fresh = DistBug(step=0.2, sensor_range=1.0)
    fresh.reset(scen.start, scen.goal)
    fresh._hit(sensor.observe(world, (2.7, 0.0), scen.goal))
    assert fresh._leave(obs) is not None                  # without the bar it leaves
    # a promise kept (within Step/2) leaves the bar alone
    p2 = DistBug(step=0.2, sensor_range=1.0)
    p2.reset(scen.start, scen.goal)
    p2.promise = 7.25
    p2._hit(sensor.observe(world, (2.7, 0.0), scen.goal))
    assert p2.bar == math.inf and p2.counts["broken_promises"] == 0


@pytest.mark.parametrize("sensor_range", [1.0, 5.0, 10.0])
def test_paper_1(sensor_range):
    r, _, _ = run(nspmr.load_scenario("paper-1"), sensor_range)
    assert r.status is nspmr.Status.REACHED
    assert r.path_length < 70.0


TRAPS = random_traps(1997)


@pytest.mark.parametrize("scen", TRAPS, ids=[s.name for s in TRAPS])
def test_reaches_every_seeded_trap_goal(scen):
    assert reachable_with_clearance(scen, 0.5)
    r, _, _ = run(scen)
    assert r.status is nspmr.Status.REACHED, r.message


@pytest.mark.parametrize("name", ["u-cup", "cup-row", "maze", "triangles"])
def test_builtin_traps_at_5_m(name):
    r, _, _ = run(nspmr.load_scenario(name), 5.0)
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


def test_declares_a_ring_of_lattice_rays():
    cfg = DistBug(sensor_range=1.0).sensor()
    assert cfg.rays % 8 == 0 and cfg.range == 1.0
    assert DistBug(sensor_range=10.0).sensor().range == 10.0
    with pytest.raises(ValueError, match="multiple of 8"):
        DistBug(rays=30)
    assert np.isclose(DistBug(rays=16).sensor().angles()[2], math.pi / 4)
