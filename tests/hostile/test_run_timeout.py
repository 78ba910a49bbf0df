"""Issue 20, class 9: ``run --timeout`` stops a planner that never returns, from outside."""

from __future__ import annotations

import json
import signal
import time
from dataclasses import dataclass

import pytest

import nspmr
from nspmr.cli import main
from nspmr.planners import PLANNERS, Action, Planner
from nspmr.planners.registry import _VERSIONS, ORIGINS


@dataclass
class Swallower(Planner):
    """Sleeps in ``act`` and swallows every exception, the simulator's timer included."""

    name = "h-swallow"

    def act(self, obs) -> Action:
        while True:
            try:
                time.sleep(10)
            except BaseException:  # noqa: BLE001 -- the fault under test
                pass


@dataclass
class Backtracker(Planner):
    """A long C call that no signal reaches (as a library that masks them would be)."""

    name = "h-c-call"

    def act(self, obs) -> Action:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
        time.sleep(1000)
        return Action.give_up("never here")


@pytest.fixture(scope="module", autouse=True)
def registered():
    for cls in (Swallower, Backtracker):
        nspmr.register_planner(cls)
    yield
    for cls in (Swallower, Backtracker):
        for d in (PLANNERS, ORIGINS, _VERSIONS):
            d.pop(cls.name, None)


@pytest.mark.parametrize("planner", ["h-swallow", "h-c-call"])
def test_a_planner_that_never_returns_is_stopped_from_outside(planner, capsys):
    t = time.perf_counter()
    assert main(["run", "paper-1", "-p", planner, "--timeout", "0.5", "--json"]) == 0
    took = time.perf_counter() - t
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "timeout", d
    assert "stopped from outside" in d["message"]
    assert took < 30, took              # 0.5 s + the 1 s grace, and a process start


def test_a_timeout_that_holds_inside_is_the_simulators_own(capsys):
    # a planner that lets the timer through: the child answers, nothing is killed
    assert main(["run", "office", "-p", "bug2", "--timeout", "0.3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] in ("timeout", "reached")
    assert "stopped from outside" not in d["message"]
