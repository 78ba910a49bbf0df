"""The compiled search core (nspmr.kernels.search) against the readable one: identical runs.

dstar-lite, field-dstar and nspmr-m, at 8 and 72 rays, on every built-in world, one world
of each generated suite and three rows of each small dev map: the same status, steps,
trajectory (bit for bit), times, message, statistics and events with ``NSPMR_REFERENCE=1``
(the readable core, the reference) and without it (the compiled core).  To keep the
readable runs quick, runs are capped at ``CAP`` steps (a capped run must match too) and
field-dstar, whose first search is wide, runs on a coarser grid (``cell`` = the robot's
step, a quarter of the cells) on the built-in and suite worlds.  ``benchmarks/search_core.py``
checks the same, with the default options and no cap, on every row it times.
"""

import dataclasses

import pytest

import nspmr
import nspmr.world.maps
from helpers import DEV_PAIRS, assert_same_run, readable_and_compiled, requires_movingai
from nspmr.scenarios.catalogue import BUILTIN
from nspmr.scenarios.generate import SUITES

PLANNERS = ["dstar-lite", "field-dstar", "nspmr-m"]
RAYS = [8, 72]
CAP = 100


def coarse(scen, planner) -> dict:
    """field-dstar's coarser grid for the built-in and suite worlds (see the docstring)."""
    if planner != "field-dstar":
        return {}
    scen = nspmr.load_scenario(scen) if isinstance(scen, str) else scen
    return {"cell": scen.robot.step}


both = readable_and_compiled




@pytest.mark.parametrize("rays", RAYS)
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("name", list(BUILTIN))
def test_every_builtin_world_gives_the_same_run(monkeypatch, name, planner, rays):
    ref, fast = both(monkeypatch, name, planner, rays=rays, max_steps=CAP,
                     **coarse(name, planner))
    assert_same_run(ref, fast)


@pytest.mark.parametrize("rays", RAYS)
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("suite", sorted(SUITES))
def test_a_world_of_each_suite_gives_the_same_run(monkeypatch, suite, planner, rays):
    scen = SUITES[suite](1)
    ref, fast = both(monkeypatch, scen, planner, rays=rays, max_steps=CAP,
                     **coarse(scen, planner))
    assert_same_run(ref, fast)


@requires_movingai
@pytest.mark.parametrize("rays", RAYS)
@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("pair", DEV_PAIRS, ids=lambda p: p[0].rsplit("/", 1)[-1])
def test_dev_map_rows_give_the_same_run(monkeypatch, pair, planner, rays):
    mapfile, scen = pair
    rows = nspmr.world.maps.load_movingai_scen(scen, nspmr.world.maps.load_movingai_map(mapfile))
    for row in sorted({0, len(rows) // 2, len(rows) - 1}):
        s = nspmr.load_scenario(mapfile, scen=scen, row=row)
        ref, fast = both(monkeypatch, s, planner, rays=rays, max_steps=CAP)
        assert_same_run(ref, fast)


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_compiled_core_is_the_default_and_the_reference_can_be_chosen(monkeypatch,
                                                                          planner):
    monkeypatch.delenv("NSPMR_REFERENCE", raising=False)
    p = nspmr.make_planner(planner)
    nspmr.simulate("u-cup", p, max_steps=20)
    assert p.twin is not None
    monkeypatch.setenv("NSPMR_REFERENCE", "1")
    p = nspmr.make_planner(planner)
    nspmr.simulate("u-cup", p, max_steps=20)
    assert p.twin is None


@pytest.mark.parametrize("planner", ["dstar-lite", "field-dstar"])
def test_set_up_is_in_proportion_to_the_box_not_the_world(monkeypatch, planner):
    """A run of a few steps in a large world allocates a region of a few hundred cells (the
    start-goal box with its margin), not the world's; it grows only with what is seen.
    (Its planning time is measured by benchmarks/search_core.py, not here.)"""
    monkeypatch.delenv("NSPMR_REFERENCE", raising=False)
    scen = dataclasses.replace(nspmr.load_scenario("office"), start=(1.0, 1.0), goal=(1.4, 1.0))
    p = nspmr.make_planner(planner)
    r = nspmr.simulate(scen, p)
    assert r.status is nspmr.Status.REACHED and r.steps <= 4
    assert p.twin.cel.shape[1] <= 25 * 25
