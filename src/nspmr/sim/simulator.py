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
from nspmr.core.errors import InputError
from nspmr.core.observation import Point, SensorConfig
from nspmr.planners.base import Planner
from nspmr.sim.noise import Noise, NoiseModel
from nspmr.sim.result import Result, Status
from nspmr.sim.sensing import RangeSensor
from nspmr.world.polygon import World

DEFAULT_GOAL_TOLERANCE = 1e-6
NOISY_GOAL_TOLERANCE = 0.25   # m: the default when odometry is noisy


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


def _point(t) -> Point | None:
    """``t`` as a point of two finite floats, or None if it is not one."""
    if type(t) is tuple and len(t) == 2 and type(t[0]) is float and type(t[1]) is float:
        return t if math.isfinite(t[0]) and math.isfinite(t[1]) else None   # the usual case
    try:
        if len(t) != 2:
            return None
        x, y = t
    except TypeError:
        return None
    if not all(isinstance(c, numbers.Real) and not isinstance(c, bool) for c in (x, y)):
        return None
    x, y = float(x), float(y)
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def _legal_wait(w) -> bool:
    return isinstance(w, numbers.Real) and not isinstance(w, bool) and math.isfinite(w) and w > 0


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
        signal.setitimer(signal.ITIMER_REAL, max(seconds, 1e-3))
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

    NSPMR in its default configuration on a static world without noise runs in
    the compiled twin of this loop (:mod:`nspmr.sim.compiled`), with the same
    result; ``NSPMR_REFERENCE=1`` in the environment runs it here instead.
    A run with a wall-clock ``timeout`` always runs here, where the clock is read.
    """
    if type(planner).__name__ == "NSPMR" and setup.timeout is None:
        from nspmr.sim import compiled
        if compiled.applies(setup, planner):
            tol = setup.goal_tolerance
            return compiled.run_nspmr(setup, planner,
                                      DEFAULT_GOAL_TOLERANCE if tol is None else tol)
    world = setup.world
    noise = NoiseModel(setup.noise) if setup.noise.active else None
    sensing_noise = noise if setup.noise.sensing else None
    drift = noise is not None and setup.noise.odometry
    tol = setup.goal_tolerance
    if tol is None:
        tol = NOISY_GOAL_TOLERANCE if drift else DEFAULT_GOAL_TOLERANCE
    contact = getattr(world, "contact", None)
    goal = (float(setup.goal[0]), float(setup.goal[1]))
    pos = (float(setup.start[0]), float(setup.start[1]))     # true position
    belief = pos                                             # what the planner is told
    trajectory = [pos]
    times = [0.0]
    believed = [pos] if drift else None
    length = 0.0
    sim_time = 0.0
    planning = 0.0
    status = Status.STEP_LIMIT
    message = f"stopped after max_steps={setup.max_steps} steps"
    extra: list[Event] = []
    steps = 0
    perf = time.perf_counter
    speed = setup.speed
    timeout = setup.timeout
    deadline = math.inf if timeout is None else perf() + timeout
    sensor_cfg, fault = _consult(planner.sensor)
    if fault is None and not isinstance(sensor_cfg, SensorConfig):
        fault = f"sensor() returned {sensor_cfg!r:.80}, not a SensorConfig"
    if fault is not None:
        sensor_cfg = SensorConfig()
        return _result(setup, planner, Status.ERROR, fault, 0.0, 0.0, 0, 0.0, trajectory,
                       sensor_cfg, goal, [Event("error", pos, 0, fault)], believed, times)
    sensor = RangeSensor(sensor_cfg)
    alarm = _Alarm(timeout)
    finished = False
    try:
        _, fault = _consult(planner.reset, pos, goal)
        if fault is not None:
            status, message = Status.ERROR, fault
            extra.append(Event("error", pos, steps, fault))
            finished = True
        while not finished:
            here = belief if drift else pos
            if math.hypot(goal[0] - here[0], goal[1] - here[1]) <= (1e-9 if drift else tol):
                if not drift or math.hypot(goal[0] - pos[0], goal[1] - pos[1]) <= tol:
                    status, message = Status.REACHED, ""
                else:
                    status = Status.LOST
                    message = (f"the robot believes it is at the goal but is "
                               f"{math.hypot(goal[0] - pos[0], goal[1] - pos[1]):.3f} m from it")
                break
            if steps >= setup.max_steps:
                break
            t0 = perf()
            if t0 >= deadline:
                raise _RunTimeout()
            obs = sensor.observe(world, pos, goal, sim_time, steps, belief if drift else None,
                                 sensing_noise)
            t0 = perf()
            action, fault = _consult(planner.act, obs)
            planning += perf() - t0
            if fault is not None:
                status, message = Status.ERROR, fault
                extra.append(Event("error", pos, steps, fault))
                break
            if not isinstance(action, Action):
                status = Status.INVALID_ACTION
                message = (f"invalid action: the planner answered {type(action).__name__} "
                           f"{action!r:.80}, not an Action")
                extra.append(Event("invalid_action", pos, steps, message))
                break
            if action.unreachable:
                status, message = Status.UNREACHABLE, action.reason
                break
            if action.gave_up:
                status, message = Status.GAVE_UP, action.reason
                break
            if action.wait != 0:
                if not _legal_wait(action.wait):
                    status = Status.INVALID_ACTION
                    message = (f"invalid action: a wait must last a finite positive time, "
                               f"got {action.wait!r:.80}")
                    extra.append(Event("invalid_action", pos, steps, message))
                    break
                t_end = sim_time + action.wait
                if contact is not None and world.collides(pos, pos, sim_time, t_end):
                    status, message = _collision(world, contact, pos, pos, sim_time, t_end,
                                                 extra, steps)
                    break
                sim_time = t_end
                steps += 1
                trajectory.append(pos)
                times.append(sim_time)
                if drift:
                    believed.append(belief)
                continue
            target = _point(action.target)
            if target is None:
                status = Status.INVALID_ACTION
                message = (f"invalid action: the target {action.target!r:.80} is not a point "
                           "of two finite numbers")
                extra.append(Event("invalid_action", pos, steps, message))
                break
            if drift:
                dx, dy = noise.move(target[0] - belief[0], target[1] - belief[1])
                true_target = (pos[0] + dx, pos[1] + dy)
            else:
                true_target = target
            seg = math.hypot(true_target[0] - pos[0], true_target[1] - pos[1])
            t_end = sim_time + seg / speed
            if world.collides(pos, true_target, sim_time, t_end):
                status, message = _collision(world, contact, pos, true_target, sim_time, t_end,
                                             extra, steps)
                break
            length += seg
            sim_time = t_end
            pos = true_target
            trajectory.append(pos)
            times.append(sim_time)
            if drift:
                belief = target
                believed.append(belief)
            steps += 1
        finished = True
        alarm.cancel()
    except _RunTimeout:
        alarm.cancel()
        if not finished:
            status = Status.TIMEOUT
            message = f"stopped by the wall-clock bound timeout={timeout:g} s after {steps} steps"
            extra.append(Event("timeout", pos, steps, message))
    finally:
        alarm.cancel()
    events = list(getattr(planner, "events", []) or [])
    return _result(setup, planner, status, message, length, sim_time, steps, planning,
                   trajectory, sensor_cfg, goal, events + extra, believed, times)


def _result(setup: Run, planner, status, message, length, sim_time, steps, planning,
            trajectory, sensor_cfg, goal, events, believed, times) -> Result:
    stats: dict = {}
    if hasattr(planner, "stats"):
        stats, fault = _consult(planner.stats)
        if fault is not None:
            stats = {}
            if status is not Status.ERROR:
                status, message = Status.ERROR, fault
    options, fault = _consult(planner.options) if hasattr(planner, "options") else ({}, None)
    if fault is not None or not isinstance(options, dict):
        options = {}
    return Result(
        scenario=setup.scenario, planner=getattr(planner, "name", type(planner).__name__),
        status=status, path_length=length, travel_time_s=sim_time, steps=steps,
        planning_time_s=planning, trajectory=trajectory, sensor=sensor_cfg, start=setup.start,
        goal=goal, step=_used_step(planner, setup.step), speed=setup.speed,
        max_steps=setup.max_steps, message=message, events=events,
        planner_options=options, stats=stats,
        noise=setup.noise if setup.noise.active else None, believed_trajectory=believed,
        times=times)


def _used_step(planner, default: float) -> float:
    """The step the planner moved with (a planner instance may carry its own), else the run's."""
    step = getattr(planner, "step", None)
    if isinstance(step, numbers.Real) and not isinstance(step, bool) and math.isfinite(step):
        return float(step)
    return float(default)


def _collision(world, contact, a: Point, b: Point, t: float, t_end: float,
               extra: list[Event], steps: int) -> tuple[Status, str]:
    hit = contact(a, b, t, t_end) if contact is not None else None
    if hit is not None:
        i, when = hit
        message = (f"moving obstacle {i} meets the robot at t = {when:.3f} s on the move from "
                   f"({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g})")
        extra.append(Event("collision", a, steps, f"dynamic_obstacles[{i}] at t={when:.3f}"))
    else:
        message = (f"move from ({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g}) touches "
                   "an obstacle")
        extra.append(Event("collision", b, steps, message))
    return Status.COLLISION, message
