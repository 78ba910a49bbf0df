"""A round robot (nav2's robot_radius): every planner, unchanged, keeps its body clear.

The checks are independent of the package's kernels: shapely distances from
each path to the occupied cells' squares and to the polygons.
"""

import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import collision_free, write_ros_map  # noqa: F401 (used below)
from nspmr.api import load_scenario, simulate
from nspmr.cli import main
from nspmr.core.errors import ScenarioError
from nspmr.evaluation.optimum import shortest_path
from nspmr.planners import PLANNERS
from nspmr.scenarios.spec import parse_scenario
from nspmr.world import configspace as cs
from nspmr.world.grid import GridMap

BURGER = 0.105          # TurtleBot3 Burger's radius (m)
# nav2's depot map, read in place from ../shared beside the repository (skipped without it)
DEPOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared",
                     "maps", "ros", "depot.yaml")
requires_depot = pytest.mark.skipif(not os.path.isfile(DEPOT),
                                    reason=f"the nav2 depot map is not at {DEPOT}")


def blocked_squares(grid: GridMap, near) -> shapely.Geometry:
    """The union of the blocked cells' squares (and the border) within 1 m of ``near``."""
    x0, y0 = grid.origin
    res = grid.resolution
    bx0, by0, bx1, by1 = near.bounds
    jj, ii = np.nonzero(grid.blocked)
    cx, cy = x0 + (ii + 0.5) * res, y0 + (jj + 0.5) * res
    keep = (cx > bx0 - 1) & (cx < bx1 + 1) & (cy > by0 - 1) & (cy < by1 + 1)
    boxes = shapely.box(x0 + ii[keep] * res, y0 + jj[keep] * res,
                        x0 + (ii[keep] + 1) * res, y0 + (jj[keep] + 1) * res)
    (gx0, gy0), (gx1, gy1) = grid.bounds()
    return shapely.union_all([*boxes, shapely.box(gx0, gy0, gx1, gy1).exterior])


def clearance(scen, trajectory) -> float:
    """The path's smallest distance to any blocked cell, obstacle or wall (shapely)."""
    path = shapely.LineString(trajectory) if len(trajectory) > 1 else shapely.Point(trajectory[0])
    parts = []
    if scen.grid is not None:
        parts.append(blocked_squares(scen.grid, path))
    parts += [shapely.Polygon(p) for p in scen.obstacles]
    if scen.bounds is not None:
        (x0, y0), (x1, y1) = scen.bounds
        parts.append(shapely.box(x0, y0, x1, y1).exterior)
    return min(path.distance(g) for g in parts)


def keeps_body_clear(scen, radius):
    worst = {}
    for name in PLANNERS:
        r = simulate(scen, name, radius=radius)
        assert r.status.value in ("reached", "unreachable", "gave_up", "step_limit"), \
            (name, r.message)
        worst[name] = clearance(scen, r.trajectory)
        assert worst[name] >= radius, f"{name} comes {worst[name]:.4f} m from an obstacle"
    return worst


@requires_depot
def test_every_planner_keeps_a_burger_clear_on_the_depot_map():
    scen = load_scenario(DEPOT, start=(13.0, 5.5), goal=(20.0, 4.2))
    point = {name: clearance(scen, simulate(scen, name).trajectory) for name in PLANNERS}
    assert min(point.values()) < BURGER          # as a point, some planner grazes a shelf
    keeps_body_clear(scen, BURGER)


def test_every_planner_keeps_a_burger_clear_on_a_ros_map(tmp_path):
    scen = load_scenario(write_ros_map(str(tmp_path)), start=(0.4, 1.5), goal=(3.6, 1.4),
                         unknown="blocked")        # the unknown block is an obstacle here
    point = {name: clearance(scen, simulate(scen, name).trajectory) for name in PLANNERS}
    assert min(point.values()) < BURGER
    assert scen.grid.blocked[3:15, 10:20].all()             # the unknown cells
    keeps_body_clear(scen, BURGER)


def test_a_body_is_a_grown_world_and_nothing_else(tmp_path):
    """The planners are unchanged: a run with a radius is the point robot's run on the
    inflated map."""
    from dataclasses import replace

    scen = load_scenario(write_ros_map(str(tmp_path)), start=(0.4, 1.5), goal=(3.6, 1.4),
                         unknown="blocked")        # the unknown block is an obstacle here
    grown = replace(scen, grid=cs.inflate_grid(scen.grid, BURGER))
    for name in ("nspmr", "bug2", "dstar-lite"):
        a, b = simulate(scen, name, radius=BURGER), simulate(grown, name)
        assert (a.status, a.trajectory) == (b.status, b.trajectory)


def test_polygons_and_walls_keep_their_distance():
    scen = load_scenario("paper-1")
    keeps_body_clear(scen, 0.3)


def test_moving_obstacles_grow_and_keep_their_motion():
    from nspmr.scenarios.generate import SUITES

    scen = SUITES["dynamic"](7)
    radius = 0.2
    for name in ("nspmr", "bug2", "tangentbug"):
        r = simulate(scen, name, radius=radius)
        assert r.status.value != "collision", (name, r.message)
        for p, t in zip(r.trajectory, r.times):
            for m in scen.dynamic_obstacles:
                d = shapely.Polygon(m.at(t)).distance(shapely.Point(p))
                assert d >= radius - 1e-9, (name, p, t, d)
        assert clearance(scen, r.trajectory) >= radius
    for m in scen.dynamic_obstacles:
        g = m.grown(radius)
        for t in (0.0, 1.3, 7.9, 42.0):
            assert g.offset(t) == m.offset(t)
        assert shapely.Polygon(g.polygon).buffer(-radius).covers(shapely.Polygon(m.polygon)
                                                                 .buffer(-1e-9))


def test_radius_zero_is_todays_run():
    scen = load_scenario("paper-1")
    yaml_zero = parse_scenario("start: [0, 0]\ngoal: [4, 0]\nrobot: {radius: 0}\n"
                               "obstacles: [[[1.5, -1], [2.5, -1], [2.5, 1], [1.5, 1]]]")
    for name in PLANNERS:
        a, b = simulate(scen, name), simulate(scen, name, radius=0.0)
        assert (a.status, a.steps, a.trajectory) == (b.status, b.steps, b.trajectory)
    assert yaml_zero.robot.radius == 0.0
    assert "radius" not in yaml_zero.to_dict()["robot"]
    assert shortest_path(scen) == shortest_path(scen.with_overrides(radius=0.0))


def test_the_optimum_is_the_same_bodys(tmp_path):
    scen = load_scenario("paper-1")
    free = shortest_path(scen)
    for radius in (0.1, 0.3):
        body = shortest_path(scen.with_overrides(radius=radius))
        assert free.length < body.length < math.inf
        assert clearance(scen, body.points) >= radius - 1e-9   # it may touch the grown ones
    grid = load_scenario(write_ros_map(str(tmp_path)), start=(0.4, 1.5), goal=(3.6, 1.4))
    sp = shortest_path(grid.with_overrides(radius=BURGER))
    assert shortest_path(grid).length < sp.length < math.inf
    assert clearance(grid, sp.points) >= BURGER


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 0.4), st.sampled_from([0.05, 0.1, 1.0]))
def test_a_point_outside_the_inflated_cells_is_a_radius_from_every_blocked_square(seed, radius,
                                                                                  res):
    rng = np.random.default_rng(seed)
    blocked = rng.random((12, 14)) < 0.08
    grid = GridMap(blocked, res, (0.3, -0.2))
    grown = cs.inflate_grid(grid, radius)
    assert (grown.blocked >= grid.blocked).all()
    (x0, y0), (x1, y1) = grid.bounds()
    squares = shapely.union_all([shapely.box(0.3 + i * res, -0.2 + j * res, 0.3 + (i + 1) * res,
                                             -0.2 + (j + 1) * res)
                                 for j, i in zip(*np.nonzero(blocked))]
                                + [shapely.box(x0, y0, x1, y1).exterior])
    pts = np.column_stack([rng.uniform(x0, x1, 300), rng.uniform(y0, y1, 300)])
    for p in pts:
        if grown.is_free(tuple(p)):
            assert squares.distance(shapely.Point(p)) >= radius


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 1.0))
def test_a_point_outside_a_grown_polygon_is_a_radius_away(seed, radius):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
    rad = rng.uniform(0.5, 2.0, 7)
    poly = list(zip(rad * np.cos(angles), rad * np.sin(angles)))   # star-shaped, simple
    grown = shapely.Polygon(cs.grow_polygon(poly, radius))
    original = shapely.Polygon(poly)
    for p in rng.uniform(-3.5, 3.5, (400, 2)):
        pt = shapely.Point(p)
        if not grown.covers(pt):
            assert original.distance(pt) >= radius


def test_start_or_goal_too_near_is_refused(tmp_path, capsys):
    ros = write_ros_map(str(tmp_path))
    # the pillar's cells span x 1.5-1.7, y 1.8-2.0: 0.05 m from its left side
    for argv, words in (
            (["run", ros, "--start", "1.45,1.9", "--goal", "3.6,1.4", "--radius", "0.105"],
             "start: [1.45, 1.9] is 0.05 m from a blocked cell of the map: closer than the "
             "robot's radius 0.105 m"),
            (["compare", "paper-1", "--radius", "0.105", "--goal", "7,0.95"],
             "goal: [7.0, 0.95] is 0.05 m from obstacles[0]"),
            (["run", "paper-1", "--radius", "-1"], "--radius"),
            (["run", "office", "--radius", "50"], "does not fit between the bounds")):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ") and words in err[0], err
    with pytest.raises(ScenarioError, match="robot.radius"):
        parse_scenario("start: [0, 0]\ngoal: [4, 0]\nrobot: {radius: -0.1}\nobstacles: []")
    with pytest.raises(ScenarioError, match="closer than the robot's radius 0.5"):
        parse_scenario("start: [0, 0]\ngoal: [4, 0]\nrobot: {radius: 0.5}\n"
                       "obstacles: [[[0.3, -1], [1, -1], [1, 1], [0.3, 1]]]")


def test_run_prints_the_radius_and_yaml_carries_it(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text("start: [0, 0]\ngoal: [4, 0]\nrobot: {radius: 0.2}\n"
                    "obstacles: [[[1.5, -1], [2.5, -1], [2.5, 1], [1.5, 1]]]\n")
    assert main(["run", str(path), "-p", "bug2"]) == 0
    out = capsys.readouterr().out
    assert "robot radius  0.2 m" in out and "reached" in out
    scen = load_scenario(str(path))
    assert scen.robot.radius == 0.2 and scen.to_dict()["robot"]["radius"] == 0.2
    r = simulate(scen, "bug2")
    assert clearance(scen, r.trajectory) >= 0.2
    ok, why = collision_free(scen, r.trajectory)
    assert ok, why


def test_bench_sweeps_the_radius(tmp_path, capsys):
    import sqlite3

    db = str(tmp_path / "r.sqlite")
    assert main(["bench", "--scenario", "paper-1", "--planners", "bug2,nspmr", "--radius",
                 "0,0.105", "--db", db, "--no-progress", "--workers", "1"]) == 0
    assert "x 2 robot radii" in capsys.readouterr().out
    with sqlite3.connect(db) as c:
        rows = c.execute("SELECT c.planner, r.radius, r.optimal_length, r.path_length, "
                         "r.task_key FROM runs r JOIN planner_configs c ON c.id = r.config_id "
                         "ORDER BY c.planner, r.radius").fetchall()
    assert [(p, rad) for p, rad, *_ in rows] == [("bug2", 0.0), ("bug2", 0.105),
                                                  ("nspmr", 0.0), ("nspmr", 0.105)]
    scen = load_scenario("paper-1")
    assert rows[0][2] == pytest.approx(shortest_path(scen).length)
    assert rows[1][2] == pytest.approx(shortest_path(scen.with_overrides(radius=0.105)).length)
    assert rows[0][3] == simulate(scen, "bug2").path_length
    assert main(["report", db]) == 0
    text = capsys.readouterr().out
    assert "| paper-1 | bug2 r=0.105 | 1 |" in text and "| paper-1 | bug2 r=0 | 1 |" in text
    # a world too tight for the body is refused before any run
    assert main(["bench", "--scenario", "paper-1", "--planners", "bug2", "--radius", "50",
                 "--db", db, "--no-progress"]) == 2
    assert "closer than the robot's radius 50 m" in capsys.readouterr().err


@pytest.mark.parametrize("value, needle", [
    (-1, "negative"), (float("inf"), "finite"), ("x", "expected a number"), (2e6, "1e+06"),
])
def test_a_bad_robot_radius_is_refused_naming_the_key(value, needle):
    from nspmr.scenarios.spec import scenario_from_dict

    data = {"start": [0, 0], "goal": [5, 5], "obstacles": [], "robot": {"radius": value}}
    with pytest.raises(nspmr.ScenarioError, match="robot.radius") as e:
        scenario_from_dict(data, "t.yaml")
    assert needle in str(e.value)


@pytest.mark.parametrize("value", [-0.1, float("inf"), float("nan"), True, "0.1", 2e6])
def test_simulate_refuses_a_bad_radius(value):
    with pytest.raises(nspmr.InputError, match="radius"):
        nspmr.simulate("paper-1", "bug2", radius=value)
