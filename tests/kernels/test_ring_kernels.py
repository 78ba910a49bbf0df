"""The compiled ring loops (nspmr.kernels.ring) give exactly what their numpy forms give."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nspmr.core.observation import Observation, SensorConfig
from nspmr.planners.bug import boundary, ltg
from planners import bug_oracles as oracles  # tests/planners/bug_oracles.py


def scan(ranges, max_range=1.0, position=(0.3, -0.2), goal=(4.0, 1.0), goal_range=None):
    n = len(ranges)
    angles = SensorConfig(rays=n, range=max_range).angles()
    angles.setflags(write=False)
    r = np.minimum(np.asarray(ranges, dtype=float), max_range)
    return Observation(position=position, goal=goal, angles=angles, ranges=r,
                       max_range=max_range, goal_range=max_range if goal_range is None
                       else goal_range, time=0.0, step=0)


def wall_scan(n, max_range, dist, tilt, gap_from=None, gap_to=None):
    """A straight wall at ``dist`` with normal at ``tilt``, optionally with an opening."""
    a = np.arange(n) * (2 * math.pi / n)
    c = np.cos(a - tilt)
    r = np.where(c > 1e-12, dist / np.where(c > 1e-12, c, 1.0), np.inf)
    if gap_from is not None:
        r[gap_from:gap_to] = np.inf
    return np.minimum(r, max_range)


rings = st.sampled_from([8, 16, 72, 360])


@settings(max_examples=200, deadline=None)
@given(rings, st.floats(0.05, 3.0), st.floats(0.05, 0.6), st.floats(0.02, 0.3),
       st.integers(0, 2**32 - 1))
def test_clearances_match_the_numpy_form(n, max_range, standoff, pitch, seed):
    rng = np.random.default_rng(seed)
    kind = seed % 3
    if kind == 0:
        ranges = rng.uniform(0.0, 1.3 * max_range, n)
    elif kind == 1:
        ranges = wall_scan(n, max_range, rng.uniform(0.05, max_range), rng.uniform(0, 6.3),
                           *sorted(rng.integers(0, n, 2)))
    else:
        ranges = np.full(n, max_range)
    obs = scan(ranges, max_range)
    f = boundary.BoundaryFollower(standoff, pitch)
    got = f._clearances(obs)
    want = oracles.clearances_reference(obs, standoff, pitch)
    assert np.array_equal(got, want)


def test_ring_trig_is_numpys_and_not_cached_for_writable_rings():
    a = SensorConfig(rays=72).angles()
    c, s = boundary.ring_trig(a)
    assert np.array_equal(c, np.cos(a)) and np.array_equal(s, np.sin(a))
    a[0] = 1.0                                     # a writable ring is never cached
    assert boundary.ring_trig(a)[0][0] == math.cos(1.0)
    a.setflags(write=False)
    assert boundary.ring_trig(a)[0] is boundary.ring_trig(a)[0]


def random_scan(n, max_range, seed):
    rng = np.random.default_rng(seed)
    kind = seed % 3
    if kind == 0:
        ranges = rng.uniform(0.0, 1.3 * max_range, n)
    elif kind == 1:
        ranges = wall_scan(n, max_range, rng.uniform(0.05, max_range), rng.uniform(0, 6.3),
                           *sorted(rng.integers(0, n, 2)))
    else:
        ranges = np.full(n, max_range)
    pos = tuple(rng.uniform(-2, 2, 2))
    goal = tuple(rng.uniform(-4, 4, 2)) if seed % 5 else pos
    d = math.hypot(goal[0] - pos[0], goal[1] - pos[1])
    goal_range = float(min(rng.uniform(0, 1.5) * max(d, 0.1), max_range))
    return scan(ranges, max_range, pos, goal, goal_range)


@settings(max_examples=300, deadline=None)
@given(rings, st.floats(0.3, 3.0), st.floats(0.05, 0.6), st.floats(0.02, 0.5),
       st.integers(0, 2**32 - 1), st.booleans())
def test_goal_step_and_free_travel_match_the_numpy_form(n, max_range, standoff, step, seed,
                                                        wide_inner):
    obs = random_scan(n, max_range, seed)
    inner = standoff * (1.3 if wide_inner else 0.8)
    for mp in (None, 0.25 * min(step, standoff)):
        assert boundary.goal_step(obs, step, standoff, inner, mp) == \
            oracles.goal_step_reference(obs, step, standoff, inner, mp)
    for near in (0.0, standoff + step):
        got = boundary.free_travel(obs, standoff, inner, near)
        want = oracles.free_travel_reference(obs, standoff, inner, near)
        assert got == want or (math.isnan(got) and math.isnan(want))


def test_numpy_trig_is_elementwise():
    """The kernels index numpy's cos of the whole ring where the numpy forms take cos of a
    subset: the same values, as long as numpy's cos is elementwise (checked here)."""
    rng = np.random.default_rng(3)
    for n in (8, 72, 360, 1000):
        a = np.arange(n) * (2 * math.pi / n)
        for _ in range(20):
            m = rng.random(n) < rng.random()
            assert np.array_equal(np.cos(a[m]), np.cos(a)[m])
            assert np.array_equal(np.sin(a[m]), np.sin(a)[m])


@settings(max_examples=300, deadline=None)
@given(rings, st.floats(0.3, 3.0), st.floats(0.01, 0.5), st.floats(0.0, 0.2),
       st.integers(0, 2**32 - 1))
def test_range_breaks_match_the_numpy_form(n, max_range, gap, tolerance, seed):
    from nspmr.planners.bug import tangentbug as tb

    obs = random_scan(n, max_range, seed)
    assert np.array_equal(tb.range_breaks(obs, gap, tolerance),
                          oracles.range_breaks_reference(obs, gap, tolerance))


@settings(max_examples=300, deadline=None)
@given(rings, st.floats(0.3, 3.0), st.floats(0.05, 0.6), st.integers(0, 2**32 - 1),
       st.sampled_from([0.0, 0.3]), st.sampled_from([0.0, 0.087]))
def test_free_lengths_match_the_numpy_form(n, max_range, standoff, seed, ignore, widen):
    from nspmr.planners.bug import tangentbug as tb

    obs = random_scan(n, max_range, seed)
    rng = np.random.default_rng(seed + 1)
    angles = np.append(obs.angles[rng.random(n) < 0.3], obs.goal_bearing)
    base = rng.uniform(-0.2, 1.5 * max_range, len(angles))
    inner = standoff * 0.8
    got = tb.free_lengths(obs, angles, base, standoff, inner, ignore, widen)
    want = oracles.free_lengths_reference(obs, angles, base, standoff, inner, ignore, widen)
    assert np.array_equal(got, want)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 40), st.integers(1, 64), st.floats(0.01, 2.0), st.integers(0, 2**32 - 1))
def test_visbug_nearest_matches_the_numpy_form(m, k, reach, seed):
    from nspmr.planners.bug.visbug import _View

    rng = np.random.default_rng(seed)
    ax, ay, bx, by = (rng.uniform(-2, 2, m) for _ in range(4))
    if m and seed % 2:
        bx[: m // 2], by[: m // 2] = ax[: m // 2], ay[: m // 2]      # degenerate: points
    x, y = rng.uniform(-1, 1, k), rng.uniform(-1, 1, k)
    got = _View._nearest(x, y, ax, ay, bx, by, reach)
    want = oracles.nearest_reference(x, y, ax, ay, bx, by, reach)
    assert np.array_equal(got, want)


@settings(max_examples=300, deadline=None)
@given(rings, st.floats(0.3, 3.0), st.integers(0, 2**32 - 1),
       st.sampled_from([math.inf, 0.5, 2.0, 5.0]))
def test_tangentbug_reach_matches_the_numpy_form(n, max_range, seed, limit):
    from nspmr.planners.bug.tangentbug import TangentBug

    obs = random_scan(n, max_range, seed)
    p = TangentBug(step=0.2, sensor_range=max_range, rays=n)
    p.reset(obs.position, obs.goal)
    compiled = ltg.reach(obs, p.goal, p.standoff, boundary.free_clearance(p.standoff, p.pitch),
                         limit)
    for got, want in zip(compiled, oracles.reach_reference(obs, p.goal, p.standoff, p.pitch, limit)):
        assert np.array_equal(got, want)


@settings(max_examples=200, deadline=None)
@given(rings, st.floats(0.3, 3.0), st.floats(0.05, 0.6), st.integers(0, 2**32 - 1),
       st.integers(1, 64))
def test_visbug_verdicts_match_the_numpy_form(n, max_range, standoff, seed, k):
    from nspmr.planners.bug.visbug import _View

    obs = random_scan(n, max_range, seed)
    view = _View(obs, standoff, standoff * 0.8)
    rng = np.random.default_rng(seed + 7)
    x, y = rng.uniform(-max_range, max_range, k), rng.uniform(-max_range, max_range, k)
    assert np.array_equal(view.verdicts(x, y), oracles.verdicts_reference(view, x, y))
