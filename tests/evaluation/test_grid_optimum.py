"""The any-angle grid optimum: exact, never through a pinch, twin-checked, cached, bounded."""

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import grown_cells_shortest
from nspmr.evaluation import grid_optimum as go
from nspmr.evaluation.optimum import ANY_ANGLE, octile_length, shortest_path
from nspmr.scenarios.spec import Robot, Scenario
from nspmr.world.grid import GridMap


def grid_scenario(blocked, start, goal, res=1.0, radius=0.0):
    grid = GridMap(np.asarray(blocked, dtype=bool), res, (0.0, 0.0), "g")
    return Scenario(name="g", start=start, goal=goal, bounds=grid.bounds(),
                    robot=Robot(step=res, radius=radius), sensor_range=3.0 * res, grid=grid)


@st.composite
def small_grids(draw):
    rows, cols = draw(st.integers(2, 7)), draw(st.integers(2, 7))
    seed = draw(st.integers(0, 10**6))
    density = draw(st.sampled_from([0.15, 0.3, 0.45]))
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows, cols)) < density
    free = np.argwhere(~blocked)
    if len(free) < 2:
        blocked[0, 0] = blocked[-1, -1] = False
        free = np.argwhere(~blocked)
    a, b = rng.choice(len(free), 2, replace=False)
    centres = draw(st.booleans())
    pts = []
    for j, i in (free[a], free[b]):
        off = (0.5, 0.5) if centres else tuple(rng.uniform(0.05, 0.95, 2))
        pts.append((i + off[0], j + off[1]))
    return blocked, pts[0], pts[1], centres


@settings(max_examples=60)
@given(small_grids())
def test_the_optimum_is_the_limit_of_the_grown_cells_and_lies_between_the_bounds(case):
    blocked, start, goal, centres = case
    grid = GridMap(blocked, 1.0, (0.0, 0.0), "g")
    length, points = go.any_angle_path(grid, start, goal)
    truth = grown_cells_shortest(blocked, start, goal, eps=1e-7)
    if math.isinf(truth):
        assert math.isinf(length)
        return
    assert length == pytest.approx(truth, abs=1e-4)
    assert length >= math.dist(start, goal) - 1e-12
    assert sum(math.dist(p, q) for p, q in zip(points, points[1:])) == pytest.approx(length)
    if centres:                                       # the octile path runs centre to centre
        assert length <= octile_length(grid, start, goal) + 1e-9


@settings(max_examples=40)
@given(small_grids())
def test_the_compiled_twin_gives_the_readable_results(case):
    blocked, start, goal, _ = case
    grid = GridMap(blocked, 1.0, (0.0, 0.0), "g")
    compiled = go.any_angle_path(grid, start, goal)
    occ = np.ascontiguousarray(blocked)
    os.environ["NSPMR_REFERENCE"] = "1"
    try:
        readable = go.any_angle_path(grid, start, goal)
        ref_graph = go.corner_graph(occ)
    finally:
        del os.environ["NSPMR_REFERENCE"]
    assert compiled == readable
    graph = go.corner_graph(occ)
    assert np.array_equal(graph.nbrs, ref_graph.nbrs)
    assert np.array_equal(graph.indptr, ref_graph.indptr)


def test_a_pinch_between_diagonal_cells_is_closed():
    # . #        cells (1, 0) and (0, 1) blocked meet at the vertex (1, 1): no way through
    # # .        it, so from (0.5, 0.5) the goal (1.5, 1.5) cannot be reached at all
    blocked = [[False, True], [True, False]]
    assert math.isinf(go.any_angle_path(GridMap(np.array(blocked)), (0.5, 0.5), (1.5, 1.5))[0])
    # a row of three: the pinch at (1, 1) is in the way, the detour goes round the top
    b = np.zeros((3, 3), dtype=bool)
    b[0, 1] = b[1, 0] = True
    length, pts = go.any_angle_path(GridMap(b), (0.5, 0.5), (2.5, 0.5))
    assert math.isinf(length)                         # (0, 0) is walled in by the two
    b = np.zeros((4, 4), dtype=bool)
    b[1, 1] = b[2, 2] = True                          # pinch at vertex (2, 2)
    length, pts = go.any_angle_path(GridMap(b), (1.5, 2.5), (2.5, 1.5))
    assert length > math.dist((1.5, 2.5), (2.5, 1.5)) + 0.1
    assert length == pytest.approx(grown_cells_shortest(b, (1.5, 2.5), (2.5, 1.5), 1e-7),
                                   abs=1e-4)


def test_a_path_may_run_along_a_wall_and_touch_a_corner():
    b = np.zeros((3, 4), dtype=bool)
    b[1, 1:3] = True                                  # a bar of two cells
    length, pts = go.any_angle_path(GridMap(b), (0.5, 1.5), (3.5, 1.5))
    # round the bar's top corners (1, 2) and (3, 2)
    assert length == pytest.approx(2 * math.hypot(0.5, 0.5) + 2.0)
    assert pts[1:-1] == ((1.0, 2.0), (3.0, 2.0)) or pts[1:-1] == ((1.0, 1.0), (3.0, 1.0))


def test_an_open_grid_gives_the_straight_line_below_the_octile_length():
    scen = grid_scenario(np.zeros((16, 16)), (0.25, 0.25), (7.75, 4.25), res=0.5)
    sp = shortest_path(scen)
    assert sp.method == ANY_ANGLE
    assert sp.length == pytest.approx(math.dist(scen.start, scen.goal))
    assert sp.length < octile_length(scen.grid, scen.start, scen.goal)


def test_a_robot_radius_runs_on_the_inflated_cells():
    b = np.zeros((10, 10), dtype=bool)
    b[3:7, 3:7] = True
    point = shortest_path(grid_scenario(b, (1.5, 5.0), (8.5, 5.0)))
    disc = shortest_path(grid_scenario(b, (1.5, 5.0), (8.5, 5.0), radius=0.4))
    assert point.length < disc.length < math.inf


def test_the_corner_graph_is_built_once_per_grid():
    rng = np.random.default_rng(3)
    b = rng.random((40, 40)) < 0.2
    grid = GridMap(b)
    go._CACHE.clear()
    first = go.corner_graph(np.ascontiguousarray(b))
    assert go.corner_graph(b.copy()) is first          # keyed by the cells, not the object
    b2 = b.copy()
    b2[0, 0] = not b2[0, 0]
    assert go.corner_graph(b2) is not first
    go.any_angle_path(grid, (0.5, 39.5), (39.5, 0.5))


def test_a_grid_beyond_the_budget_is_not_computed_with_the_reason(monkeypatch):
    b = np.zeros((40, 40), dtype=bool)
    b[::2, ::2] = True            # 400 single cells: 39 x 39 convex corners off the border
    scen = grid_scenario(b, (1.5, 1.5), (38.5, 39.5))
    go._CACHE.clear()
    monkeypatch.setattr(go, "MAX_CORNERS", 100)
    sp = shortest_path(scen)
    assert not sp.computed and math.isnan(sp.length)
    assert "1,521 convex corners, more than the 100" in sp.reason
    assert sp.to_dict()["reachable"] is None and sp.to_dict()["computed"] is False
    monkeypatch.setattr(go, "MAX_CORNERS", 10**6)
    sp = shortest_path(scen, budget=0.0)               # the build stops at the clock
    assert not sp.computed and "time budget" in sp.reason
