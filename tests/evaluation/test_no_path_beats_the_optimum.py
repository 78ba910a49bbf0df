"""No planner's path is shorter than the reference optimum: built-ins, suites, dev-map rows.

The optimum is an infimum over collision-free paths (``nspmr.evaluation.optimum``), so a
reached run's length is at least it, less the goal tolerance the run may stop short by
(1e-6 m by default) and a relative 1e-9 for rounding.  On grids this fails for the old
octile optimum: an any-angle path beats it.
"""

import os

import pytest

import nspmr
from helpers import DEV_PAIRS, requires_movingai
from nspmr.evaluation.optimum import octile_length, shortest_path
from nspmr.planners import PLANNERS
from nspmr.scenarios.catalogue import BUILTIN
from nspmr.scenarios.generate import SUITES
from nspmr.world.maps import load_movingai_scen

#: (world, planner) runs of more than ~5 s on one core, left to the slow set
#: (``NSPMR_SLOW=1`` runs them too)
SLOW = {("office", p) for p in ("nspmr-m", "visbug", "dstar-lite")} | \
    {(w, "field-dstar") for w in BUILTIN} | {("paper-1-dynamic", "dstar-lite")}
RUN_SLOW = os.environ.get("NSPMR_SLOW", "") not in ("", "0")


def assert_not_shorter(scen, planner):
    opt = shortest_path(scen)
    assert opt.computed, opt.reason
    r = nspmr.simulate(scen, planner)
    if not (r.reached and opt.reachable):
        return None
    tolerance = 1e-6 + 1e-9 * opt.length
    assert r.path_length >= opt.length - tolerance, (
        f"{planner} on {scen.name}: {r.path_length!r} < optimum {opt.length!r}")
    return r.path_length / opt.length


@pytest.mark.parametrize("planner", list(PLANNERS))
@pytest.mark.parametrize("world", list(BUILTIN))
def test_on_every_built_in(world, planner):
    if (world, planner) in SLOW and not RUN_SLOW:
        pytest.skip("slow (> 5 s): NSPMR_SLOW=1 runs it")
    assert_not_shorter(nspmr.load_scenario(world), planner)


@pytest.mark.parametrize("planner", [p for p in PLANNERS if p != "field-dstar"])
@pytest.mark.parametrize("suite", list(SUITES))
def test_on_a_seeded_sample_of_suite_worlds(suite, planner):
    for seed in (11, 12):
        assert_not_shorter(SUITES[suite](seed), planner)


@requires_movingai
@pytest.mark.parametrize("planner", list(PLANNERS))
@pytest.mark.parametrize("pair", DEV_PAIRS, ids=lambda p: os.path.basename(p[0]))
def test_on_dev_map_rows(pair, planner):
    map_path, scen_path = pair
    rows = load_movingai_scen(scen_path)
    for k in (len(rows) // 3, 2 * len(rows) // 3):
        scen = nspmr.load_scenario(map_path, scen=scen_path, row=k)
        assert_not_shorter(scen, planner)


@requires_movingai
def test_a_path_shorter_than_the_octile_length_is_no_longer_below_1():
    """nspmr-m beats the octile length on the open map (median 0.938 of it, measured with
    the old optimum); divided by the any-angle optimum it is at least 1."""
    map_path, scen_path = DEV_PAIRS[0]                        # empty-16-16
    rows = load_movingai_scen(scen_path)
    beaten = 0
    for k in range(0, len(rows), 16):
        scen = nspmr.load_scenario(map_path, scen=scen_path, row=k)
        r = nspmr.simulate(scen, "nspmr-m")
        assert r.reached
        octile = octile_length(scen.grid, scen.start, scen.goal)
        beaten += r.path_length < octile - 1e-9
        assert shortest_path(scen).ratio(r.path_length) >= 1.0 - 1e-9
    assert beaten >= 4                                         # the old ratio was below 1
