"""Issue 20, classes 8, 10 and 11: misbehaving plugin planners.

In ``run``, a planner that raises in its constructor is one ``error:`` line; events that
are not Events, a non-list ``events``, numpy values in ``stats()``, a target whose
``len()`` raises, a NaN target, a bad wait and a ring above ``MAX_RAYS`` each end the run
with a status (never a traceback, also with ``--json`` and ``--plot``).  A plugin that
calls ``sys.exit()`` at import does not stop nspmr.  ``check_planner`` catches each of
them, within a bound on time.
"""

import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass

import numpy as np
import pytest

import nspmr
from nspmr.cli import main
from nspmr.core.limits import MAX_RAYS
from nspmr.evaluation.conformance import ConformanceError, check_planner
from nspmr.planners import PLANNERS
from nspmr.planners.registry import _VERSIONS, ORIGINS


@dataclass
class Toward(nspmr.Planner):
    """Straight at the goal one step at a time, stopping before a wall."""

    name = "h-toward"
    reference = "tests"

    def act(self, obs):
        d = min(self.step, obs.goal_distance)
        if obs.goal_range < d + 0.05 and obs.goal_range < obs.max_range:
            return nspmr.Action.give_up("blocked")
        a = obs.goal_bearing
        return nspmr.Action.move_to((obs.position[0] + d * math.cos(a),
                                     obs.position[1] + d * math.sin(a)))


class BadLen:
    def __len__(self):
        raise RuntimeError("len() of a hostile target")


def _broken(name, **methods):
    cls = type(f"B_{name}", (Toward,), {"name": f"h-{name}", **methods})
    return dataclass(cls)


def _init(self):
    np.float64(1.0) / np.float64(0.0)             # a numpy warning before the fault
    raise RuntimeError("cannot start")


def _tuple_events(self, obs):
    self.events.append(("hit", obs.position, obs.step))
    return Toward.act(self, obs)


def _int_events(self, obs):
    self.events = 5
    return Toward.act(self, obs)


def _big_sensor(self):
    cfg = nspmr.SensorConfig(8, 1.0)
    object.__setattr__(cfg, "rays", 10**7)          # past the constructor's own check
    return cfg


def _raise(kind):
    def act(self, obs):
        raise kind("planner fault")
    return act


BROKEN = {
    "init": _broken("init", __post_init__=_init),
    "tuples": _broken("tuples", act=_tuple_events),
    "nonlist": _broken("nonlist", act=_int_events),
    "numpy": _broken("numpy", stats=lambda self: {"n": np.int64(3), "f": np.float32(0.5),
                                                  "nan": np.float64("nan"),
                                                  "a": np.arange(3)}),
    "badlen": _broken("badlen", act=lambda self, obs: nspmr.Action(target=BadLen())),
    "nan": _broken("nan", act=lambda self, obs: nspmr.Action(target=(math.nan, 0.0))),
    "inf": _broken("inf", act=lambda self, obs: nspmr.Action(target=(0.0, math.inf))),
    "wait": _broken("wait", act=lambda self, obs: nspmr.Action(wait=-1.0)),
    "flag": _broken("flag", act=lambda self, obs: nspmr.Action(unreachable="yes")),
    "rays": _broken("rays", sensor=_big_sensor),
    "sensor": _broken("sensor", sensor=lambda self: 1 / 0),
    "act": _broken("act", act=_raise(KeyError)),
    "memory": _broken("memory", act=_raise(MemoryError)),
    "reset": _broken("reset", reset=lambda self, s, g: [][0]),
}

#: how each broken planner's run in ``nspmr run`` ends (status, a word of its message)
RUN_ENDS = {
    "tuples": ("error", "events[0] is a tuple"),
    "nonlist": ("error", "events is"),
    "badlen": ("invalid_action", "not a point"),
    "nan": ("invalid_action", "not a point"),
    "inf": ("invalid_action", "not a point"),
    "wait": ("invalid_action", "wait"),
    "flag": ("invalid_action", "Action.unreachable"),
    "rays": ("error", "100,000"),
    "sensor": ("error", "ZeroDivisionError"),
    "act": ("error", "KeyError"),
    "memory": ("error", "MemoryError"),
    "reset": ("error", "IndexError"),
}


@pytest.fixture(scope="module", autouse=True)
def registered():
    for cls in [Toward, *BROKEN.values()]:
        nspmr.register_planner(cls)
    yield
    for cls in [Toward, *BROKEN.values()]:
        for d in (PLANNERS, ORIGINS, _VERSIONS):
            d.pop(cls.name, None)


def test_a_constructor_fault_is_one_line(refused, in_tmp):
    refused(["run", "paper-1", "-p", "h-init"], "h-init", "cannot be built", "RuntimeError")
    refused(["run", "paper-1", "-p", "h-init", "--json", "--plot", "p.png"], "h-init")
    assert not os.path.exists("p.png")


@pytest.mark.parametrize("which", sorted(RUN_ENDS))
def test_a_planner_fault_is_a_status(which, in_tmp, capsys):
    status, word = RUN_ENDS[which]
    t0 = time.perf_counter()
    assert main(["run", "paper-1", "-p", f"h-{which}", "--json", "--plot", "p.png"]) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert d["status"] == status and word in d["message"], d["message"]
    assert "Traceback" not in err
    assert os.path.getsize("p.png") > 0
    assert time.perf_counter() - t0 < 60


def test_numpy_stats_are_stored_as_json_values(capsys):
    assert main(["run", "paper-1", "-p", "h-numpy", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["stats"] == {"n": 3, "f": 0.5, "nan": None, "a": [0, 1, 2]}
    assert d["status"] != "error"


def test_max_rays_holds_at_the_planner_and_the_env():
    with pytest.raises(ValueError, match="at most 100,000"):
        nspmr.SensorConfig(rays=MAX_RAYS + 1)
    t0 = time.perf_counter()
    r = nspmr.simulate("paper-1", "h-rays")
    assert r.status.value == "error" and r.steps == 0 and time.perf_counter() - t0 < 10
    with pytest.raises(nspmr.InputError, match="rays"):
        nspmr.simulate("paper-1", "bug2", rays=10**7)
    pytest.importorskip("gymnasium")
    from nspmr.envs.navigate import NavigateEnv
    with pytest.raises(nspmr.InputError, match="NavigateEnv: rays"):
        NavigateEnv("paper-1", rays=10**7)


@pytest.mark.parametrize("which", sorted(set(BROKEN) - {"init"}))
def test_check_planner_catches_it(which):
    t0 = time.perf_counter()
    with pytest.raises(ConformanceError):
        check_planner(BROKEN[which])
    assert time.perf_counter() - t0 < 30


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_check_planner_catches_the_constructor_and_is_bounded_in_time():
    with pytest.raises(ConformanceError, match="cannot be built"):
        check_planner(BROKEN["init"])

    @dataclass
    class Slow(Toward):
        name = "h-slow"

        def act(self, obs):
            time.sleep(0.05)
            return Toward.act(self, obs)

    with pytest.raises(ConformanceError, match="above the bound of 0.01 s per call"):
        check_planner(Slow, call_seconds=0.01)

    @dataclass
    class Stuck(Toward):
        name = "h-stuck"

        def act(self, obs):
            while True:
                pass

    t0 = time.perf_counter()
    with pytest.raises(ConformanceError, match="did not end within 1 s"):
        check_planner(Stuck, run_seconds=1.0)
    assert time.perf_counter() - t0 < 20
    assert check_planner(Toward)


PLUGIN_EXIT = "import sys\nsys.exit(3)\n"


def test_a_plugin_calling_sys_exit_at_import_does_not_stop_nspmr(tmp_path):
    site = tmp_path / "site"
    (site / "nspmr_exit_test").mkdir(parents=True)
    (site / "nspmr_exit_test" / "__init__.py").write_text(PLUGIN_EXIT)
    info = site / "nspmr_exit_test-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: nspmr-exit-test\n"
                                   "Version: 1.0\n")
    (info / "entry_points.txt").write_text("[nspmr.planners]\nexit-test = nspmr_exit_test:X\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(site), *filter(None, [os.environ.get("PYTHONPATH")])])}
    p = subprocess.run([sys.executable, "-m", "nspmr", "run", "paper-1", "-p", "bug2"],
                       capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "bug2 on paper-1: reached" in p.stdout
    assert "exit-test" in p.stderr and "SystemExit" in p.stderr
