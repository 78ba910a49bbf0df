"""Field D*: ComputeCost's interpolation, safe runs, and paths no longer than D* Lite's."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from nspmr.planners import PLANNERS
from nspmr.planners._field_dstar import PAIRS, FieldDStar
from nspmr.planners.dstar_lite import AXIS, DIAG, DN, INF
from nspmr.planners.dstar_lite import vertex as V
from nspmr.world.maps import load_movingai_scen

from helpers import DEV_PAIRS, assert_collision_free, requires_movingai

REACHED = nspmr.Status.REACHED


def test_field_dstar_is_not_registered_yet():
    """Not in PLANNERS until it is fast enough for paper-1 (see docs/search.md): every
    registered planner runs paper-1 in the tests."""
    assert "field-dstar" not in PLANNERS and FieldDStar.name == "field-dstar"


@settings(max_examples=60)
@given(st.integers(0, 3 * AXIS), st.integers(0, 3 * AXIS), st.sampled_from(PAIRS))
def test_compute_cost_is_the_minimum_over_the_edge_of_the_interpolated_cost(g1, g2, pair):
    """Fig. 5 on a free square: the closed form equals a brute-force minimum over y."""
    p = FieldDStar(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (5.0, 5.0))
    p.box = (-5, -5, 5, 5)
    s = V(0, 0)
    ka, kd = pair
    p.g[s + DN[ka]], p.g[s + DN[kd]] = g1, g2
    value, y = p.compute_cost(s, ka, kd)
    brute = min(AXIS * math.hypot(1.0, t / 1000) + (1 - t / 1000) * g1 + t / 1000 * g2
                for t in range(1001))
    assert value <= AXIS + g1 and value <= DIAG + g2          # never worse than D* Lite
    assert value == pytest.approx(min(brute, AXIS + g1, DIAG + g2), abs=2.0)
    assert 0.0 <= y <= 1.0


def test_compute_cost_through_a_blocked_square_is_dstar_lites_move():
    p = FieldDStar(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (5.0, 5.0))
    p.box = (-5, -5, 5, 5)
    s = V(0, 0)
    p.g[V(1, 0)], p.g[V(1, 1)] = 2 * AXIS, AXIS
    assert p.compute_cost(s, 0, 1)[0] < 2 * AXIS + AXIS          # interpolated: cheaper
    p.blocked.add(V(0, 1))                                     # a corner cell of the square
    p.close(V(0, 1))
    assert p.compute_cost(s, 0, 1) == (3 * AXIS, 0.0)          # only the side to (1, 0)
    assert p.compute_cost(s, 2, 1)[0] == INF                   # its own cell is blocked


def _sample():
    out = []
    for m, s in DEV_PAIRS:
        n = len(load_movingai_scen(s))
        out += [(m, s, row) for row in range(0, n, max(1, n // 4))]
    return out


@requires_movingai
def test_on_the_small_dev_maps_field_dstar_reaches_every_goal_and_is_shorter_on_average():
    """A seeded sample (every k-th row of the three small dev maps): all reached, no
    collision, and the mean path no longer than D* Lite's (it is any-angle)."""
    fd, dl = [], []
    for m, s, row in _sample():
        scen = nspmr.load_scenario(m, scen=s, row=row)
        r = nspmr.simulate(scen, FieldDStar(step=scen.robot.step,
                                            sensor_range=scen.sensor_range))
        assert r.status is REACHED, (m, row, r.message)
        assert_collision_free(scen, r)
        fd.append(r.path_length)
        dl.append(nspmr.simulate(scen, "dstar-lite").path_length)
    assert sum(fd) / len(fd) <= sum(dl) / len(dl)
