"""NSPMR: the paper's rules, one by one, then whole runs."""

import math
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free, lattice_reachable
from nspmr.core.observation import Observation
from nspmr.planners.nspmr.planner import NSPMR
from nspmr.scenarios.generate import u_cup, wall
from nspmr.scenarios.spec import Robot, Scenario

FREE = [9.0] * 8
E, NE, N, NW, W, SW, S, SE = range(8)


def observe(planner, ranges, goal_range=None):
    """An observation at the planner's own lattice point with the given ray readings."""
    r = planner.sensor().range
    return Observation(position=planner.point(planner.node), goal=planner.goal,
                       angles=np.arange(8) * math.pi / 4,
                       ranges=np.minimum(np.asarray(ranges, dtype=float), r), max_range=r,
                       goal_range=r if goal_range is None else goal_range, time=0.0, step=0)


def fresh(goal, start=(0.0, 0.0), **options):
    p = NSPMR(step=0.2, sensor_range=1.0, **options)
    p.reset(start, goal)
    return p


def blocked_except(*dirs, free=9.0):
    return [free if k in dirs else 0.0 for k in range(8)]


# --- angles and Eq. 4 ----------------------------------------------------------------

@pytest.mark.parametrize("goal, expected", [
    ((10.0, 0.0), (0.1, 0.0)),     # direction 0 = east (I1 looks east, sec. 4.1)
    ((0.0, 10.0), (0.0, 0.1)),     # 90 deg = north
    ((-10.0, 0.0), (-0.1, 0.0)),
    ((10.0, -10.0), (0.1, -0.1)),  # 315 deg = south-east
])
def test_mathematical_angle_convention(goal, expected):
    p = fresh(goal)
    a = p.act(observe(p, FREE))
    assert a.target == pytest.approx(expected)


def test_fig6_example_moves_south_when_east_and_southeast_are_blocked():
    """Fig. 6: theta_d = 315 deg, I1 and I8 read 0, the MR moves 270 deg to (x, y - delta/2)."""
    p = fresh((10.0, -10.0))
    ranges = FREE.copy()
    ranges[E] = ranges[SE] = 0.3
    a = p.act(observe(p, ranges))
    assert a.target == pytest.approx((0.0, -0.1))


def test_ties_go_counter_clockwise_as_at_c1():
    """At C1 of Table 4 the goal is at 45 deg, NE is blocked, and the MR turns north."""
    p = fresh((25.0, 25.0))
    ranges = FREE.copy()
    ranges[NE] = 0.7
    ranges[E] = 0.5
    a = p.act(observe(p, ranges))
    assert a.target == pytest.approx((0.0, 0.1))


# --- Eq. 3, two tiers -----------------------------------------------------------------

def test_open_directions_are_preferred_to_merely_passable_ones():
    p = fresh((10.0, 0.0))
    ranges = FREE.copy()
    ranges[E] = 0.5      # passable (the 0.1 m step is free) but not open (d = 1 m)
    a = p.act(observe(p, ranges))
    assert a.target == pytest.approx((0.1, 0.1))  # NE: open, 45 deg off, wins the tie by CCW


def test_passable_directions_are_used_when_none_is_open():
    p = fresh((10.0, 0.0))
    a = p.act(observe(p, [0.5] * 8))
    assert a.target == pytest.approx((0.1, 0.0))


def test_literal_eq3_has_no_valid_direction_in_clutter():
    p = fresh((10.0, 0.0), literal_eq3=True)
    a = p.act(observe(p, [0.5] * 8))
    assert a.unreachable


def test_goal_nearer_than_the_obstacle_makes_a_direction_open():
    """Eq. 3's exception: the goal lies on the ray nearer than the first obstacle."""
    near = fresh((0.35, 0.0))
    far = fresh((10.0, 0.0))
    ranges = FREE.copy()
    ranges[E] = 0.5
    assert near.act(observe(near, ranges)).target == pytest.approx((0.1, 0.0))
    assert far.act(observe(far, ranges)).target == pytest.approx((0.1, 0.1))


def test_the_step_decides_when_d_is_shorter_than_the_step():
    p = NSPMR(step=0.2, sensor_range=0.05)
    assert p.sensor().range >= 0.1 * math.sqrt(2)
    p.reset((0.0, 0.0), (10.0, 0.0))
    ranges = FREE.copy()
    ranges[E] = 0.1       # an obstacle exactly at the end of the step: touching = blocked
    a = p.act(observe(p, ranges))
    assert a.target != pytest.approx((0.1, 0.0))


def test_blocked_step_is_never_taken():
    p = fresh((10.0, 0.0))
    a = p.act(observe(p, blocked_except(N, free=0.1 + 1e-12)))
    assert a.unreachable  # N reads exactly the step length: touching, so nothing is free


# --- priority moving rules I, II, III ------------------------------------------------------

def test_rule_i_forbids_reversing_the_previous_move():
    for rule_i, expected in ((True, (0.0, -0.1)), (False, (0.0, 0.0))):
        p = fresh((-10.0, 0.0), rule_i=rule_i)
        first = p.act(observe(p, blocked_except(E)))
        assert first.target == pytest.approx((0.1, 0.0))
        a = p.act(observe(p, FREE))   # the goal is due west: straight back
        assert a.target == pytest.approx(expected)


def test_rule_ii_never_reuses_a_direction_from_the_same_point():
    for rule_ii, expected in ((True, (0.1, 0.1)), (False, (0.1, 0.0))):
        p = fresh((10.0, 0.0), rule_i=False, rule_ii=rule_ii)
        assert p.act(observe(p, FREE)).target == pytest.approx((0.1, 0.0))
        assert p.act(observe(p, blocked_except(W))).target == pytest.approx((0.0, 0.0))
        a = p.act(observe(p, FREE))   # back at the start: east was used from here
        assert a.target == pytest.approx(expected)


def test_rule_ii_memory_is_keyed_on_integer_lattice_points():
    p = fresh((10.0, 0.0), rule_i=False)
    # E, N, W, S around a unit square of the lattice, back to the start
    for only in (E, N, W, S):
        p.act(observe(p, blocked_except(only)))
    assert p.node == (0, 0)
    assert p.point(p.node) == (0.0, 0.0)   # no drift: points come from integers
    assert p.used[(0, 0)] & (1 << E)


def test_rule_iii_steps_back_marks_dead_and_never_reenters():
    p = fresh((10.0, -9.0))
    assert p.act(observe(p, blocked_except(E))).target == pytest.approx((0.1, 0.0))
    back = p.act(observe(p, [0.0] * 8))          # nothing left at (1, 0): rule III
    assert back.target == pytest.approx((0.0, 0.0))
    assert (1, 0) in p.dead
    assert p.act(observe(p, blocked_except(N))).target == pytest.approx((0.0, 0.1))
    # from (0, 1) the goal bearing is about -42 deg: SE, into the dead point (1, 0), would win
    a = p.act(observe(p, blocked_except(SE, E)))
    assert a.target == pytest.approx((0.1, 0.1))


def test_exhaustion_at_the_start_is_unreachable():
    p = fresh((10.0, 0.0))
    a = p.act(observe(p, [0.0] * 8))
    assert a.unreachable and "past the start" in a.reason


def test_last_step_lands_on_an_off_lattice_goal():
    p = fresh((0.07, 0.05))
    a = p.act(observe(p, FREE))
    assert a.target == (0.07, 0.05)
    p = fresh((0.07, 0.05))
    a = p.act(observe(p, FREE, goal_range=0.02))  # something between robot and goal
    assert a.target != (0.07, 0.05)


# --- loops of Fig. 9 ---------------------------------------------------------------------

def small_cup():
    return Scenario(**{**u_cup(width=2.0, depth=3.0, gap=1.5, beyond=2.0, margin=2.0).__dict__,
                       "robot": Robot(step=0.4)})


def test_fig9b_without_rules_the_robot_shuttles_between_two_points():
    r = nspmr.simulate(small_cup(), "nspmr", max_steps=400, rule_i=False, rule_ii=False,
                       rule_iii=False)
    assert r.status is nspmr.Status.STEP_LIMIT
    tail = r.trajectory[-40:]
    assert len(set(tail)) == 2          # the straight-line loop O3 O4


def test_rule_i_alone_never_reverses_but_loops_on_a_longer_cycle():
    r = nspmr.simulate(small_cup(), "nspmr", max_steps=2000, rule_ii=False, rule_iii=False)
    traj = r.trajectory
    assert all(traj[i + 1] != traj[i - 1] for i in range(1, len(traj) - 1))
    assert r.status is nspmr.Status.STEP_LIMIT
    tail = traj[-200:]
    assert 3 <= len(set(tail)) < 200    # a closed loop like Fig. 9c's triangle


def test_with_all_rules_the_cup_is_escaped():
    r = nspmr.simulate(small_cup(), "nspmr")
    assert r.status is nspmr.Status.REACHED
    assert_collision_free(small_cup(), r)


def test_rule_ii_each_direction_leaves_a_point_once():
    r = nspmr.simulate(small_cup(), "nspmr")
    pitch = 0.2
    departures = set()
    backs = 0
    for a, b in zip(r.trajectory, r.trajectory[1:-1]):
        key = (round(a[0] / pitch), round(a[1] / pitch),
               round((b[0] - a[0]) / pitch), round((b[1] - a[1]) / pitch))
        if key in departures:
            backs += 1      # only rule III step-backs may repeat a move
        departures.add(key)
    assert backs <= r.stats["step_backs"]


# --- whole runs ------------------------------------------------------------------------

def test_paper1_reaches_within_the_papers_length():
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, "nspmr")
    assert r.status is nspmr.Status.REACHED
    assert 36.32 <= r.path_length <= 40.5
    assert r.sensor.rays == 8 and r.sensor.range == 1.0
    assert_collision_free(scen, r)


def test_step_override_changes_the_pitch():
    r = nspmr.simulate("paper-1", "nspmr", step=0.4)
    xs = {round(x / 0.2, 6) for x, _ in r.trajectory[:-1]}
    assert all(abs(v - round(v)) < 1e-6 for v in xs)


def random_bounded_world(seed: int) -> Scenario:
    """A small walled box with random wall pieces; sometimes the goal is boxed in."""
    rng = random.Random(seed)
    size = 4.0
    obstacles = []
    for _ in range(rng.randint(0, 6)):
        x, y = rng.uniform(0.5, size - 0.5), rng.uniform(0.5, size - 0.5)
        if rng.random() < 0.5:
            obstacles.append(wall((x, y), (x + rng.uniform(0.3, 2.0), y), 0.2))
        else:
            obstacles.append(wall((x, y), (x, y + rng.uniform(0.3, 2.0)), 0.2))
    goal = (3.3, 3.3)
    if rng.random() < 0.4:  # a pen around the goal with a door of random width
        door = rng.choice([0.0, 0.13, 0.47, 0.93])
        obstacles += [wall((2.71, 2.69), (4.0, 2.69), 0.1),
                      wall((2.71, 2.69), (2.71, 3.79 - door), 0.1),
                      wall((2.71, 3.79), (4.0, 3.79), 0.1)]
    start = (0.3, 0.3)
    import shapely
    keep = [o for o in obstacles
            if not shapely.Polygon(o).buffer(0.05).covers(shapely.Point(start))
            and not shapely.Polygon(o).buffer(0.05).covers(shapely.Point(goal))]
    return Scenario(name=f"box-{seed}", start=start, goal=goal, obstacles=tuple(keep),
                    bounds=((0.0, 0.0), (size, size)), robot=Robot(step=0.4))


@settings(max_examples=25)
@given(st.integers(0, 10_000))
def test_complete_on_the_lattice_like_breadth_first_search(seed):
    """Rules II and III make NSPMR a depth-first search: its verdict matches a BFS."""
    scen = random_bounded_world(seed)
    r = nspmr.simulate(scen, "nspmr")
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE)
    assert (r.status is nspmr.Status.REACHED) == lattice_reachable(scen, 0.4)
    assert_collision_free(scen, r)
