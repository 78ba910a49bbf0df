"""nspmr-m's compiled twins (nspmr.kernels.nspmr_m_memory) against the readable forms.

Whole runs, uncapped, with ``NSPMR_REFERENCE=1`` (every readable form, the reference) and
without it: the same status, steps, trajectory (bit for bit), times, statistics and events
on built-in worlds (static and moving), generated suite worlds and small dev-map rows.
``tests/planners/test_search_twin.py`` checks capped runs of every world for the search
core; here the runs go to their end, so that the guard's faces carry over many scans.  And
the guard's kernel directly against ``Movers.tight_moves`` on hypothesis-drawn scans.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import DEV_PAIRS, assert_same_run, readable_and_compiled, requires_movingai
from nspmr.planners.nspmr_m.moving import Movers
from nspmr.scenarios.generate import SUITES

BUILTINS = ["paper-1", "maze", "office", "crossing", "corridor", "paper-1-dynamic", "walled-goal"]


def both(monkeypatch, scen, **kw):
    return readable_and_compiled(monkeypatch, scen, "nspmr-m", **kw)





@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_worlds_give_the_same_whole_run(monkeypatch, name):
    ref, fast = both(monkeypatch, name)
    assert_same_run(ref, fast)


@pytest.mark.parametrize(("suite", "seed"), [("dynamic", 1), ("dynamic", 2), ("indoor", 1),
                                             ("random", 3), ("traps", 1)])
def test_suite_worlds_give_the_same_whole_run(monkeypatch, suite, seed):
    ref, fast = both(monkeypatch, SUITES[suite](seed))
    assert_same_run(ref, fast)


def test_the_guard_acts_in_a_moving_world():
    """The runs above exercise the guard: among moving things it detours (counted)."""
    for name in ("crossing", "corridor"):
        assert nspmr.simulate(name, "nspmr-m").stats["guarded_moves"] > 0


@requires_movingai
@pytest.mark.parametrize("rays", [8, 72])
@pytest.mark.parametrize("pair", DEV_PAIRS[:3], ids=lambda p: p[0].rsplit("/", 1)[-1])
def test_dev_map_rows_give_the_same_whole_run(monkeypatch, pair, rays):
    mapfile, scen = pair
    for row in (1, 7):
        ref, fast = both(monkeypatch, nspmr.load_scenario(mapfile, scen=scen, row=row),
                         rays=rays)
        assert_same_run(ref, fast)


class _Guard(Movers):
    pitch = 0.25
    guard = 0.45


reading = st.one_of(st.floats(0.05, 1.2), st.just(4.0))     # 4.0: nothing within range
scan = st.tuples(st.lists(reading, min_size=8, max_size=8),
                 st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)))


@settings(max_examples=150, deadline=None)
@given(st.lists(scan, min_size=1, max_size=6), st.floats(0.1, 0.6))
def test_the_guard_kernel_is_the_readable_guard(scans, pitch):
    """A sequence of scans (faces carry from one to the next): the same masks and faces."""
    ref, fast = _Guard(), _Guard()
    fast.compiled_guard = True
    ref.pitch = fast.pitch = pitch
    ref.faces, fast.faces = [], []
    for ranges, pos in scans:
        # a second scan from the same place sees the same faces (none new): cover that too
        for _ in range(2):
            want = ref.tight_moves(ranges, 4.0, pos)
            got = fast.tight_moves(ranges, 4.0, pos)
            assert got == want
            assert [tuple(f) for f in fast.faces] == ref.faces
            assert [tuple(f) for f in fast.fresh_faces] == ref.fresh_faces
            assert isinstance(fast.faces, np.ndarray)


def test_the_guard_kernel_finds_a_tight_move():
    """A wall seen for the first time just beyond the next lattice point: the moves towards
    it are tight, the others not (so the equality above is not all zeros)."""
    g = _Guard()
    g.compiled_guard = True
    g.faces = []
    ranges = [0.3 / max(abs(math.cos(a)), 1e-9) if math.cos(a) > 0.1 else 4.0
              for a in np.linspace(0.0, 2 * math.pi, 8, endpoint=False)]
    mask = g.tight_moves(ranges, 4.0, (0.0, 0.0))
    assert mask & 1 and not mask >> 4 & 1
    assert g.tight_moves(ranges, 4.0, (0.0, 0.0)) == 0   # the same wall again: not new


@pytest.mark.parametrize(("value", "compiled"), [("1", False), ("0", True)])
def test_nspmr_reference_selects_the_readable_guard(monkeypatch, value, compiled):
    monkeypatch.setenv("NSPMR_REFERENCE", value)
    p = nspmr.make_planner("nspmr-m")
    nspmr.simulate("crossing", p, max_steps=5)
    assert p.compiled_guard is compiled
    assert isinstance(p.faces, np.ndarray) is compiled
