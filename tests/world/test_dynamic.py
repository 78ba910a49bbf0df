"""Moving obstacles, waiting, noise, and animations."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nspmr
from helpers import assert_collision_free
from nspmr.cli import main
from nspmr.planners.base import Action, Planner
from nspmr.sim.noise import Noise
from nspmr.sim.simulator import Run, run
from nspmr.world import PolygonWorld
from nspmr.world.dynamic import DynamicWorld, MovingObstacle

BOX = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
CAUTIOUS = dict(forget_after=5.0, caution=0.3)


def test_motions():
    drift = MovingObstacle(BOX, velocity=(1.0, 0.5))
    assert drift.offset(2.0) == (2.0, 1.0)
    shuttle = MovingObstacle(BOX, velocity=(2.0, 0.0), period=4.0)
    assert shuttle.offset(0.0) == (0.0, 0.0)
    assert shuttle.offset(2.0) == pytest.approx((4.0, 0.0))
    assert shuttle.offset(3.0) == pytest.approx((2.0, 0.0))
    assert shuttle.offset(4.0) == pytest.approx((0.0, 0.0))
    loop = MovingObstacle(BOX, waypoints=((0.0, 0.0), (3.0, 0.0), (3.0, 4.0)), speed=2.0)
    assert loop.offset(1.5) == pytest.approx((3.0, 0.0))
    assert loop.offset(12.0 / 2.0) == pytest.approx((0.0, 0.0))   # loop of 3 + 4 + 5 = 12 m


@settings(max_examples=60)
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(0, 100))
def test_bouncing_stays_inside_the_bounds(vx, vy, t):
    bounds = ((-2.0, -3.0), (6.0, 4.0))
    m = MovingObstacle(BOX, velocity=(vx, vy), bounce=True, bounds=bounds)
    xs, ys = zip(*m.at(t))
    assert min(xs) >= -2.0 - 1e-9 and max(xs) <= 6.0 + 1e-9
    assert min(ys) >= -3.0 - 1e-9 and max(ys) <= 4.0 + 1e-9


def dyn_world(mover):
    return DynamicWorld(PolygonWorld([], ((-10.0, -10.0), (10.0, 10.0))), [mover])


def test_rays_see_movers_where_they_are_then():
    w = dyn_world(MovingObstacle(((2.0, -0.5), (3.0, -0.5), (3.0, 0.5), (2.0, 0.5)),
                                 velocity=(0.0, 1.0)))
    east = (np.array([1.0]), np.array([0.0]))
    assert w.ray_distances((0.0, 0.0), *east, 5.0, 0.0)[0] == pytest.approx(2.0)
    assert w.ray_distances((0.0, 0.0), *east, 5.0, 1.0)[0] == pytest.approx(5.0)   # moved away


def test_swept_check_catches_a_crossing_mover():
    # a box crossing the x axis at x in [4, 5], moving up at 2 m/s, below the axis at t = 0
    m = MovingObstacle(((4.0, -2.0), (5.0, -2.0), (5.0, -1.0), (4.0, -1.0)), velocity=(0.0, 2.0))
    w = dyn_world(m)
    # the robot crosses x in [4, 5] between t = 0.4 and 0.5 s, when the box spans y in [-1.2, 0]
    assert w.collides((0.0, 0.0), (10.0, 0.0), 0.0, 1.0)
    assert w.contact((0.0, 0.0), (10.0, 0.0), 0.0, 1.0)[0] == 0
    # earlier, the box is still below the axis: free
    assert not w.collides((0.0, 0.0), (9.0, 0.0), 0.0, 0.2)
    # a robot standing still where the box passes is hit too
    hit = w.contact((4.5, 0.0), (4.5, 0.0), 0.0, 2.0)
    assert hit is not None and hit[1] == pytest.approx(0.5, abs=0.02)


class Waiter(Planner):
    """Waits for ``n`` seconds, then goes straight to the goal (for the tests)."""

    name = "waiter"

    def __init__(self, n):
        super().__init__(step=0.5, sensor_range=1.0)
        self.n = n

    def reset(self, start, goal):
        super().reset(start, goal)
        self.goal = goal

    def act(self, obs):
        if obs.time < self.n:
            return Action.stay(0.25)
        return Action.move_to(self.goal)


def test_waiting_lets_the_mover_pass_and_a_hit_is_recorded():
    m = MovingObstacle(((4.0, -2.0), (5.0, -2.0), (5.0, -1.0), (4.0, -1.0)), velocity=(0.0, 2.0))
    world = dyn_world(m)
    go = run(Run(world=world, start=(0.0, 0.0), goal=(8.0, 0.0), speed=10.0), Waiter(0.4))
    assert go.status is nspmr.Status.COLLISION
    assert "moving obstacle 0" in go.message
    assert any(e.kind == "collision" and "dynamic_obstacles[0]" in e.note for e in go.events)
    later = run(Run(world=world, start=(0.0, 0.0), goal=(8.0, 0.0), speed=10.0), Waiter(2.0))
    assert later.reached
    assert later.travel_time_s == pytest.approx(2.0 + 0.8)
    assert later.trajectory[1] == later.trajectory[0]         # a wait is a step in place


def assert_clear_of_movers(scen, r, dt=0.002):
    """Independent check: sample each move in time and test the mover polygons with shapely.

    A point meets a moving polygon at time t exactly when the point, shifted
    back by the polygon's displacement at t, meets the polygon where it was at
    t = 0: that makes the check one vectorised shapely call per obstacle.
    """
    xs, ys, ts = [], [], []
    for (a, b), (t0, t1) in zip(zip(r.trajectory, r.trajectory[1:]), zip(r.times, r.times[1:])):
        n = max(1, int((t1 - t0) / dt))
        f = np.linspace(0.0, 1.0, n + 1)
        xs.append(a[0] + f * (b[0] - a[0]))
        ys.append(a[1] + f * (b[1] - a[1]))
        ts.append(t0 + f * (t1 - t0))
    x, y, t = np.concatenate(xs), np.concatenate(ys), np.concatenate(ts)
    for i, m in enumerate(scen.dynamic_obstacles):
        off = np.array([m.offset(v) for v in t])
        poly = shapely.Polygon(m.polygon)
        shapely.prepare(poly)
        hit = shapely.intersects_xy(poly, x - off[:, 0], y - off[:, 1])
        assert not hit.any(), (i, t[hit][:3])


@pytest.mark.parametrize("name", ["crossing", "corridor", "paper-1-dynamic"])
def test_cautious_nspmr_crosses_every_dynamic_world(name):
    scen = nspmr.load_scenario(name)
    r = nspmr.simulate(scen, "nspmr", **CAUTIOUS)
    assert r.status is nspmr.Status.REACHED, r.message
    assert_collision_free(scen, r)
    assert_clear_of_movers(scen, r)


def test_the_faithful_static_nspmr_gives_up_at_the_closed_door():
    scen = nspmr.load_scenario("corridor")
    faithful = nspmr.simulate(scen, "nspmr")
    assert faithful.status is nspmr.Status.UNREACHABLE
    assert faithful.travel_time_s < 90.0                      # the door opens at 90 s
    forgetting = nspmr.simulate(scen, "nspmr", forget_after=5.0)
    assert forgetting.reached and forgetting.travel_time_s > 90.0
    assert any(e.kind == "forget" for e in forgetting.events)


def test_faithful_nspmr_can_be_hit_while_crossing():
    """No caution, no prediction: a box coming down across its path meets it (a finding)."""
    r = nspmr.simulate("crossing", "nspmr")
    assert r.status is nspmr.Status.COLLISION and "moving obstacle" in r.message


def test_a_seeded_dynamic_suite_ends_cleanly():
    from nspmr.scenarios.generate import dynamic_world

    for seed in range(8):
        scen = dynamic_world(seed)
        assert all(m.max_speed < 10.0 for m in scen.dynamic_obstacles)
        r = nspmr.simulate(scen, "nspmr", **CAUTIOUS)
        assert r.status in (nspmr.Status.REACHED, nspmr.Status.UNREACHABLE,
                            nspmr.Status.COLLISION)
        if r.status is not nspmr.Status.COLLISION:
            assert_clear_of_movers(scen, r, dt=0.005)


DYN = """
start: [0, 0]
goal: [6, 0]
bounds: [[-2, -3], [8, 3]]
obstacles: []
dynamic_obstacles:
  - {MOVER}
"""


@pytest.mark.parametrize("mover, needle", [
    ("{polygon: [[2, 1], [3, 1], [3, 2]]}", "no motion"),
    ("{polygon: [[2, 1], [3, 1], [3, 2]], velocity: [0, 0]}", "no motion"),
    ("{polygon: [[2, 1], [3, 1], [3, 2]], waypoints: [[2, 1], [4, 1]], speed: -1}", "speed"),
    ("{polygon: [[2, 1], [3, 1], [3, 2]], waypoints: [[2, 1]], speed: 1}", "at least two"),
    ("{polygon: [[2, 1], [3, 1], [3, 2]], velocity: [1, 0], period: 0}", "period"),
    ("{polygon: [[2, 1], [3, 1]], velocity: [1, 0]}", "at least 3"),
    ("{polygon: [[-1, -1], [1, -1], [1, 1], [-1, 1]], velocity: [1, 0]}", "inside"),
])
def test_bad_moving_obstacles(tmp_path, capsys, mover, needle):
    path = tmp_path / "d.yaml"
    path.write_text(DYN.replace("{MOVER}", mover))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}") and needle in err[0], err


@pytest.mark.parametrize("noise, needle", [
    ("{range_sigma: -0.1}", "must not be negative"),
    ("{dropout: 1.5}", "[0, 1]"),
    ("{heading_sigma: -1}", "must not be negative"),
    ("{wind: 2}", "unknown key"),
])
def test_bad_noise_in_a_file(tmp_path, capsys, noise, needle):
    path = tmp_path / "n.yaml"
    path.write_text("start: [0, 0]\ngoal: [3, 0]\nobstacles: []\nnoise: " + noise + "\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and needle in err[0], err


def test_range_noise_is_seeded_and_dropout_reads_nothing():
    scen = nspmr.load_scenario("paper-1")
    a = nspmr.simulate(scen, "bug2", noise=Noise(range_sigma=0.03, seed=1))
    b = nspmr.simulate(scen, "bug2", noise=Noise(range_sigma=0.03, seed=1))
    c = nspmr.simulate(scen, "bug2", noise=Noise(range_sigma=0.03, seed=2))
    assert a.trajectory == b.trajectory and a.trajectory != c.trajectory
    from nspmr.sim.noise import NoiseModel
    model = NoiseModel(Noise(dropout=1.0))
    assert np.all(model.ranges(np.array([0.2, 0.5]), 1.0) == 1.0)


def test_odometry_drift_keeps_both_trajectories():
    r = nspmr.simulate("paper-1", "nspmr", noise=Noise(heading_sigma=2.0, scale_sigma=0.02, seed=3))
    assert r.believed_trajectory is not None
    assert len(r.believed_trajectory) == len(r.trajectory)
    gap = math.dist(r.believed_trajectory[-1], r.trajectory[-1])
    assert gap > 0.0
    assert r.believed_trajectory[-1] == (25.0, 25.0)        # it believes it arrived
    if gap <= 0.25:
        assert r.reached
    else:
        assert r.status is nspmr.Status.LOST
    strict = nspmr.simulate("paper-1", "nspmr", goal_tolerance=1e-6,
                            noise=Noise(heading_sigma=2.0, seed=3))
    assert strict.status is nspmr.Status.LOST and "believes" in strict.message


def test_animation_gif_has_frames(tmp_path, capsys):
    from PIL import Image

    gif = tmp_path / "run.gif"
    assert main(["run", "crossing", "-o", "caution=0.3", "--animate", str(gif),
                 "--frames", "40"]) == 0
    im = Image.open(gif)
    assert im.format == "GIF" and im.n_frames >= 20
    assert gif.stat().st_size < 10 * 1024 * 1024
    side = tmp_path / "cmp.gif"
    assert main(["compare", "paper-1", "-p", "nspmr,bug2", "--animate", str(side),
                 "--frames", "30"]) == 0
    im2 = Image.open(side)
    assert im2.n_frames >= 20 and im2.size[0] > im2.size[1]      # two panels side by side


def test_animation_bad_extension(capsys):
    assert main(["run", "paper-1", "--animate", "out.avi"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "out.avi" in err[0] and "unknown animation extension" in err[0]


def test_bench_sweeps_noise_levels(tmp_path, capsys):
    db = str(tmp_path / "n.sqlite")
    assert main(["bench", "--scenario", "paper-1", "-p", "bug2", "--noise", "range_sigma=0.02",
                 "--noise", "heading_sigma=1", "--seeds", "2", "--db", db,
                 "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["report", db]) == 0
    out = capsys.readouterr().out
    assert "| paper-1 | bug2 | heading_sigma=1 | 2 |" in out
    assert "| paper-1 | bug2 | range_sigma=0.02 | 2 |" in out
