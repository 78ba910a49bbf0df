"""The compiled NSPMR loop (nspmr.sim.compiled) against the readable planner: identical runs."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
import nspmr.world.maps
from helpers import DEV_PAIRS, assert_same_run, readable_and_compiled, requires_movingai
from nspmr.kernels.nspmr import py_hypot, py_round9
from nspmr.scenarios.catalogue import BUILTIN
from nspmr.sim import compiled

CAP = 3000   # steps per run: enough to exercise every rule, quick in the readable loop


def both(monkeypatch, scen, **kw):
    return readable_and_compiled(monkeypatch, scen, "nspmr", **kw)





@pytest.mark.parametrize("name", list(BUILTIN))
def test_every_builtin_world_gives_the_same_run(monkeypatch, name):
    ref, fast = both(monkeypatch, name, max_steps=CAP)
    assert_same_run(ref, fast)


@pytest.mark.parametrize("options", [
    {"rule_i": False}, {"rule_ii": False, "rule_iii": False}, {"rule_iii": False},
    {"literal_eq3": True}, {"sensor_range": 3.0}, {"sensor_range": 0.05},
])
def test_rule_switches_give_the_same_run(monkeypatch, options):
    for name in ("u-cup", "maze"):
        ref, fast = both(monkeypatch, name, max_steps=CAP, **options)
        assert_same_run(ref, fast)


def test_step_limit_and_exhaustion_give_the_same_run(monkeypatch):
    ref, fast = both(monkeypatch, "walled-goal", step=1.0, max_steps=200_000)
    assert ref.status == nspmr.Status.UNREACHABLE
    assert_same_run(ref, fast)


@pytest.mark.parametrize("name", ["paper-1", "u-cup", "maze"])
def test_a_grown_world_gives_the_same_run(monkeypatch, name):
    """A robot with a radius runs among grown obstacles: still a plain PolygonWorld, so the
    compiled loop applies, and it must follow the readable planner exactly."""
    scen = nspmr.load_scenario(name).with_overrides(radius=0.05)
    from nspmr.world.polygon import PolygonWorld

    assert type(scen.world()) is PolygonWorld          # so the compiled loop is the one used
    ref, fast = both(monkeypatch, scen, max_steps=CAP)
    assert_same_run(ref, fast)


@requires_movingai
def test_a_grown_grid_gives_the_same_run(monkeypatch):
    mapfile, scen = DEV_PAIRS[0]
    from nspmr.world.grid import GridWorld

    s = nspmr.load_scenario(mapfile, scen=scen, row=0).with_overrides(radius=0.3)
    assert type(s.world()) is GridWorld
    ref, fast = both(monkeypatch, s, max_steps=CAP)
    assert_same_run(ref, fast)


@requires_movingai
@pytest.mark.parametrize("pair", DEV_PAIRS, ids=lambda p: p[0].rsplit("/", 1)[-1])
def test_dev_map_rows_give_the_same_run(monkeypatch, pair):
    mapfile, scen = pair
    rows = nspmr.world.maps.load_movingai_scen(scen, nspmr.world.maps.load_movingai_map(mapfile))
    for row in sorted({0, len(rows) // 2, len(rows) - 1}):
        s = nspmr.load_scenario(mapfile, scen=scen, row=row)
        ref, fast = both(monkeypatch, s, max_steps=CAP)
        assert_same_run(ref, fast)


def test_the_twin_is_the_default_and_the_reference_can_be_chosen(monkeypatch):
    scen = nspmr.load_scenario("paper-1")
    planner = nspmr.make_planner("nspmr")
    world = scen.world()
    monkeypatch.delenv("NSPMR_REFERENCE", raising=False)
    assert compiled.twin_for(world, planner) is not None
    monkeypatch.setenv("NSPMR_REFERENCE", "1")
    assert compiled.twin_for(world, planner) is None
    monkeypatch.delenv("NSPMR_REFERENCE")
    # options outside the paper and moving obstacles run the readable planner
    assert compiled.twin_for(world, nspmr.make_planner("nspmr", caution=0.3)) is None
    assert compiled.twin_for(world, nspmr.make_planner("nspmr", forget_after=5.0)) is None
    assert compiled.twin_for(nspmr.load_scenario("paper-1-dynamic").world(), planner) is None
    # no other planner declares a twin, and a subclass of NSPMR does not inherit it
    assert compiled.twin_for(world, nspmr.make_planner("bug2")) is None

    class Mine(type(planner)):
        pass
    assert compiled.twin_for(world, Mine()) is None

    class Faulty(type(planner)):
        def compiled_twin(self):
            raise RuntimeError("a plugin's bug")
    assert compiled.twin_for(world, Faulty()) is None       # the readable loop runs instead
    assert nspmr.simulate("paper-1", Faulty()).reached


finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(finite, finite)
def test_py_hypot_is_pythons_hypot(x, y):
    assert py_hypot(x, y) == math.hypot(x, y)


@settings(max_examples=300, deadline=None)
@given(st.floats(0.0, 4.0))
def test_py_round9_is_pythons_round(x):
    assert py_round9(x) == round(x, 9)


def test_py_round9_ties_go_to_even():
    for x in itertools.chain(np.arange(0, 4096) / 1024.0, np.arange(0, 2000) * 1e-9):
        assert py_round9(float(x)) == round(float(x), 9)
