"""The simulator: one planner, one world, motion, collision checks, time, status.

Each step it senses, asks the planner, checks the proposed straight move
against the world, and applies it.  It never repairs a move: a move that
would touch an obstacle ends the run with ``collision``, so that a planner
bug surfaces instead of being clipped away.

Time advances by the length of each move divided by the robot's speed, or
by the length of a wait.  A move is checked over the whole time it takes, so
a moving obstacle that sweeps into the robot, moving or waiting, is a
collision too.

With odometry noise the robot's *believed* position (what the planner is
told) drifts from its *true* position (where it senses and collides).  The
run then ends when the robot believes it is at the goal: ``reached`` if it
truly is within ``goal_tolerance``, ``lost`` if not.

How a run stops (``docs/statuses.md``):

* the planner's own stops: ``unreachable`` (its verdict,
  :meth:`Action.declare_unreachable`) and ``gave_up`` (a heuristic stop,
  :meth:`Action.give_up`);
* the planner's faults: ``error`` when ``reset``, ``act`` (or ``sensor``,
  ``stats``, ``options``) raises any exception, a
  :class:`~nspmr.core.errors.PlannerError` included.  :func:`_consult` is the
  one place where the simulator catches a planner's exceptions; the status is
  ``error`` and the message holds the exception's type, its message and
  where it was raised, so one bad run never kills a sweep.  ``invalid_action``
  when the answer is not a legal action: not an :class:`Action`, a target that
  is not a point of two finite real numbers, or a wait that is not a finite
  positive time.  (The simulator has no rule on a move's length: a planner
  may move any distance the world leaves free.)
* the run's bounds: ``step_limit`` after ``max_steps`` steps, ``timeout`` when
  the run's wall clock (from ``reset`` on) passes ``timeout`` seconds.  The
  clock is read every step; where the run is in the main thread of a POSIX
  process a timer signal also interrupts a single step that takes too long
  (a planner's ``act``, a sensing or collision query), so no run outlives
  its bound by more than the time the interpreter needs to see the signal;
* what happened to the robot: ``collision``, ``lost``, and ``reached``.
"""

from __future__ import annotations

import math
import numbers
import os
import signal
import threading
import time
import traceback
from dataclasses import dataclass, field

from nspmr.core.actions import Action, Event
from nspmr.core.checks import echo
from nspmr.core.errors import InputError
from nspmr.core.limits import MAX_TIMEOUT
from nspmr.core.observation import Point, SensorConfig
from nspmr.kernels import compile_seconds
from nspmr.planners.base import Planner
from nspmr.sim.contract import (
    read_events,
    read_flag,
    read_stats,
    read_target,
    read_wait,
    sensor_problem,
)
from nspmr.sim.episode import DEFAULT_GOAL_TOLERANCE, NOISY_GOAL_TOLERANCE, Episode  # noqa: F401
from nspmr.sim.noise import Noise, NoiseModel
from nspmr.sim.result import Result, Status
from nspmr.sim.sensing import RangeSensor
from nspmr.world.polygon import World


@dataclass(frozen=True)
class Run:
    """Everything one simulation needs besides the planner."""

    world: World
    start: Point
    goal: Point
    step: float = 0.2
    speed: float = 10.0
    max_steps: int = 100_000
    goal_tolerance: float | None = None   # default: 1e-6 m, or 0.25 m with odometry noise
    scenario: str = ""
    noise: Noise = field(default_factory=Noise)
    timeout: float | None = None          # wall-clock seconds; None: no bound


class _RunTimeout(BaseException):
    """Raised by the timer signal inside a step that outlives the run's ``timeout``.

    A ``BaseException``, so that neither a planner's ``except Exception`` nor
    :func:`_consult` swallows it.
    """


def _consult(call, *args):
    """Call a planner method: ``(value, None)``, or ``(None, message)`` if it raised.

    This is the one place where the simulator catches a planner's exceptions
    (any ``Exception``: a :class:`~nspmr.core.errors.PlannerError` is the
    planner's own broken invariant, anything else a bug or bad input it did
    not expect).  The run then ends with status ``error``.  An
    :class:`~nspmr.core.errors.InputError` is not caught: it is bad input (a
    planner refusing its configuration, e.g. a D* Lite search box over the cell
    limit), reported as such to the caller.
    """
    try:
        return call(*args), None
    except InputError:
        raise
    except Exception as e:  # noqa: BLE001 -- the documented catch-all for planner code
        return None, _describe(e, getattr(call, "__name__", "planner"))


def _describe(e: BaseException, where: str) -> str:
    frames = traceback.extract_tb(e.__traceback__)
    at = f" at {os.path.basename(frames[-1].filename)}:{frames[-1].lineno}" if frames else ""
    text = str(e).splitlines()[0][:500] if str(e) else ""
    return f"{type(e).__name__} in {where}(){at}" + (f": {text}" if text else "")


class _Alarm:
    """A one-shot wall-clock timer signal, where one can be had (main thread, POSIX)."""

    def __init__(self, seconds: float | None) -> None:
        self.armed = False
        if seconds is None or not hasattr(signal, "setitimer") or \
                threading.current_thread() is not threading.main_thread():
            return
        if signal.getitimer(signal.ITIMER_REAL)[0] > 0:
            return                                  # someone else's timer: leave it alone
        if signal.getsignal(signal.SIGALRM) not in (signal.SIG_DFL, signal.SIG_IGN, None):
            return
        self.previous = signal.signal(signal.SIGALRM, self._fire)
        # bounded: setitimer overflows the platform's time_t far above MAX_TIMEOUT
        signal.setitimer(signal.ITIMER_REAL, min(max(seconds, 1e-3), MAX_TIMEOUT))
        self.armed = True
        self.live = True

    def _fire(self, signum, frame) -> None:
        if self.live:
            raise _RunTimeout()

    def cancel(self) -> None:
        if self.armed:
            self.live = False
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM,
                          signal.SIG_DFL if self.previous is None else self.previous)
            self.armed = False


def run(setup: Run, planner: Planner) -> Result:
    """Simulate ``planner`` in ``setup`` until it reaches the goal or stops.

    A planner that declares a compiled twin (:meth:`Planner.compiled_twin`)
    runs in it when the world is static and noiseless and the run has no
    wall-clock ``timeout`` (:mod:`nspmr.sim.compiled`), with the same result;
    ``NSPMR_REFERENCE=1`` in the environment runs every planner here.
    """
    if setup.timeout is None and not setup.noise.active:
        from nspmr.sim import compiled
        twin = compiled.twin_for(setup.world, planner)
        if twin is not None:
            tol = setup.goal_tolerance
            return compiled.run_twin(setup, planner, twin,
                                     DEFAULT_GOAL_TOLERANCE if tol is None else tol)
    noise = NoiseModel(setup.noise) if setup.noise.active else None
    ep = Episode(setup.world, setup.start, setup.goal, setup.speed, setup.goal_tolerance,
                 noise, setup.noise.odometry, setup.noise.sensing)
    perf = time.perf_counter
    timeout = setup.timeout
    deadline = math.inf if timeout is None else perf() + timeout
    planning = 0.0
    sensor_cfg, fault = _consult(planner.sensor)
    if fault is None:
        fault = sensor_problem(sensor_cfg)       # a ring of at most MAX_RAYS, a finite range
    if fault is not None:
        ep.stop(Status.ERROR, fault, "error")
        return _result(setup, planner, ep, 0.0, SensorConfig(), [])
    sensor = RangeSensor(sensor_cfg)
    alarm = _Alarm(timeout)
    try:
        _, fault = _consult(planner.reset, ep.position, ep.goal)
        if fault is not None:
            ep.stop(Status.ERROR, fault, "error")
        while ep.status is None and not ep.arrived():
            if ep.steps >= setup.max_steps:
                ep.stop(Status.STEP_LIMIT, f"stopped after max_steps={setup.max_steps} steps")
                break
            if perf() >= deadline:
                raise _RunTimeout()
            obs = ep.observe(sensor)
            c0 = compile_seconds()
            t0 = perf()
            action, fault = _consult(planner.act, obs)
            # compiling a planner's kernels (or loading them) is set-up, not planning
            planning += perf() - t0 - (compile_seconds() - c0)
            if fault is not None:
                ep.stop(Status.ERROR, fault, "error")
            else:
                _apply(ep, action)
        alarm.cancel()
    except _RunTimeout:
        alarm.cancel()
        if ep.status is None:
            ep.stop(Status.TIMEOUT, f"stopped by the wall-clock bound timeout={timeout:g} s "
                    f"after {ep.steps} steps", "timeout")
    finally:
        alarm.cancel()
    events, bad = _events(planner)
    # a planner the timeout stopped inside a call may be half-built: its events and stats
    # are then dropped, and the status stays timeout
    if bad is not None and ep.status not in (Status.ERROR, Status.TIMEOUT):
        ep.stop(Status.ERROR, bad, "error")
    return _result(setup, planner, ep, planning, sensor_cfg, events)


def _apply(ep: Episode, action) -> None:
    """One planner answer applied by the step rules, or the status it ends the run with.

    Every field is read through :mod:`nspmr.sim.contract`, so that no answer of a
    planner (a hostile ``__len__``, a NaN, a flag that is not a bool) can raise here.
    """
    invalid = _invalid(action)
    if invalid is not None:
        ep.stop(Status.INVALID_ACTION, f"invalid action: {invalid}", "invalid_action")
    elif action.unreachable:
        ep.stop(Status.UNREACHABLE, _text(action.reason))
    elif action.gave_up:
        ep.stop(Status.GAVE_UP, _text(action.reason))
    elif (wait := read_wait(action.wait)) is not None and wait != 0:   # None: refused above
        ep.wait(wait)
    else:
        target = read_target(action.target)
        if target is None:
            ep.stop(Status.INVALID_ACTION, f"invalid action: the target {echo(action.target)} "
                    "is not a point of two finite numbers", "invalid_action")
        else:
            ep.move(target)


def _invalid(action) -> str | None:
    """Why ``action`` is not a legal answer of ``act``, or None (see :mod:`.contract`)."""
    if not isinstance(action, Action):
        return f"the planner answered {type(action).__name__} {echo(action)}, not an Action"
    for key in ("unreachable", "gave_up"):
        if read_flag(getattr(action, key)) is None:
            return f"Action.{key} is {echo(getattr(action, key))}, not True or False"
    if read_wait(action.wait) is None:
        return f"a wait must last a finite positive time, got {echo(action.wait)}"
    return None


def _text(reason) -> str:
    """A planner's reason as text (a reason that is not text is shown as a short repr)."""
    return reason if isinstance(reason, str) else echo(reason)


def _events(planner) -> tuple[list[Event], str | None]:
    """The planner's events, checked (:func:`~nspmr.sim.contract.read_events`)."""
    try:
        raw = getattr(planner, "events", None)
    except Exception as e:  # noqa: BLE001 - a property of planner code
        return [], _describe(e, "events")
    return read_events(raw)


def _result(setup: Run, planner, ep: Episode, planning: float, sensor_cfg,
            planner_events: list) -> Result:
    status, message = ep.status, ep.message
    assert status is not None, "the loop ends an episode only with a status"
    stats: dict = {}
    if hasattr(planner, "stats"):
        stats, fault = _consult(planner.stats)
        if fault is None:
            stats, fault = read_stats(stats)     # JSON-ready: numpy values converted
        if fault is not None:
            stats = {}
            if status not in (Status.ERROR, Status.TIMEOUT):     # see run: a half-built planner
                status, message = Status.ERROR, fault
    options, fault = _consult(planner.options) if hasattr(planner, "options") else ({}, None)
    if fault is not None or not isinstance(options, dict):
        options = {}
    return Result(
        scenario=setup.scenario,
        planner=_text(getattr(planner, "name", type(planner).__name__)),
        status=status, path_length=ep.length, travel_time_s=ep.time, steps=ep.steps,
        planning_time_s=planning, trajectory=ep.trajectory, sensor=sensor_cfg,
        start=setup.start, goal=ep.goal, step=_used_step(planner, setup.step),
        speed=setup.speed, max_steps=setup.max_steps, message=message,
        events=planner_events + ep.events, planner_options=options, stats=stats,
        noise=setup.noise if setup.noise.active else None,
        believed_trajectory=ep.believed, times=ep.times)


def _used_step(planner, default: float) -> float:
    """The step the planner moved with (a planner instance may carry its own), else the run's."""
    step = getattr(planner, "step", None)
    if isinstance(step, numbers.Real) and not isinstance(step, bool) and math.isfinite(step):
        return float(step)
    return float(default)
