"""Field D*: ComputeCost's interpolation, safe runs, and paths no longer than D* Lite's."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import (
    DEV_PAIRS,
    assert_collision_free,
    readable_core,  # noqa: E402,F401
    requires_movingai,
)
from nspmr.planners import PLANNERS
from nspmr.planners.search.dstar_lite import AXIS, DIAG, DN, INF
from nspmr.planners.search.dstar_lite import vertex as V
from nspmr.planners.search.field_dstar import ALPHA, PAIRS, FieldDStar
from nspmr.world.maps import load_movingai_scen

# this module tests the readable core (its dicts and methods); the compiled twin is held
# to it by tests/planners/test_search_twin.py
pytestmark = pytest.mark.usefixtures("readable_core")

REACHED = nspmr.Status.REACHED


def test_field_dstar_is_registered_as_a_baseline():
    assert PLANNERS["field-dstar"] is FieldDStar
    assert nspmr.make_planner("field-dstar:rays=8").rays == 8


def test_the_heuristic_is_scaled_so_that_keys_stay_monotone():
    """The docstring's bound: 1 - 2 ALPHA must stay positive (0.1 cell with 0.45)."""
    assert 0 < ALPHA < 0.5
    p = FieldDStar(step=0.2, sensor_range=1.0)
    p.reset((0.0, 0.0), (5.0, 5.0))
    assert p.h(V(0, 0), V(3, 4)) == math.floor(AXIS * ALPHA * 5.0)
    assert p.h(V(0, 0), V(0, 0)) == 0


@settings(max_examples=80, deadline=None)
@given(st.lists(st.integers(0, 6 * AXIS), min_size=8, max_size=8),
       st.integers(-40, 40), st.integers(-40, 40))
def test_a_lowered_rhs_never_gets_a_key_below_the_expanded_vertex(gs, si, sj):
    """Monotone keys (the docstring's proof): for any g values around s, the rhs through
    a neighbour u, with u's g as the lower bound of every other neighbour's, has a key no
    smaller than u's own."""
    p = FieldDStar(step=0.2, sensor_range=1.0)
    p.reset((si * 0.1, sj * 0.1), (9.0, 9.0))
    p.box = (-60, -60, 60, 60)
    s = V(0, 0)
    for k, d in enumerate(DN):
        p.g[s + d] = gs[k]
    for ka, kd in PAIRS:
        v, _ = p.compute_cost(s, ka, kd)
        if v == INF:
            continue
        p.rhs[s] = v
        # the end of the pair the value leans on with the lower key is the one expanded last
        # in a monotone order: the key of s is not below the smaller of the two keys'
        k_s = p.calculate_key(s)[0]
        ends = [p.g[s + DN[k]] + p.h(p.s_start, s + DN[k]) + p.k_m for k in (ka, kd)]
        assert k_s >= min(ends)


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


def test_an_unreachable_goal_is_proven_like_dstar_lites():
    """rhs(s_start) infinite: every D* Lite move is a Field D* move, so the verdict is
    D* Lite's proven ``unreachable`` (corridor, walled-goal), not a heuristic stop."""
    for name in ("corridor", "walled-goal"):
        fd, dl = nspmr.simulate(name, "field-dstar"), nspmr.simulate(name, "dstar-lite")
        assert fd.status is dl.status is nspmr.Status.UNREACHABLE, (name, fd.message)


def test_bad_options_are_refused_with_the_planners_own_name(capsys):
    from nspmr.cli import main
    for argv, needle in ((["run", "paper-1", "-p", "field-dstar:rays=12"],
                          "field-dstar: rays: needs a multiple of 8 rays"),
                         (["run", "paper-1", "-p", "field-dstar:cell=0"], "cell")):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err


def test_a_broken_invariant_is_an_error_not_a_heuristic_stop(monkeypatch):
    """rhs(s_start) finite but no successor: a broken invariant (status ``error``, as in
    dstar-lite), never ``gave_up``."""
    monkeypatch.setattr(FieldDStar, "next_point", lambda self, here, p, at_node: None)
    monkeypatch.setattr(FieldDStar, "choose", lambda self: -1)
    r = nspmr.simulate("crossing", FieldDStar())
    assert r.status is nspmr.Status.ERROR and "no successor" in r.message, r.message


@pytest.mark.parametrize("script, args, needle", [
    ("nspmr_m_vs_baselines.py", ["--planners", "bogus", "--report-only"], "--planners"),
    ("nspmr_m_vs_baselines.py", ["--report-only", "--db", "/nonexistent/x.sqlite"], "x.sqlite"),
    ("field_dstar_vs_dstar_lite.py", ["--rays", "12"], "--rays")])
def test_the_comparison_scripts_refuse_bad_input_in_one_line(script, args, needle):
    import pathlib
    import subprocess
    import sys
    path = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / script
    p = subprocess.run([sys.executable, str(path), *args], capture_output=True, text=True,
                       timeout=60)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1, p.stderr
    assert lines[0].startswith("error: ") and needle in lines[0]
