"""Issue 20, classes 8 and 12, and issue 19 item 8: arguments bounded and checked everywhere.

The Gym environment and :func:`nspmr.simulate` refuse what the command line refuses, with an
:class:`~nspmr.InputError` naming the argument; every integer flag and ``--timeout`` has an
upper bound (one ``error:`` line, never a numba TypingError or a timer overflow); and
third-party warnings never reach stderr around an ``error:`` line.
"""

import dataclasses
import math
import random

import numpy as np
import pytest
from hostile_cases import scenario_yaml

import nspmr
from nspmr.scenarios.spec import Robot

NAN = math.nan
#: the documented bounds (docs/bad-input.md), as nspmr.core.limits holds them
MAX_STEPS, MAX_TIMEOUT, MAX_FRAMES, MAX_NOISE_SEEDS = 10**9, 1e6, 10_000, 10_000
MAX_ROWS, MAX_WORKERS, MAX_RUN_ID = 10**7, 1_024, 2**63 - 1


def test_the_bounds_are_the_documented_ones():
    from nspmr.core import limits

    assert (limits.MAX_STEPS, limits.MAX_TIMEOUT, limits.MAX_FRAMES, limits.MAX_NOISE_SEEDS,
            limits.MAX_ROWS, limits.MAX_WORKERS, limits.MAX_RUN_ID) == (
        MAX_STEPS, MAX_TIMEOUT, MAX_FRAMES, MAX_NOISE_SEEDS, MAX_ROWS, MAX_WORKERS, MAX_RUN_ID)


@pytest.fixture(scope="module")
def env_class():
    pytest.importorskip("gymnasium")
    from nspmr.envs.navigate import NavigateEnv
    return NavigateEnv


def _paper(**changes):
    s = nspmr.load_scenario("paper-1")
    return dataclasses.replace(s, **changes)


@pytest.mark.parametrize("kwargs, key", [
    ({"goal_tolerance": -1}, "goal_tolerance"),
    ({"goal_tolerance": NAN}, "goal_tolerance"),
    ({"reach_reward": NAN}, "reach_reward"),
    ({"collision_penalty": math.inf}, "collision_penalty"),
    ({"max_steps": True}, "max_steps"),
    ({"max_steps": 0}, "max_steps"),
    ({"max_steps": 10**25}, "max_steps"),
    ({"rays": 0}, "rays"),
    ({"rays": 10**7}, "rays"),
    ({"rays": 8.0}, "rays"),
    ({"noise": 5}, "noise"),
    ({"step": NAN}, "step"),
    ({"sensor_range": -2}, "sensor_range"),
    ({"action_type": "teleport"}, "action_type"),
    ({"render_mode": "ascii"}, "render_mode"),
    ({"scenario": "suite:nowhere"}, "scenario"),
    ({"scenario": "SCEN_NAN_START"}, "scenario.start[0]"),
    ({"scenario": "SCEN_SPEED_0"}, "scenario.robot.speed"),
])
def test_the_env_refuses_nonsense_naming_the_argument(env_class, kwargs, key):
    if kwargs.get("scenario") == "SCEN_NAN_START":
        kwargs = {"scenario": _paper(start=(NAN, 0.0))}
    elif kwargs.get("scenario") == "SCEN_SPEED_0":
        kwargs = {"scenario": _paper(robot=Robot(speed=0))}
    with pytest.raises(nspmr.InputError) as e:
        env_class(**kwargs)
    assert e.value.key == key and str(e.value).startswith("NavigateEnv: "), str(e.value)


def test_the_env_takes_numpy_integers(env_class):
    env = env_class("paper-1", rays=np.int64(72), max_steps=np.int64(5))
    obs, _ = env.reset(seed=0)
    assert obs["ranges"].shape == (72,) and env.max_steps == 5


@pytest.mark.parametrize("kwargs, key", [
    ({"timeout": 1e300}, "timeout"),
    ({"timeout": MAX_TIMEOUT * 2}, "timeout"),
    ({"max_steps": True}, "max_steps"),
    ({"max_steps": 10**25}, "max_steps"),
    ({"goal_tolerance": -1}, "goal_tolerance"),
    ({"scenario": "NAN_START"}, "scenario.start[0]"),
    ({"scenario": "INF_GOAL"}, "scenario.goal[1]"),
    ({"scenario": "SPEED_0"}, "scenario.robot.speed"),
    ({"scenario": "NAN_VERTEX"}, "scenario.obstacles[0]"),
    ({"scenario": "RAYS_0"}, "scenario.sensor_rays"),
])
def test_simulate_refuses_nonsense_naming_the_argument(kwargs, key):
    scen = {"NAN_START": _paper(start=(NAN, 0.0)), "INF_GOAL": _paper(goal=(1.0, math.inf)),
            "SPEED_0": _paper(robot=Robot(speed=0)),
            "NAN_VERTEX": _paper(obstacles=(((0, 0), (1, NAN), (1, 1)),)),
            "RAYS_0": _paper(sensor_rays=0)}.get(kwargs.pop("scenario", None), "paper-1")
    with pytest.raises(nspmr.InputError) as e:
        nspmr.simulate(scen, "bug2", **kwargs)
    assert e.value.key == key and str(e.value).startswith("simulate: "), str(e.value)


def test_simulate_takes_numpy_integers():
    r = nspmr.simulate("paper-1", "bug2", rays=np.int64(72), max_steps=np.int64(40))
    assert r.sensor.rays == 72 and r.steps <= 40


#: each integer flag, a command that takes it, and its upper bound
INTEGER_FLAGS = [
    (["run", "paper-1", "--max-steps"], "--max-steps", MAX_STEPS),
    (["bench", "--scenario", "paper-1", "--db", "x.sqlite", "--max-steps"], "--max-steps",
     MAX_STEPS),
    (["run", "paper-1", "--animate", "a.gif", "--frames"], "--frames", MAX_FRAMES),
    (["run", "m.map", "--scen", "m.scen", "--row"], "--row", MAX_ROWS),
    (["bench", "--scenario", "paper-1", "--db", "x.sqlite", "--seeds"], "--seeds",
     MAX_NOISE_SEEDS),
    (["bench", "--scenario", "paper-1", "--db", "x.sqlite", "--limit"], "--limit", MAX_ROWS),
    (["bench", "--scenario", "paper-1", "--db", "x.sqlite", "--workers"], "--workers",
     MAX_WORKERS),
    (["reproduce", "--out", "r", "--workers"], "--workers", MAX_WORKERS),
    (["show", "x.sqlite"], "RUN_ID", MAX_RUN_ID),
]


def _values(bound: int, seed: int) -> list[str]:
    """The bound plus one, a seeded number of 20 to 40 digits, and 5,000 digits."""
    rng = random.Random(seed)
    return [str(bound + 1), str(rng.randrange(10**19, 10**40)), "7" * 5000]


@pytest.mark.parametrize("argv, flag, bound", INTEGER_FLAGS)
def test_every_integer_flag_has_an_upper_bound(in_tmp, refused, argv, flag, bound):
    for value in _values(bound, seed=len(argv)):
        line = refused(argv + [value], flag, f"{bound:,}", seconds=20)
        assert len(line) < 300


@pytest.mark.parametrize("argv", [["run", "paper-1", "-p", "bug2"],
                                  ["bench", "--scenario", "paper-1", "-p", "bug2", "--db",
                                   "x.sqlite"]])
@pytest.mark.parametrize("value", ["1e10", "1e300", str(MAX_TIMEOUT * 1.5)])
def test_timeout_has_an_upper_bound(in_tmp, refused, argv, value):
    refused(argv + ["--timeout", value], "--timeout", "at most 1e+06 s", seconds=20)


def test_a_timeout_at_the_bound_runs(capsys):
    from nspmr.cli import main
    assert main(["run", "paper-1", "-p", "bug2", "--timeout", str(MAX_TIMEOUT)]) == 0
    assert "reached" in capsys.readouterr().out


def test_a_decompression_bomb_png_is_one_line(tmp_path):
    """12,000 x 12,000 pixels: Pillow warns of a decompression bomb before nspmr refuses the
    map; the command's stderr (a process of its own, as a user runs it) is the error alone."""
    import subprocess
    import sys

    from PIL import Image

    Image.new("1", (12_000, 12_000), 1).save(tmp_path / "bomb.png", optimize=False)
    p = subprocess.run([sys.executable, "-m", "nspmr", "run", "bomb.png", "--resolution",
                        "0.05", "--start", "1,1", "--goal", "2,2"], capture_output=True,
                       text=True, timeout=120, cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1, p.stderr
    assert lines[0].startswith("error: bomb.png: ")


def test_warnings_around_an_error_are_held_back(in_tmp, refused, monkeypatch):
    """A numpy warning and a library's UserWarning, then bad input: stderr holds the error
    line alone (the warnings are shown as Python shows them, unless nspmr holds them)."""
    import sys
    import warnings

    from nspmr.cli import commands

    real = commands._load

    def noisy(args):
        np.float64(1.0) / np.float64(0.0)
        warnings.warn("a third-party library says something", UserWarning, stacklevel=2)
        return real(args)

    def show(message, category, filename, lineno, file=None, line=None):
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))

    monkeypatch.setattr(commands, "_load", noisy)
    (in_tmp / "w.yaml").write_text(scenario_yaml("w"), encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = show             # as outside pytest: to stderr
        refused(["run", "w.yaml", "--start", "2.5,0"], "start", "obstacles[0]")
