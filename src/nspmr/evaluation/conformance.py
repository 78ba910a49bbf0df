"""``nspmr.check_planner(cls)``: does a planner class keep the planner contract?

Like Gymnasium's ``check_env``, it builds the planner, runs it on two small
worlds of its own (an open field with a box between start and goal, and the
same box with the goal walled in) and checks:

* **declared options**: every option (every init field but ``step`` and
  ``sensor_range``) is made with :func:`nspmr.planners.option`, so that it
  declares its type and range, and the defaults lie inside them;
* **a sensor**: :meth:`~nspmr.Planner.sensor` returns a ``SensorConfig``
  with at most :data:`~nspmr.planners.MAX_RAYS` rays and a finite range, and
  does not raise (the ring is checked before anything is cast, so a 10^7-ray
  sensor is refused at once);
* **actions only**: every answer of :meth:`~nspmr.Planner.act` is an
  :class:`~nspmr.Action` that the simulator accepts: no run ends with
  ``error`` (``act``, ``reset`` or ``stats`` raised, ``MemoryError``
  included, or the events are not a list of well-formed ``Event`` objects,
  which ``bench`` could not store) or ``invalid_action`` (a NaN or infinite
  target, a wait that is not a finite positive time), and the result
  serialises to strict JSON as ``bench`` stores it;
* **bounded**: every call of ``reset`` and ``act`` returns within
  ``call_seconds``, and every run within ``run_seconds`` (the simulator's
  wall-clock bound stops a planner that never returns from Python code);
* **deterministic after reset**: the same instance run twice, and a fresh
  instance, give the same status and the same trajectory;
* **holds no world**: after a run, nothing reachable from the instance is a
  world, a scenario or a shapely geometry, and its module holds none;
* **pickles**: the instance pickles before and after a run, and the copy
  runs the same way (bench workers receive planners by name, but a planner
  that cannot be copied cannot be shipped either).

It raises :class:`ConformanceError` listing every failed check, and returns
the names of the checks passed.  The test suite runs it over every
registered planner.
"""

from __future__ import annotations

import json
import pickle
import sys
import time
import types
from dataclasses import is_dataclass

from nspmr.core.actions import Action
from nspmr.core.errors import NspmrError
from nspmr.planners.base import Planner
from nspmr.planners.options import option_fields, spec_of
from nspmr.scenarios.spec import Robot, Scenario
from nspmr.sim.contract import sensor_problem
from nspmr.sim.result import Status
from nspmr.sim.simulator import Run, run

CHECKS = ("declared options", "sensor", "actions only", "deterministic after reset",
          "holds no world", "pickles")
#: the default bounds of one call of reset/act, and of one run on a check world (seconds)
CALL_SECONDS = 5.0
RUN_SECONDS = 60.0


class ConformanceError(NspmrError, AssertionError):
    """A planner class breaks the planner contract; ``problems`` lists how."""

    def __init__(self, name: str, problems: list[str]) -> None:
        self.problems = problems
        super().__init__(f"{name}: " + "; ".join(problems))


def _rect(x0: float, y0: float, x1: float, y1: float):
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _worlds() -> list[Scenario]:
    """An open field with a box between start and goal; the same with the goal walled in."""
    box = _rect(2.0, -1.0, 3.0, 1.0)
    walls = (_rect(4.0, -1.0, 6.0, -0.8), _rect(4.0, 0.8, 6.0, 1.0),
             _rect(4.0, -1.0, 4.2, 1.0), _rect(5.8, -1.0, 6.0, 1.0))
    bounds = ((-2.0, -4.0), (8.0, 4.0))
    return [
        Scenario(name="check-open", start=(0.0, 0.0), goal=(6.0, 0.5), obstacles=(box,),
                 bounds=bounds, robot=Robot(step=0.2), sensor_range=1.0),
        Scenario(name="check-walled", start=(0.0, 0.0), goal=(5.0, 0.0),
                 obstacles=(box, *walls), bounds=bounds, robot=Robot(step=0.2),
                 sensor_range=1.0),
    ]


_FORBIDDEN_MODULES = ("nspmr.world", "nspmr.sim", "nspmr.scenarios", "shapely")


def _forbidden(obj) -> str | None:
    mod = type(obj).__module__ or ""
    if isinstance(obj, types.ModuleType):
        mod = obj.__name__
    elif isinstance(obj, type):
        mod = obj.__module__ or ""
    if mod.startswith(_FORBIDDEN_MODULES) and not mod.startswith("nspmr.sim.result"):
        return f"{mod}.{getattr(obj, '__qualname__', type(obj).__qualname__)}"
    return None


def _find_world(root, limit: int = 200_000) -> str | None:
    """A path from ``root`` to a world-like object, or None."""
    seen: set[int] = set()
    stack = [(root, "self")]
    n = 0
    while stack and n < limit:
        obj, path = stack.pop()
        n += 1
        if id(obj) in seen or isinstance(obj, (str, bytes, int, float, bool, type(None))):
            continue
        seen.add(id(obj))
        if obj is not root:
            bad = _forbidden(obj) if not isinstance(obj, type) else None
            if bad:
                return f"{path} is a {bad}"
        if isinstance(obj, dict):
            stack.extend((v, f"{path}[{k!r}]") for k, v in list(obj.items())[:10_000])
        elif isinstance(obj, (list, tuple, set, frozenset)):
            stack.extend((v, f"{path}[{i}]") for i, v in enumerate(list(obj)[:10_000]))
        else:
            d = getattr(obj, "__dict__", None)
            if isinstance(d, dict):
                stack.extend((v, f"{path}.{k}") for k, v in d.items())
            for slot in getattr(type(obj), "__slots__", ()) or ():
                if isinstance(slot, str) and hasattr(obj, slot):
                    stack.append((getattr(obj, slot), f"{path}.{slot}"))
    return None


def _run(planner: Planner, scen: Scenario, seen: list, call_seconds: float = CALL_SECONDS,
         run_seconds: float = RUN_SECONDS):
    """Run with every answer of ``act`` and the run's end checked; the trajectory and status.

    A broken rule is appended to ``seen`` (the first one is reported).
    """
    act, reset = planner.act, planner.reset
    slow: list[str] = []

    def timed(name, call, *args):
        t0 = time.perf_counter()
        try:
            return call(*args)
        finally:
            took = time.perf_counter() - t0
            if took > call_seconds and not slow:
                slow.append(f"{name}() took {took:.1f} s on {scen.name}, above the bound of "
                            f"{call_seconds:g} s per call")

    def checked(obs):
        a = timed("act", act, obs)
        if not isinstance(a, Action):
            seen.append(f"act() answered {type(a).__name__} {a!r:.60} at step {obs.step}, "
                        "not an Action")
            return Action.give_up("not an Action")
        return a

    # act and reset are shadowed on the instance for this run only (the simulator must see
    # the planner itself: its sensor, stats, events and options); deleting the attributes
    # below unshadows the methods.  mypy refuses any assignment to a method.
    planner.act = checked  # type: ignore[method-assign]
    planner.reset = lambda start, goal: timed("reset", reset, start, goal)  # type: ignore[method-assign]
    try:
        r = run(Run(world=scen.world(), start=scen.start, goal=scen.goal, step=scen.robot.step,
                    speed=scen.robot.speed, max_steps=1500, scenario=scen.name,
                    timeout=run_seconds), planner)
    finally:
        del planner.act
        del planner.reset
    if r.status in (Status.ERROR, Status.INVALID_ACTION):
        seen.append(f"a run on {scen.name} ended with {r.status.value}: {r.message[:200]}")
    elif r.status is Status.TIMEOUT:
        seen.append(f"a run on {scen.name} did not end within {run_seconds:g} s")
    else:
        try:
            json.dumps(r.to_dict(trajectory=False), allow_nan=False)
        except (TypeError, ValueError) as e:
            seen.append(f"the result of a run on {scen.name} does not serialise to JSON as "
                        f"bench stores it: {type(e).__name__}: {e}")
    seen.extend(slow)
    return r.status, r.steps, tuple(r.trajectory)


def check_planner(cls: type, *, step: float = 0.2, sensor_range: float = 1.0,
                  call_seconds: float = CALL_SECONDS,
                  run_seconds: float = RUN_SECONDS) -> list[str]:
    """Check ``cls`` (a :class:`~nspmr.Planner` subclass); return the names of the checks.

    Parameters
    ----------
    cls : type
        A ``@dataclass`` subclass of :class:`~nspmr.Planner`.
    step, sensor_range : float
        The robot step and sensor range the planner is built with.
    call_seconds : float
        The bound of one call of ``reset`` or ``act``.
    run_seconds : float
        The bound of one run on a check world (stopped by the simulator's wall
        clock, where a timer signal can be had: the main thread of a POSIX
        process).

    Returns
    -------
    list of str
        :data:`CHECKS`, every one passed.

    Raises
    ------
    ConformanceError
        Naming every check that fails.
    """
    name = str(getattr(cls, "name", None) or getattr(cls, "__name__", repr(cls)))
    if not (isinstance(cls, type) and issubclass(cls, Planner) and is_dataclass(cls)):
        raise ConformanceError(name, ["not a @dataclass subclass of nspmr.Planner"])
    problems = _declared(cls)
    try:
        planner = cls(step=step, sensor_range=sensor_range)
    except Exception as e:  # noqa: BLE001 - the check reports whatever the class raises
        raise ConformanceError(name, problems + [
            f"cannot be built with its defaults: {type(e).__name__}: {e}"]) from None

    # a sensor, checked before any ray is cast (a 10^7-ray ring is refused, never cast)
    try:
        bad_sensor = sensor_problem(planner.sensor())
    except Exception as e:  # noqa: BLE001 - whatever the planner's sensor() raises
        bad_sensor = f"sensor() raised {type(e).__name__}: {e}"
    if bad_sensor:
        raise ConformanceError(name, problems + [bad_sensor])

    # pickles before a run
    blank: bytes | None
    try:
        blank = pickle.dumps(planner)
    except Exception as e:  # noqa: BLE001
        problems.append(f"does not pickle: {type(e).__name__}: {e}")
        blank = None

    problems.extend(_runs(cls, planner, blank, step, sensor_range, (call_seconds, run_seconds)))
    problems.extend(_module_holds(cls))
    if problems:
        raise ConformanceError(name, problems)
    return list(CHECKS)


def _declared(cls: type[Planner]) -> list[str]:
    """The problems of the class attributes and of the option declarations."""
    problems = []
    if not (isinstance(cls.name, str) and cls.name):
        problems.append("no name (a class attribute 'name')")
    if not (isinstance(cls.reference, str) and cls.reference):
        problems.append("no reference (a class attribute 'reference' citing the source)")
    for f in option_fields(cls):
        if spec_of(f) is None:
            problems.append(f"option {f.name!r} declares no type and range "
                            "(make it with nspmr.planners.option(...))")
    return problems


def _runs(cls: type[Planner], planner: Planner, blank: bytes | None, step: float,
          sensor_range: float, bounds: tuple[float, float]) -> list[str]:
    """The problems of the runs on the check worlds: actions, bounds, determinism after
    reset and for a fresh instance, no world held, pickling after a run."""
    problems: list[str] = []
    not_actions: list[str] = []
    for scen in _worlds():
        try:
            first = _run(planner, scen, not_actions, *bounds)
            if not_actions:
                break
            world = _find_world(planner)
            if world:
                problems.append(f"holds a world after a run on {scen.name}: {world}")
            again = _run(planner, scen, not_actions, *bounds)
            fresh = _run(cls(step=step, sensor_range=sensor_range), scen, not_actions, *bounds)
        except Exception as e:  # noqa: BLE001
            problems.append(f"raised on {scen.name}: {type(e).__name__}: {e}")
            break
        if not_actions:
            break
        if again != first:
            problems.append(f"not deterministic after reset on {scen.name}: a second run of "
                            f"the same instance gave {again[0].value} in {again[1]} steps, the "
                            f"first {first[0].value} in {first[1]} steps")
        elif fresh != first:
            problems.append(f"a fresh instance runs differently on {scen.name} "
                            f"({fresh[0].value} in {fresh[1]} steps vs {first[1]})")
        try:
            after = pickle.dumps(planner)
            if blank is not None:
                copy = pickle.loads(blank)
                if _run(copy, scen, not_actions, *bounds) != first:
                    problems.append(f"an unpickled copy runs differently on {scen.name}")
            pickle.loads(after)
        except Exception as e:  # noqa: BLE001
            if blank is not None:
                problems.append(f"does not pickle after a run: {type(e).__name__}: {e}")
            break
    return problems + not_actions[:1]


def _module_holds(cls: type) -> list[str]:
    """The first world-like class or module that the planner's module holds, as a problem."""
    module = sys.modules.get(cls.__module__)
    for key, value in vars(module).items() if module else ():
        bad = _forbidden(value) if isinstance(value, (type, types.ModuleType)) else None
        if bad and not bad.startswith("nspmr.sim.result"):
            return [f"its module holds {key} = {bad}: a planner sees observations only"]
    return []


__all__ = ["check_planner", "ConformanceError", "CHECKS"]
