"""Trap worlds nobody tuned for: seeded variations of cups, spirals, mazes, clutter."""

import pytest

import nspmr
from helpers import assert_collision_free, seeded_traps
from nspmr.evaluation.optimum import shortest_path
from nspmr.scenarios.generate import walled_goal
from nspmr.scenarios.spec import Robot, Scenario

PLANNERS = ["nspmr", "bug1", "bug2"]


def coarse(scen: Scenario, step: float = 0.4) -> Scenario:
    """The same world with a longer robot, to keep NSPMR's lattice small in tests."""
    return Scenario(**{**scen.__dict__, "robot": Robot(step=step)})


TRAPS = seeded_traps(2024, cups=4, rows=3)


@pytest.mark.parametrize("scen", TRAPS, ids=[s.name for s in TRAPS])
def test_nspmr_reaches_every_reachable_trap_goal(scen):
    assert shortest_path(scen).reachable
    world = coarse(scen)
    r = nspmr.simulate(world, "nspmr")
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(world, r)


@pytest.mark.parametrize("planner", ["bug1", "bug2"])
@pytest.mark.parametrize("scen", TRAPS, ids=[s.name for s in TRAPS])
def test_bugs_never_collide_and_always_stop(planner, scen):
    r = nspmr.simulate(scen, planner)
    assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE)
    assert_collision_free(scen, r)
    # every corridor of these worlds is wider than two standoffs
    assert r.status is nspmr.Status.REACHED, r.message


@pytest.mark.parametrize("size", [2.5, 4.0])
def test_walled_goal_is_unreachable_for_every_planner(size):
    scen = walled_goal(size=size)
    assert not shortest_path(scen).reachable
    for planner in PLANNERS:
        world = coarse(scen) if planner == "nspmr" else scen
        r = nspmr.simulate(world, planner)
        assert r.status is nspmr.Status.UNREACHABLE, planner
        assert_collision_free(world, r)


def test_builtin_traps_at_the_default_pitch():
    for name in ("u-cup", "maze"):
        scen = nspmr.load_scenario(name)
        for planner in PLANNERS:
            r = nspmr.simulate(scen, planner)
            assert r.status is nspmr.Status.REACHED, (name, planner)
            assert_collision_free(scen, r)


def test_the_traps_suite_is_seeded_and_reachable():
    from nspmr.scenarios.generate import SUITES

    worlds = [SUITES["traps"](seed) for seed in range(12)]
    assert {w.name.split("-", 2)[2] for w in worlds} == {"u-cup", "cup-row", "spiral", "maze"}
    again = SUITES["traps"](5)
    assert (again.obstacles, again.start, again.goal) == \
        (worlds[5].obstacles, worlds[5].start, worlds[5].goal)
    assert all(shortest_path(w).reachable for w in worlds)
