"""How runs stop: every status, each produced by the path that should produce it.

Also the run's wall-clock bound, a planner instance that follows the scenario,
the world cache, and the API's own argument errors.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pytest

import nspmr
from helpers import assert_collision_free
from nspmr import Action, InputError, OptionError, PlannerError, Status
from nspmr.planners.base import Planner
from nspmr.planners.bug.tangentbug import TangentBug
from nspmr.scenarios.generate import random_polygons, u_cup, walled_goal
from nspmr.world import cache as worlds

# ---- planners that misbehave on purpose ---------------------------------------------------

@dataclass
class Answers(Planner):
    """Heads east one step at a time, then answers ``bad`` at step ``when``."""

    name = "answers"
    bad: object = None
    when: int = 0

    def act(self, obs):
        if obs.step == self.when:
            return self.bad
        return Action.move_to((obs.position[0] + 0.1, obs.position[1]))


@dataclass
class Raises(Planner):
    """Raises ``exc`` from ``act`` at step ``when`` (or from ``reset`` if ``in_reset``)."""

    name = "raises"
    when: int = 3
    in_reset: bool = False

    def reset(self, start, goal):
        super().reset(start, goal)
        if self.in_reset:
            raise KeyError("no such lattice point")

    def act(self, obs):
        if obs.step == self.when:
            return {}["missing"]                        # a KeyError from planner code
        return Action.move_to((obs.position[0] + 0.1, obs.position[1]))


@dataclass
class Sleeper(Planner):
    """Takes ``pause`` seconds over each step (or one very long step)."""

    name = "sleeper"
    pause: float = 0.01

    def act(self, obs):
        time.sleep(self.pause)
        return Action.move_to((obs.position[0], obs.position[1] + 0.001))


OPEN = nspmr.Scenario(name="open", start=(0.0, 0.0), goal=(50.0, 0.0),
                      bounds=((-60.0, -60.0), (60.0, 60.0)))


# ---- Action: the verdict and the heuristic stop -------------------------------------------

def test_declare_unreachable_is_a_verdict_and_give_up_is_not():
    v, g = Action.declare_unreachable("proved"), Action.give_up("stalled")
    assert v.unreachable and not v.gave_up and v.stops and v.reason == "proved"
    assert g.gave_up and not g.unreachable and g.stops and g.reason == "stalled"
    assert not Action.move_to((1, 2)).stops


def test_a_proven_verdict_is_unreachable():
    scen = walled_goal(size=2.0, margin=1.0)
    r = nspmr.simulate(scen, "bug1")
    assert r.status is Status.UNREACHABLE and r.message.startswith("step 4:"), r.message
    r = nspmr.simulate(scen, "nspmr")
    assert r.status is Status.UNREACHABLE and "past the start" in r.message


def test_a_stalled_fuzzy_run_gave_up():
    scen = nspmr.load_scenario("u-cup")
    r = nspmr.simulate(scen, "fuzzy")
    assert r.status is Status.GAVE_UP
    assert "no completeness guarantee" in r.message
    assert_collision_free(scen, r)


def test_nspmr_without_rule_iii_gives_up_where_its_search_is_incomplete():
    r = nspmr.simulate("u-cup", "nspmr", rule_iii=False)
    assert r.status is Status.GAVE_UP and "rule III disabled" in r.message


# ---- error: the planner's exceptions, caught in one place ---------------------------------

def test_a_planner_that_hits_its_internal_error_path_gets_error(monkeypatch):
    # TangentBug's main loop must settle within six passes; make both behaviours defer
    # for ever, and its own invariant check raises PlannerError
    monkeypatch.setattr(TangentBug, "_motion_to_goal", lambda self, obs: None)
    monkeypatch.setattr(TangentBug, "_boundary_following", lambda self, obs: None)
    r = nspmr.simulate("u-cup", "tangentbug")
    assert r.status is Status.ERROR
    assert r.message.startswith("PlannerError in act() at tangentbug.py:")
    assert "internal error: the modes did not settle" in r.message
    assert r.events[-1].kind == "error" and not r.reached


def test_an_arbitrary_exception_gets_error_with_its_type_message_and_place():
    r = nspmr.simulate(OPEN, Raises(when=3))
    assert r.status is Status.ERROR and r.steps == 3
    assert r.message.startswith("KeyError in act() at test_statuses.py:")
    assert "'missing'" in r.message
    assert len(r.trajectory) == 4                      # the moves made before it are kept
    r = nspmr.simulate(OPEN, Raises(in_reset=True))
    assert r.status is Status.ERROR and r.steps == 0 and "in reset()" in r.message


def test_a_sweep_goes_on_after_a_planner_raises(monkeypatch):
    from nspmr.evaluation import bench

    monkeypatch.setitem(nspmr.planners.PLANNERS, "raises", Raises)
    tasks = bench.make_tasks(bench.scenario_tasks("paper-1") + bench.scenario_tasks("u-cup"),
                             [("raises", {}), ("nspmr", {})], [None], None, [None], 1)
    rows = [bench.run_task(t) for t in tasks]         # what each worker does, in turn
    got = sorted((row["map"], json_planner(t), row["status"]) for t, row in zip(tasks, rows))
    assert [s for *_, s in got if _[1] == "raises"] == ["error", "error"]
    assert all(row["message"].startswith("KeyError") for t, row in zip(tasks, rows)
               if t.planner == "raises")
    assert {s for *_, s in got if _[1] == "nspmr"} == {"reached"}


def json_planner(task) -> str:
    return task.planner


# ---- invalid_action -----------------------------------------------------------------------

@pytest.mark.parametrize("bad", [
    Action(target=(math.nan, 0.0)), Action(target=(math.inf, 1.0)), Action(target=None),
    Action(target=(1.0,)), Action(target=(1.0, 2.0, 3.0)), Action(target="3,4"),
    Action(target=(True, 1.0)), Action(target=("1", "2")), Action(wait=-1.0),
    Action(wait=math.nan), Action(wait=math.inf), (1.0, 2.0), None, "east",
])
def test_an_illegal_answer_is_invalid_action(bad):
    r = nspmr.simulate(OPEN, Answers(bad=bad, when=2))
    assert r.status is Status.INVALID_ACTION, (bad, r.status, r.message)
    assert r.message.startswith("invalid action: ") and r.steps == 2
    assert r.events[-1].kind == "invalid_action"


def test_a_target_of_numpy_numbers_is_a_legal_point():
    target = np.array([0.5, 0.0])
    r = nspmr.simulate(OPEN, Answers(bad=Action(target=(target[0], target[1])), when=0),
                       max_steps=3)
    assert r.status is Status.STEP_LIMIT and r.trajectory[1] == (0.5, 0.0)


def test_a_move_into_an_obstacle_is_still_a_collision():
    scen = nspmr.Scenario(name="wall", start=(0.0, 0.0), goal=(5.0, 0.0),
                          obstacles=(((1.0, -1.0), (2.0, -1.0), (2.0, 1.0), (1.0, 1.0)),))
    r = nspmr.simulate(scen, Answers(bad=Action.move_to((3.0, 0.0)), when=0))
    assert r.status is Status.COLLISION


# ---- timeout ------------------------------------------------------------------------------

def test_a_run_stops_at_its_wall_clock_bound():
    t = time.perf_counter()
    r = nspmr.simulate(OPEN, Sleeper(pause=0.01), timeout=0.3, max_steps=10**6)
    took = time.perf_counter() - t
    assert r.status is Status.TIMEOUT and "timeout=0.3 s" in r.message
    assert took < 1.5 and 5 <= r.steps <= 40
    assert r.events[-1].kind == "timeout"


def test_one_endless_step_cannot_outlive_the_bound():
    t = time.perf_counter()
    r = nspmr.simulate(OPEN, Sleeper(pause=30.0), timeout=0.3)
    assert r.status is Status.TIMEOUT and r.steps == 0
    assert time.perf_counter() - t < 2.0


def test_the_bound_leaves_a_run_that_ends_in_time_alone():
    free = nspmr.simulate("paper-1", "nspmr")
    bounded = nspmr.simulate("paper-1", "nspmr", timeout=600)
    assert (bounded.status, bounded.steps, bounded.path_length) == \
        (free.status, free.steps, free.path_length)
    import signal
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    assert signal.getsignal(signal.SIGALRM) is signal.SIG_DFL


def test_the_clock_is_read_every_step_off_the_main_thread():
    import threading

    out = {}
    th = threading.Thread(target=lambda: out.update(r=nspmr.simulate(
        OPEN, Sleeper(pause=0.01), timeout=0.2, max_steps=10**6)))
    th.start()
    th.join(10)
    assert out["r"].status is Status.TIMEOUT


# ---- a planner instance follows the scenario ----------------------------------------------

def test_an_instance_at_its_defaults_takes_the_scenarios_step_range_and_rays():
    scen = nspmr.Scenario(name="s", start=(0.0, 0.0), goal=(3.0, 0.0), robot=nspmr.scenarios
                          .spec.Robot(step=0.5), sensor_range=2.5, sensor_rays=16,
                          bounds=((-5.0, -5.0), (5.0, 5.0)))
    p = nspmr.planners.Bug2()
    r = nspmr.simulate(scen, p)
    assert (p.step, p.sensor_range, p.rays) == (0.5, 2.5, 16)
    assert (r.step, r.sensor.range, r.sensor.rays) == (0.5, 2.5, 16)
    assert r.planner_options["step"] == 0.5
    # the same run as by name
    by_name = nspmr.simulate(scen, "bug2")
    assert (r.status, r.steps, r.path_length) == (by_name.status, by_name.steps,
                                                 by_name.path_length)


def test_a_derived_setting_follows_the_step_too():
    scen = nspmr.load_scenario("paper-1").with_overrides(step=0.1)
    p = nspmr.planners.Bug2()                          # pitch = min(step, standoff / 2)
    nspmr.simulate(scen, p, max_steps=5)
    assert p.step == 0.1 and p.pitch == 0.1


@pytest.mark.parametrize("field, value, needle", [
    ("step", 0.3, "robot.step is 0.2"), ("sensor_range", 4.0, "sensor range is 1.0"),
    ("rays", 32, "sensor.rays is 16"),
])
def test_an_instance_set_otherwise_than_the_scenario_is_refused(field, value, needle):
    scen = nspmr.Scenario(name="s", start=(0.0, 0.0), goal=(3.0, 0.0), sensor_rays=16)
    with pytest.raises(InputError, match=f"planner.{field}") as e:
        nspmr.simulate(scen, nspmr.planners.Bug2(**{field: value}))
    assert needle in str(e.value)


def test_an_instance_set_as_the_run_says_is_accepted():
    scen = nspmr.load_scenario("paper-1")
    r = nspmr.simulate(scen, nspmr.planners.NSPMR(sensor_range=4.0), sensor_range=4.0,
                       max_steps=3)
    assert r.sensor.range == 4.0


# ---- the world cache ----------------------------------------------------------------------

def test_one_geometry_builds_one_world_shared_by_equal_copies():
    worlds.clear_cache()
    a = random_polygons(40, seed=7)
    b = random_polygons(40, seed=7)                    # equal geometry, other objects
    assert a.obstacles is not b.obstacles
    wa = worlds.world_for(a.obstacles, a.bounds)
    wb = worlds.world_for(b.obstacles, b.bounds)
    assert wa is wb
    assert worlds.world_for(a.obstacles, None) is not wa        # the bounds are walls
    assert worlds.world_for(random_polygons(40, seed=8).obstacles, a.bounds) is not wa
    info = worlds.cache_info()
    assert info["misses"] == 3 and info["hits"] == 1


def test_a_cached_world_gives_the_same_runs():
    scen = u_cup(width=2.0, depth=2.0)
    worlds.set_cache_size(0)
    try:
        fresh = [nspmr.simulate(scen, p) for p in ("nspmr", "bug2", "tangentbug")]
    finally:
        worlds.set_cache_size(worlds.MAX_WORLDS)
    again = [nspmr.simulate(scen, p) for p in ("nspmr", "bug2", "tangentbug")] + \
        [nspmr.simulate(scen, p) for p in ("nspmr", "bug2", "tangentbug")]
    for x, y in zip(fresh + fresh, again):
        assert (x.status, x.steps, x.trajectory) == (y.status, y.steps, y.trajectory)
    assert worlds.cache_info()["hits"] >= 5


def test_the_cache_is_bounded():
    worlds.clear_cache()
    for seed in range(worlds.MAX_WORLDS + 5):
        s = walled_goal(size=2.0 + 0.1 * seed)
        worlds.world_for(s.obstacles, s.bounds)
    assert worlds.cache_info()["size"] == worlds.MAX_WORLDS


def test_grid_rows_of_one_map_share_a_world(tmp_path):
    lines = ["type octile", "height 6", "width 8", "map"] + ["........"] * 2 + \
        [".@@@@@@."] + ["........"] * 3
    path = tmp_path / "tiny.map"
    path.write_text("\n".join(lines) + "\n")
    worlds.clear_cache()
    a = nspmr.load_scenario(str(path), start=(0, 0), goal=(7, 5))
    b = nspmr.load_scenario(str(path), start=(1, 5), goal=(6, 0))
    assert a.grid is not b.grid
    ra, rb = nspmr.simulate(a, "bug2"), nspmr.simulate(b, "bug2")
    assert ra.reached and rb.reached
    assert worlds.cache_info() == {"hits": 1, "misses": 1, "size": 1,
                                   "max_size": worlds.MAX_WORLDS}


# ---- the API's own bad arguments ----------------------------------------------------------

@pytest.mark.parametrize("kwargs, key", [
    ({"planner": "bogus"}, "planner"), ({"planner": object()}, "planner"),
    ({"noise": "range_sigma=0.1"}, "noise"),
    ({"goal_tolerance": "x"}, "goal_tolerance"), ({"goal_tolerance": -1}, "goal_tolerance"),
    ({"goal_tolerance": math.nan}, "goal_tolerance"), ({"goal_tolerance": 0}, "goal_tolerance"),
    ({"max_steps": 0}, "max_steps"), ({"max_steps": 1.5}, "max_steps"),
    ({"max_steps": "9"}, "max_steps"), ({"max_steps": True}, "max_steps"),
    ({"timeout": 0}, "timeout"), ({"timeout": "1"}, "timeout"), ({"timeout": math.inf}, "timeout"),
    ({"timeout": -2.0}, "timeout"), ({"step": "0.2"}, "step"), ({"step": 10**400}, "step"),
    ({"sensor_range": math.nan}, "sensor_range"),
    ({"no_such_option": 1}, "no_such_option"), ({"rays": 0}, "nspmr"),
    ({"retries": "x"}, "nspmr"),
])
def test_simulate_names_the_bad_argument(kwargs, key):
    with pytest.raises(InputError) as e:
        nspmr.simulate("paper-1", **kwargs)
    # an option's value is checked by the planner's declared range: "nspmr: rays: ..."
    assert str(e.value).startswith((f"simulate: {key}", f"{key}: ")), str(e.value)
    assert len(str(e.value).splitlines()) == 1


def test_planner_options_with_an_instance_or_of_the_wrong_value_are_option_errors():
    with pytest.raises(OptionError):
        nspmr.simulate("paper-1", "nspmr", no_such=1)
    with pytest.raises(InputError, match="instance"):
        nspmr.simulate("paper-1", nspmr.planners.NSPMR(), rule_ii=False)
    with pytest.raises(InputError, match="scenario"):
        nspmr.simulate(42)


@pytest.mark.parametrize("kwargs, key", [
    ({"start": "3,4"}, "start"), ({"start": (math.nan, 1.0)}, "start"),
    ({"goal": (1.0,)}, "goal"), ({"goal": (10**400, 1)}, "goal"),
    ({"start": (True, 1.0)}, "start"), ({"row": -1}, "row"), ({"row": 1.5}, "row"),
    ({"resolution": 0}, "resolution"), ({"scen": 3}, "scen"),
])
def test_load_scenario_names_the_bad_argument(kwargs, key):
    with pytest.raises(InputError) as e:
        nspmr.load_scenario("paper-1", **kwargs)
    assert str(e.value).startswith(f"load_scenario: {key}"), str(e.value)


def test_load_scenario_refuses_a_name_that_is_not_text():
    with pytest.raises(InputError, match="name_or_path"):
        nspmr.load_scenario(3)


def test_the_exception_family_is_exported():
    assert {"PlannerError", "OptionError", "InputError", "NspmrError"} <= set(nspmr.__all__)
    assert issubclass(PlannerError, nspmr.NspmrError) and issubclass(OptionError, InputError)


# ---- the command line: --timeout, the optimum's label, the statuses in --help -------------

def _cli(argv, capsys):
    from nspmr.cli import main

    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_run_and_compare_take_a_timeout(capsys, monkeypatch):
    import json

    code, out, err = _cli(["run", "u-cup", "-p", "fuzzy", "--timeout", "60", "--json"], capsys)
    assert code == 0 and json.loads(out)["status"] == "gave_up"
    # a run that cannot end in time: the clock stops it
    monkeypatch.setattr(nspmr.planners.NSPMR, "act",
                        lambda self, obs: (time.sleep(0.05), Action.stay(0.1))[1])
    code, out, err = _cli(["compare", "paper-1", "-p", "nspmr,bug2", "--timeout", "0.2"], capsys)
    assert code == 0
    rows = {line.split()[0]: line.split()[1] for line in out.splitlines()[3:]}
    assert rows["nspmr"] == "timeout" and rows["bug2"] == "reached"


@pytest.mark.parametrize("value", ["0", "-1", "inf", "nan", "soon"])
def test_a_bad_timeout_is_one_error_line(value, capsys):
    code, out, err = _cli(["run", "paper-1", f"--timeout={value}"], capsys)
    assert code == 2 and err.startswith("error: ") and "--timeout" in err
    assert len(err.strip().splitlines()) == 1


def test_compare_labels_the_optimum_by_how_it_was_computed(tmp_path, capsys):
    code, out, _ = _cli(["compare", "paper-1", "-p", "nspmr"], capsys)
    assert "(visibility graph, zero clearance)" in out.splitlines()[0]
    lines = ["type octile", "height 4", "width 6", "map", "......", ".@@@@.", "......", "......"]
    path = tmp_path / "small.map"
    path.write_text("\n".join(lines) + "\n")
    code, out, _ = _cli(["compare", str(path), "--start", "0,0", "--goal", "5,3", "-p",
                         "bug2"], capsys)
    assert code == 0
    first = out.splitlines()[0]
    assert "(any-angle visibility graph over the cells' corners, zero clearance)" in first
    assert "octile" not in first


@pytest.mark.parametrize("command", ["run", "compare", "bench"])
def test_help_lists_every_status(command, capsys):
    with pytest.raises(SystemExit):
        _cli([command, "--help"], capsys)
    out = capsys.readouterr().out
    for s in Status:
        assert f"\n  {s.value} " in out, s


# ---- nspmr report: a column per status, credit only for a proven-correct verdict ----------

def test_report_shows_each_status_in_its_own_column_and_credits_only_correct_verdicts():
    from nspmr.evaluation.report import CORRECT_UNREACHABLE, Group, table

    g = Group("fuzzy", "fuzzy", "walled-goal", statuses={"gave_up": 2, CORRECT_UNREACHABLE: 1,
                                                          "error": 1, "timeout": 1})
    h = Group("bug2", "bug2", "paper-1", statuses={"reached": 3, "unreachable": 1})
    assert g.success == pytest.approx(1 / 5) and h.success == pytest.approx(3 / 4)
    lines = table([g, h]).splitlines()
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    assert head[6:-1] == ["reached", "unreachable ✓", "unreachable", "gave_up", "timeout",
                          "error"]
    cells = {ln.split("|")[1].strip(): [c.strip() for c in ln.strip("|").split("|")]
             for ln in lines[2:]}
    assert cells["walled-goal"][6:-1] == ["0", "1", "0", "2", "1", "1"]
    assert cells["paper-1"][6:-1] == ["3", "0", "1", "0", "0", "0"]


class _ReadOnce:
    """A position that reads as the point (1, 2) once and raises ever after."""

    def __init__(self) -> None:
        self.reads = 0

    def __len__(self) -> int:
        self.reads += 1
        if self.reads > 1:
            raise RuntimeError("read twice")
        return 2

    def __iter__(self):
        return iter((1.0, 2.0))


def test_a_planner_event_is_read_once_and_comes_back_clean():
    from nspmr.core.actions import Event
    from nspmr.sim.contract import read_events

    hostile = Event("hit", _ReadOnce(), 3, "")            # type: ignore[arg-type]
    plain = Event("leave", (0.5, 0.25), 4, "a note")
    out, bad = read_events([plain, hostile])
    assert bad is None and out[0] is plain
    assert out[1] == Event("hit", (1.0, 2.0), 3, "") and type(out[1].position) is tuple
    out, bad = read_events([plain, Event("hit", (1.0, float("nan")), 5, "")])
    assert out == [] and bad is not None and "events[1] has a position" in bad
