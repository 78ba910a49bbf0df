"""The Gymnasium environment nspmr/Navigate-v0 (the [gym] extra)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import nspmr  # noqa: E402
import nspmr.envs  # noqa: E402
from helpers import DEV_PAIRS, collision_free, requires_movingai  # noqa: E402
from nspmr.envs.navigate import NavigateEnv  # noqa: E402


def drive(env, planner="nspmr", seed=0):
    """A planner through PlannerPolicy: it sees only the env's observations."""
    policy = nspmr.envs.PlannerPolicy(planner, env)
    obs, info = env.reset(seed=seed)
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        done = terminated or truncated
    return info


@pytest.mark.parametrize("action_type", ["lattice", "heading", "move"])
def test_check_env_passes(action_type):
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", action_type=action_type,
                   render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")         # not even a warning
        check_env(env.unwrapped)


def test_the_module_id_form_imports_by_itself():
    env = gym.make("nspmr.envs:nspmr/Navigate-v0", scenario="u-cup")
    assert env.unwrapped.scenario.name == "u-cup"


@pytest.mark.parametrize("name", ["paper-1", "triangles"])
def test_nspmr_through_the_env_takes_the_simulators_path(name):
    ref = nspmr.simulate(name, "nspmr")
    env = gym.make("nspmr/Navigate-v0", scenario=name, max_steps=ref.max_steps)
    info = drive(env)
    assert info["status"] == ref.status.value == "reached"
    assert env.unwrapped.trajectory == ref.trajectory
    assert info["steps"] == ref.steps
    assert abs(info["path_length"] - ref.path_length) < 1e-9


@requires_movingai
def test_nspmr_through_the_env_on_a_map_row():
    mp, sc = DEV_PAIRS[1]
    ref = nspmr.simulate(nspmr.load_scenario(mp, scen=sc, row=3), "nspmr")
    env = gym.make("nspmr/Navigate-v0", scenario=mp, scen=sc, row=3, max_steps=ref.max_steps,
                   max_episode_steps=ref.max_steps)
    info = drive(env)
    assert env.unwrapped.trajectory == ref.trajectory
    assert info["status"] == ref.status.value


def test_observation_and_final_move():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1")
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert obs["ranges"].shape == (8,)
    d, b = obs["goal"]
    assert d == pytest.approx(math.hypot(25, 25)) and b == pytest.approx(math.pi / 4)
    # from next to the goal, any action ends on it: the env makes NSPMR's last straight move
    u = env.unwrapped
    u.position = u.belief = (24.95, 24.93)
    obs = u._observe()
    obs, reward, terminated, truncated, info = env.step(4)     # "west", ignored
    assert terminated and not truncated and info["status"] == "reached"
    assert u.position == (25.0, 25.0)
    assert reward == pytest.approx(100.0 - math.hypot(0.05, 0.07))


def test_collision_terminates_and_is_penalised():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", collision_penalty=7.0)
    env.reset(seed=0)
    u = env.unwrapped
    for _ in range(200):
        # north to y = 5, then east into paper-1's first box (x from 5.8 m, y 1 to 9.8 m)
        action = 2 if u.position[1] < 5.0 else 0
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated:
            break
    assert terminated and info["status"] == "collision" and reward == -7.0
    assert u.position[0] < 5.8 and u.position[1] == pytest.approx(5.0)
    assert collision_free(u.scenario, u.trajectory)[0]     # the touching move was not made
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_truncated_on_the_step_limit():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", max_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step(1)
    assert truncated and not terminated and info["status"] == "step_limit"
    assert reward == pytest.approx(-0.1 * math.sqrt(2))


def test_heading_actions_move_half_a_step():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", action_type="heading")
    env.reset(seed=0)
    obs, reward, *_ = env.step(np.array([0.5], dtype=np.float32))        # north
    assert env.unwrapped.position == pytest.approx((0.0, 0.1))
    assert reward == pytest.approx(-0.1)


def test_seeded_noise_and_suites():
    def episode(env, seed):
        obs, _ = env.reset(seed=seed)
        out = [obs["ranges"].copy()]
        for _ in range(10):
            obs, reward, terminated, truncated, info = env.step(1)
            out.append(obs["ranges"].copy())
            if terminated or truncated:
                break
        return np.array(out), env.unwrapped.scenario.name

    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", noise="range_sigma=0.05")
    a, _ = episode(env, 3)
    b, _ = episode(env, 3)
    c, _ = episode(env, 4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    suite = gym.make("nspmr/Navigate-v0", scenario="suite:indoor")
    (x, n1), (y, n2), (_, n3) = episode(suite, 1), episode(suite, 1), episode(suite, 2)
    assert n1 == n2 and np.array_equal(x, y) and n3 != n1


def test_odometry_noise_drifts_the_true_position():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", noise={"heading_sigma": 5.0})
    env.reset(seed=0)
    for _ in range(20):
        obs, r, term, trunc, info = env.step(1)
    assert info["position"] == pytest.approx((2.0, 2.0))        # what it believes
    assert info["true_position"] != pytest.approx((2.0, 2.0))


def test_rgb_array_render():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(30):
        env.step(1)
    later = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.std() > 10                      # not blank
    assert (first != later).any()                # the path was drawn


def test_bad_arguments():
    with pytest.raises(ValueError, match="action_type"):
        NavigateEnv(action_type="wheels")
    with pytest.raises(ValueError, match="suite"):
        NavigateEnv(scenario="suite:nowhere")
    with pytest.raises(nspmr.ScenarioError):
        NavigateEnv(scenario="no-such-world")
    env = NavigateEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="0..7"):
        env.step(9)


def test_human_render_draws_into_a_matplotlib_figure():
    import matplotlib
    import matplotlib.pyplot as plt

    matplotlib.use("Agg")                       # headless here; a desktop shows the window
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", render_mode="human")
    env.reset(seed=0)
    env.step(1)
    fig, image = env.unwrapped._window
    assert plt.fignum_exists(fig.number) and image.get_array().shape[2] == 3
    env.close()
    assert not plt.fignum_exists(fig.number)


# -- issue 22: episode length, dtypes, the policy adapter, rendering, the import hint -------------

def test_registered_with_a_time_limit_that_truncates():
    assert gym.spec("nspmr/Navigate-v0").max_episode_steps == nspmr.envs.MAX_EPISODE_STEPS
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", max_episode_steps=7)
    env.reset(seed=0)
    for k in range(7):
        obs, reward, terminated, truncated, info = env.step(2 if k % 2 else 6)   # north, south
        assert not terminated
    assert truncated and k == 6            # TimeLimit, long before the simulator's own bound
    assert env.unwrapped.max_steps > 1000 * nspmr.envs.MAX_EPISODE_STEPS / 10


@pytest.mark.parametrize("action_type", ["lattice", "heading", "move"])
def test_observations_and_continuous_actions_are_float64(action_type):
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", action_type=action_type)
    obs, _ = env.reset(seed=0)
    for key, space in env.observation_space.spaces.items():
        assert space.dtype == np.float64 and obs[key].dtype == np.float64, key
    if action_type != "lattice":
        assert env.action_space.dtype == np.float64
    assert obs["goal_range"][0] == pytest.approx(1.0)      # nothing between start and goal at 1 m


@pytest.mark.parametrize("planner", ["bug2", "tangentbug", "nspmr-m"])
def test_any_planner_through_the_policy_with_move_actions(planner):
    """Off-lattice planners drive the env with move actions and walk simulate's path."""
    ref = nspmr.simulate("paper-1", planner, rays=8)
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", action_type="move", rays=8)
    info = drive(env, planner)
    assert info["status"] == ref.status.value == "reached"
    assert info["steps"] == ref.steps
    assert np.allclose(env.unwrapped.trajectory, ref.trajectory, atol=1e-9)


def test_dstar_lite_through_the_policy_on_the_lattice():
    ref = nspmr.simulate("paper-1", "dstar-lite", rays=8)
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1")
    info = drive(env, "dstar-lite")
    assert info["status"] == "reached" and env.unwrapped.trajectory == ref.trajectory


def test_the_policy_follows_resets_and_splits_long_moves():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", action_type="move", rays=8,
                   max_move=0.05)
    policy = nspmr.envs.PlannerPolicy("bug2", env)
    obs, _ = env.reset(seed=0)
    first = policy(obs)
    assert np.linalg.norm(first) == pytest.approx(1.0)     # one piece of max_move
    for _ in range(3):
        obs, *_ = env.step(policy(obs))
    obs, _ = env.reset(seed=1)
    assert np.array_equal(policy(obs), first)              # a fresh planner for the new episode


def test_the_policy_refuses_what_the_env_cannot_do():
    with pytest.raises(ValueError, match="action_type"):
        nspmr.envs.PlannerPolicy("nspmr", gym.make("nspmr/Navigate-v0", action_type="heading"))
    with pytest.raises(ValueError, match="rays=72"):
        nspmr.envs.PlannerPolicy("bug2", gym.make("nspmr/Navigate-v0", rays=8),
                                 rays=72)
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", rays=8)
    policy = nspmr.envs.PlannerPolicy("bug2", env)          # bug2 leaves the lattice
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="action_type='move'"):
        for _ in range(50):
            obs, *_ = env.step(policy(obs))
    with pytest.raises(nspmr.OptionError):
        nspmr.envs.PlannerPolicy("nspmr:no_such_option=1", env)


def test_the_policy_raises_when_the_planner_stops():
    # dstar-lite proves the corridor's goal unreachable (a Bug planner now shrinks its
    # standoff and tries again first, for longer than this episode)
    env = gym.make("nspmr/Navigate-v0", scenario="corridor", rays=8, action_type="lattice",
                   max_episode_steps=500)
    policy = nspmr.envs.PlannerPolicy("dstar-lite", env)
    obs, _ = env.reset(seed=0)
    with pytest.raises(nspmr.envs.PlannerStopped) as stop:
        for _ in range(500):
            obs, r, terminated, truncated, info = env.step(policy(obs))
            assert not (terminated or truncated)
    assert stop.value.status == "unreachable"
    assert isinstance(stop.value, nspmr.NspmrError)


def test_sync_vector_env():
    n = 3
    venv = gym.vector.SyncVectorEnv(
        [lambda: gym.make("nspmr/Navigate-v0", scenario="paper-1", max_episode_steps=4)
         for _ in range(n)])
    obs, info = venv.reset(seed=[0, 1, 2])
    assert obs["ranges"].shape == (n, 8) and obs["ranges"].dtype == np.float64
    assert obs["goal"].shape == (n, 2) and obs["goal_range"].shape == (n, 1)
    for _ in range(4):
        obs, reward, terminated, truncated, info = venv.step(np.array([1, 2, 0]))
        assert reward.shape == (n,) and venv.observation_space.contains(obs)
    assert truncated.all() and not terminated.any()
    obs, reward, terminated, truncated, info = venv.step(np.array([1, 1, 1]))
    assert (reward == 0).all() and obs["goal"][:, 0] == pytest.approx([math.hypot(25, 25)] * n)
    venv.close()


def test_rgb_frames_are_256_square_drawn_with_numpy_and_cheap():
    import time

    env = gym.make("nspmr/Navigate-v0", scenario="paper-1-dynamic", render_mode="rgb_array")
    env.reset(seed=0)
    u = env.unwrapped
    first = env.render()
    assert first.shape == (256, 256, 3) and first.dtype == np.uint8
    r = u._raster
    # the goal (gold) and an obstacle pixel (grey) where the world puts them
    (c, row), = r.to_pixels(np.array([u.goal]))
    assert (first[int(row), int(c)] == (230, 180, 0)).all()
    (c, row), = r.to_pixels(np.array([[6.5, 5.0]]))         # inside paper-1's first box
    assert (first[int(row), int(c)] == (150, 150, 150)).all()
    cpu = []
    for _ in range(40):
        env.step(1)
        t = time.process_time()
        frame = env.render()
        cpu.append(time.process_time() - t)
    (c, row), = r.to_pixels(np.array([u.position]))
    assert (frame[int(row), int(c)] == (31, 119, 180)).all()   # the robot
    assert (frame != first).any()
    # CPU time, not wall: the machine may be shared.  The target is 20 ms; matplotlib took 170
    assert sorted(cpu)[len(cpu) // 2] < 0.02
    env.close()
    env2 = gym.make("nspmr/Navigate-v0", render_mode="rgb_array", render_size=(96, 64))
    env2.reset(seed=0)
    assert env2.render().shape == (64, 96, 3)


def test_import_without_gymnasium_names_the_extra(monkeypatch):
    import importlib
    import sys

    for mod in [m for m in sys.modules if m == "nspmr.envs" or m.startswith("nspmr.envs.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "gymnasium", None)    # import gymnasium now fails
    with pytest.raises(ImportError) as e:
        importlib.import_module("nspmr.envs")
    assert str(e.value) == ("nspmr.envs needs Gymnasium, which is not installed: "
                            "pip install 'nspmr[gym]'")
    assert not isinstance(e.value, ModuleNotFoundError) and e.value.__cause__ is None
    assert e.value.__suppress_context__
