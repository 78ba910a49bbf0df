"""Sound verdicts: no planner answers ``unreachable`` where the goal is reachable.

The reference is the exact optimum of the same scenario with the same robot
radius (the visibility graph among the grown polygons, octile A* over the
inflated cells): a goal it reaches is reachable.  A sample here (seeded suite
worlds, dev-map rows, the nav2 depot map and a ROS room); all of them in
``benchmarks/verdicts.py``.
"""

import math
import os

import numpy as np
import pytest

import nspmr
from helpers import DEV_PAIRS, requires_movingai, write_ros_map
from nspmr.api import load_scenario, simulate
from nspmr.core.observation import Observation
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners import make_planner
from nspmr.planners.bug.boundary import BoundaryFollower
from nspmr.planners.bug.loops import loop_problem, narrow_gap
from nspmr.scenarios.generate import SUITES

# nav2's depot map, read in place from ../shared beside the repository (skipped without it)
DEPOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared",
                     "maps", "ros", "depot.yaml")
requires_depot = pytest.mark.skipif(not os.path.isfile(DEPOT),
                                    reason=f"the nav2 depot map is not at {DEPOT}")

BUGS = ("bug1", "bug2", "distbug", "tangentbug", "visbug", "pointbug")
RADII = (0.0, 0.105)


def verdict_is_sound(scen, planner, radius):
    """Run ``planner``; if it answers unreachable, the reference must not reach the goal."""
    try:
        scen = scen.with_overrides(radius=radius)
        r = simulate(scen, planner, timeout=120)
    except nspmr.ScenarioError:
        return None                       # the body does not fit at the start or the goal
    if r.status is nspmr.Status.UNREACHABLE:
        assert not shortest_path(scen).reachable, (planner, radius, r.message)
    return r


@pytest.mark.parametrize("radius", RADII)
@pytest.mark.parametrize("suite, seed", [("indoor", 2), ("traps", 3), ("random", 1),
                                         ("dynamic", 4)])
def test_no_bug_planner_denies_a_reachable_suite_world(suite, seed, radius):
    scen = SUITES[suite](seed)
    for name in BUGS:
        verdict_is_sound(scen, name, radius)


@requires_movingai
@pytest.mark.parametrize("radius", RADII)
def test_no_bug_planner_denies_a_reachable_dev_map_row(radius):
    rng = np.random.default_rng(19)
    for m, s in DEV_PAIRS:
        n = sum(1 for line in open(s).read().splitlines()[1:] if line.strip())
        for row in rng.choice(n, 1, replace=False):
            scen = load_scenario(m, scen=s, row=int(row))
            for name in BUGS:
                verdict_is_sound(scen, name, radius)


@requires_depot
@pytest.mark.parametrize("start", [(13.0, 5.5), (14.0, 5.5)])
def test_every_bug_planner_reaches_the_depot_goal_with_a_burger_body(start):
    scen = load_scenario(DEPOT, start=start, goal=(20.0, 4.2))
    for name in BUGS:
        r = verdict_is_sound(scen, name, 0.105)
        assert r.status is nspmr.Status.REACHED, (name, r.status, r.message)


def test_every_bug_planner_reaches_the_ros_room_goal_with_a_burger_body(tmp_path):
    """The 4 m x 3 m room: its goal lies in a 0.39 m gap that a 0.3 m standoff closes."""
    scen = load_scenario(write_ros_map(str(tmp_path)), start=(0.4, 1.5), goal=(3.6, 1.4))
    for name in BUGS:
        r = verdict_is_sound(scen, name, 0.105)
        assert r.status is nspmr.Status.REACHED, (name, r.status, r.message)
        assert any(e.kind == "standoff" for e in r.events) or name == "tangentbug", name


def test_a_walled_goal_is_still_unreachable():
    """Where the goal is walled in, the Bug2 family still gives the source's verdict."""
    scen = load_scenario("walled-goal")
    assert not shortest_path(scen).reachable
    for name in ("bug1", "bug2", "distbug", "visbug", "tangentbug"):
        r = simulate(scen, name)
        assert r.status is nspmr.Status.UNREACHABLE, (name, r.message)


def ring(position, goal, ranges, max_range=1.0):
    n = len(ranges)
    angles = np.arange(n) * (2 * math.pi / n)
    return Observation(position=position, goal=goal, angles=angles,
                       ranges=np.asarray(ranges, dtype=float), max_range=max_range,
                       goal_range=max_range, time=0.0, step=0)


def test_a_gap_between_two_walls_is_found_and_measured_across():
    """Two walls 0.2 m apart, the robot 0.3 m in front of the gap: the throat is 0.2 m."""
    n = 72
    angles = np.arange(n) * (2 * math.pi / n)
    ranges = np.full(n, 1.0)
    for k, a in enumerate(angles):          # the wall y = 0.3, except |x| < 0.1
        if math.sin(a) > 1e-9:
            t = 0.3 / math.sin(a)
            x = t * math.cos(a)
            if t < 1.0 and abs(x) >= 0.1:
                ranges[k] = t
    obs = ring((0.0, 0.0), (0.0, 5.0), ranges)
    w, at = narrow_gap(obs, 0.3, 0.7, 0.5)
    assert 0.2 <= w < 0.2 + 0.3 * math.tan(2 * math.pi / n) * 2
    assert abs(at[0]) < 0.05 and abs(at[1] - 0.3) < 0.05
    assert narrow_gap(obs, 0.3, 0.15, 0.5)[0] == math.inf     # wide enough for that follower
    assert narrow_gap(obs, 0.3, 0.7, 0.1)[0] == math.inf      # too far from the robot


def test_a_straight_wall_is_no_gap():
    n = 72
    angles = np.arange(n) * (2 * math.pi / n)
    with np.errstate(divide="ignore"):
        t = np.where(np.sin(angles) > 1e-9, 0.3 / np.sin(angles), np.inf)
    obs = ring((0.0, 0.0), (0.0, 5.0), np.minimum(t, 1.0))
    for standoff in (0.3, 0.05, 0.01):
        assert narrow_gap(obs, standoff, 2.5 * standoff, 10.0)[0] == math.inf


def test_a_loop_through_free_space_proves_nothing():
    f = BoundaryFollower(0.3, 0.15)
    open_ring = ring((0.0, 0.0), (5.0, 0.0), np.full(72, 1.0))
    f.begin(open_ring, 0.0)
    assert f.contact is None
    f.closed_at = 0
    assert "free space" in loop_problem(f)
    f.contact, f.drift = 0, 3
    assert "3 moves" in loop_problem(f)
    f.drift, f.path = 0, [(0.0, 0.0), (0.1, 0.0)]
    f.closed_at = 1
    assert "does not pass the hit point" in loop_problem(f)
    f.closed_at = 0
    assert loop_problem(f) is None
    f.narrowest, f.narrow_at = 0.2, (1.0, 2.0)
    assert "0.200 m wide at (1.00, 2.00)" in loop_problem(f)


def test_the_configured_standoff_comes_back_and_is_reported(tmp_path):
    scen = load_scenario(write_ros_map(str(tmp_path)), start=(0.4, 1.5), goal=(3.6, 1.4))
    planner = make_planner("bug2")
    r = simulate(scen.with_overrides(radius=0.105), planner)
    assert any(e.kind == "standoff" for e in r.events)
    assert r.planner_options["standoff"] == 0.3
    planner.reset(scen.start, scen.goal)
    assert planner.standoff == 0.3 and planner.pitch == min(planner.step, 0.15)
