"""The reference optimum in an episode's final info (issue 19 item 1: the denominator everywhere)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import nspmr  # noqa: E402
import nspmr.envs  # noqa: E402
from nspmr.cli import main  # noqa: E402
from nspmr.envs import optimum_info  # noqa: E402
from nspmr.envs.navigate import NavigateEnv  # noqa: E402
from nspmr.evaluation.optimum import shortest_path  # noqa: E402

KEYS = set(optimum_info.KEYS)


def drive(env, planner="nspmr", seed=0):
    """A planner through PlannerPolicy; every step's info, the last one last."""
    policy = nspmr.envs.PlannerPolicy(planner, env)
    obs, info = env.reset(seed=seed)
    infos = [info]
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        infos.append(info)
        done = terminated or truncated
    return infos


@pytest.fixture
def calls(monkeypatch):
    """Count the optimum's computations (the real ones)."""
    made = []

    def counted(scenario, budget=None):
        made.append((scenario.name, budget))
        return shortest_path(scenario, budget)

    monkeypatch.setattr(optimum_info, "shortest_path", counted)
    return made


def test_the_final_info_has_the_optimum_nspmr_run_prints(capsys):
    assert main(["run", "paper-1", "-p", "nspmr", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    ref = nspmr.simulate("paper-1", "nspmr")
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", max_steps=ref.max_steps)
    infos = drive(env)
    last = infos[-1]
    assert last["status"] == "reached" == cli["status"]
    assert last["optimal_length"] == cli["optimal_length"]          # the same computation
    assert cli["optimal_length"] == pytest.approx(36.3177147, abs=1e-6)
    assert last["optimum_note"] is None and "optimum_not_computed" not in cli
    assert last["path_length"] == pytest.approx(cli["path_length"], abs=1e-9)
    assert last["length_over_optimum"] == last["path_length"] / last["optimal_length"]
    assert 1.0 < last["length_over_optimum"] < 1.1
    assert all(not KEYS & set(i) for i in infos[:-1])              # only when the episode ends


def test_computed_once_per_world_only_when_an_episode_ends(calls):
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", max_episode_steps=3)
    for seed in (0, 1):
        env.reset(seed=seed)
        for _ in range(2):
            info = env.step(1)[4]
            assert not KEYS & set(info)
        assert calls == [] or seed == 1                             # lazily: not before the end
        obs, reward, terminated, truncated, info = env.step(1)
        assert truncated and info["optimal_length"] == pytest.approx(36.3177147, abs=1e-6)
    assert calls == [("paper-1", env.unwrapped.optimum_budget)]     # once over two episodes


def test_a_suite_gets_the_optimum_of_each_new_world(calls):
    env = gym.make("nspmr/Navigate-v0", scenario="suite:random", max_episode_steps=1)
    got = []
    for seed in (0, 1):
        env.reset(seed=seed)
        got.append(env.step(0)[4]["optimal_length"])
        want = shortest_path(env.unwrapped.scenario)
        assert got[-1] == (want.length if want.reachable else None)
    assert len(calls) == 2


def test_a_time_limit_truncation_carries_it_and_no_ratio():
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", max_episode_steps=4)
    env.reset(seed=0)
    for _ in range(4):
        obs, reward, terminated, truncated, info = env.step(2)
    assert truncated and not terminated and info["status"] == "running"
    assert info["optimal_length"] == shortest_path(nspmr.load_scenario("paper-1")).length
    assert info["optimum_note"] is None and info["length_over_optimum"] is None


def test_the_envs_own_ends_carry_it_without_the_wrapper():
    env = NavigateEnv(scenario="paper-1", max_steps=5)                # no gym.make, no wrappers
    env.reset(seed=0)
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step(1)
    assert truncated and info["status"] == "step_limit"
    assert info["optimal_length"] == pytest.approx(36.3177147, abs=1e-6)
    assert info["length_over_optimum"] is None
    env = NavigateEnv(scenario="paper-1")
    env.reset(seed=0)
    for _ in range(200):            # north to y = 5, then east into paper-1's first box
        obs, reward, terminated, truncated, info = env.step(2 if env.position[1] < 5.0 else 0)
        if terminated:
            break
    assert terminated and info["status"] == "collision" and info["length_over_optimum"] is None
    assert info["optimal_length"] is not None


def test_an_unreachable_goal_has_no_optimum_and_no_note():
    want = shortest_path(nspmr.load_scenario("walled-goal"))
    assert want.computed and not want.reachable
    env = gym.make("nspmr/Navigate-v0", scenario="walled-goal", max_episode_steps=1)
    env.reset(seed=0)
    info = env.step(0)[4]
    assert info["optimal_length"] is None and info["optimum_note"] is None
    assert info["length_over_optimum"] is None


def test_a_failing_optimum_is_none_with_the_reason_and_step_does_not_raise(monkeypatch):
    def broken(scenario, budget=None):
        raise MemoryError("Unable to allocate 37.3 GiB")

    monkeypatch.setattr(optimum_info, "shortest_path", broken)
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1", max_episode_steps=1)
    env.reset(seed=0)
    info = env.step(1)[4]
    assert info["optimal_length"] is None and info["length_over_optimum"] is None
    assert "MemoryError" in info["optimum_note"] and "37.3 GiB" in info["optimum_note"]


def test_past_its_budget_the_note_says_so():
    env = NavigateEnv(scenario="paper-1", max_steps=1, optimum_budget=1e-9)
    env.reset(seed=0)
    info = env.step(1)[4]
    assert info["optimal_length"] is None and info["length_over_optimum"] is None
    assert "time budget" in info["optimum_note"]
    assert env.optimum().reason == info["optimum_note"] and not env.optimum().computed


def test_the_budget_is_checked_like_a_flag():
    for bad in (0, -1.0, math.nan, "2"):
        with pytest.raises(nspmr.InputError, match="optimum_budget"):
            NavigateEnv(optimum_budget=bad)
    assert NavigateEnv().optimum_budget == 20.0


def test_sync_vector_env_batches_the_final_optimum():
    n = 2
    venv = gym.vector.SyncVectorEnv(
        [lambda: gym.make("nspmr/Navigate-v0", scenario="paper-1", max_episode_steps=3)
         for _ in range(n)])
    venv.reset(seed=[0, 1])
    for _ in range(3):
        obs, reward, terminated, truncated, info = venv.step(np.array([1, 2]))
    assert truncated.all() and info["_optimal_length"].all()
    assert info["optimal_length"] == pytest.approx([36.3177147] * n, abs=1e-6)
    venv.close()
